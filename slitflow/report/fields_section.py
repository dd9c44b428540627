"""The report's Fields section: the coarse-grained fields of the cases that have them.

``slitflow fields`` (:mod:`slitflow.fields`, ``docs/fields.md``) writes a case's fields as
NetCDF. An archive keeps no dumps, so a study's fields are computed from its run folder and
kept beside the archive; the report looks for them in ``<study>/fields/<case>.nc`` (a run folder
or an archive) and, in a run folder, in ``<case folder>/fields/fields.nc`` (the command's
default output). A grid that resolves x and z is needed (``--dims xz``; an ``xyz`` grid is
averaged over y here). For each such case the section draws

* (A) the approach flow at the approach gauge (the cell column nearest the file's
  ``approach_x_m``) in the frame nearest the case's design time t* (``design_time``, the
  approach-gauge row alpha refers to): solid fraction and downslope velocity against height;
* (B) the deposit at rest (the last frame): the solid fraction over x and z;
* (C) the bed-normal stress against the weight of the column above it,
  ``g cos(theta) int rho dz`` (``normal_weight``), along x: the static balance normal to the
  bed that a deposit at rest must satisfy (``docs/fields.md``);
* (D) the pressure ``tr(sigma) / 3`` over x and z in the last frame (kinetic only when the case
  dumped no contacts: then near zero at rest, and the panel says so).

Panel A is left empty, with the reason, when no frame lies within
:data:`PROFILE_TOLERANCE_S` of t* (an archived case file has its last frame only).

Its table gives per case the frames, the kernel and width, whether the contact stress is in,
and the statics ratio: the bed-normal stress summed over the deposit's columns deeper than two
D50 in the last frame over their normal weight summed (and the range of the columns'
ratios). A file that cannot be read is a note of the
report, never a stopped report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.report.figures import _save, plt

__all__ = ["FieldsCase", "fields_figures", "find_field_files", "markdown_section", "summarise"]

#: How far from t* [s] the frame of the approach profiles may be: a dump interval of the
#: presets is 0.1-0.5 s, and the approach flow changes over seconds.
PROFILE_TOLERANCE_S = 0.5

#: Columns deeper than this many D50 count as the deposit in the statics ratio: thinner ones
#: are single grains and the kernel's edge.
DEPOSIT_DEPTH_D = 2.0


@dataclass
class FieldsCase:
    """What the Fields section shows of one case's NetCDF file."""

    case: str
    path: Path
    times: np.ndarray
    kernel: str
    width: float
    contact_stress: bool
    statics: np.ndarray = field(default_factory=lambda: np.empty((2, 0)))  # bed, weight [Pa]
    figure: list[Path] = field(default_factory=list)
    note: str | None = None

    @property
    def statics_ratio(self) -> float:
        """The deposit's bed load over its weight's bed-normal part: sum over sum."""
        bed, weight = self.statics
        return float(bed.sum() / weight.sum()) if weight.size else math.nan

    @property
    def statics_text(self) -> str:
        bed, weight = self.statics
        if not self.contact_stress:
            return "no contact stress"
        if weight.size == 0:
            return f"no column deeper than {DEPOSIT_DEPTH_D:g} D50"
        r = bed / weight
        return (f"{self.statics_ratio:.3f} (columns {r.min():.2f}-{r.max():.2f}, "
                f"{r.size} columns)")


def find_field_files(root: Path, case_dirs: dict[str, Path] | None = None) -> dict[str, Path]:
    """The NetCDF file of each case that has one: ``root/fields/<case>.nc``, else (a run
    folder) ``<case folder>/fields/fields.nc``."""
    found: dict[str, Path] = {}
    for cid, folder in (case_dirs or {}).items():
        p = Path(folder) / "fields" / "fields.nc"
        if p.is_file():
            found[cid] = p
    shared = root / "fields"
    if shared.is_dir():
        for p in sorted(shared.glob("*.nc")):
            found[p.stem] = p
    return found


def _xz(ds):
    """The dataset on an x-z grid (an xyz grid averaged over y), or None."""
    dims = str(ds.attrs.get("dims", ""))
    if "x" not in dims or "z" not in dims:
        return None
    return ds.mean("y") if "y" in ds.dims else ds


def _statics(ds, d50: float) -> np.ndarray:
    """``(2, n)``: the bed-normal stress and the normal weight [Pa] in the last frame of the
    columns deeper than :data:`DEPOSIT_DEPTH_D` D50."""
    last = ds.isel(time=-1)
    depth = np.asarray(last["depth"])
    weight = np.asarray(last["normal_weight"])
    bed = np.asarray(last["bed_normal_stress"])
    deep = np.isfinite(depth) & (depth >= DEPOSIT_DEPTH_D * d50) & (weight > 0) & np.isfinite(bed)
    return np.vstack([bed[deep], weight[deep]])


def summarise(case: str, path: Path) -> tuple[FieldsCase | None, object]:
    """The section's record of one file and its x-z dataset (None, None for a file without
    an x-z grid; a record with a note for one that cannot be read)."""
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds = ds.load()
    except (OSError, ValueError, KeyError) as exc:
        return FieldsCase(case, path, np.array([]), "?", math.nan, False,
                          note=f"{path}: not a readable fields file ({exc})"), None
    xz = _xz(ds)
    a = ds.attrs
    rec = FieldsCase(case, path, np.asarray(ds["time"]), str(a.get("kernel", "?")),
                     float(a.get("kernel_width_m", math.nan)), bool(a.get("contact_stress", 0)))
    if xz is None:
        rec.note = f"{path.name}: grid {a.get('dims', '?')} resolves no x-z plane (no figure)"
        return rec, None
    if rec.contact_stress and {"depth", "bed_normal_stress", "normal_weight"} <= set(xz):
        rec.statics = _statics(xz, float(a.get("d50_m", math.nan)))
    return rec, xz


def _profile_panel(ax, xz, t_star: float) -> None:
    x0 = xz.attrs.get("approach_x_m")
    if x0 is None or not math.isfinite(t_star):
        ax.text(0.5, 0.5, "no approach gauge or design time", ha="center", transform=ax.transAxes)
        return
    frame = xz.sel(time=t_star, method="nearest").sel(x=float(x0), method="nearest")
    if abs(float(frame["time"]) - t_star) > PROFILE_TOLERANCE_S:
        ax.text(0.5, 0.5, f"(A) no frame within {PROFILE_TOLERANCE_S:g} s of t* = {t_star:.2f} s",
                ha="center", transform=ax.transAxes, fontsize=9)
        ax.set_axis_off()
        return
    z = np.asarray(frame["z"])
    ax.plot(np.asarray(frame["solid_fraction"]), z, "C0-", label="solid fraction")
    ax.set_xlabel("solid fraction [-]", color="C0")
    ax.set_ylabel("z [m]")
    tw = ax.twiny()
    tw.plot(np.asarray(frame["velocity_x"]), z, "C3--", label="velocity x")
    tw.set_xlabel("velocity x [m/s]", color="C3")
    ax.set_title(f"(A) approach, x = {float(frame['x']):.2f} m, t = {float(frame['time']):.2f} s",
                 fontsize=9)


def _pressure(frame) -> tuple[np.ndarray, str]:
    """The pressure of a frame and its panel title: ``pressure`` with contact stress, else the
    kinetic part ``tr(sigma^k) / 3``."""
    if "pressure" in frame:
        return np.asarray(frame["pressure"]), "(D) pressure"
    trace = sum(np.asarray(frame[f"kinetic_stress_{c}{c}"]) for c in "xyz")
    return trace / 3.0, "(D) kinetic pressure only (no contact output)"


def _map_panel(fig, ax, xz, values: np.ndarray, label: str, title: str) -> None:
    """``values`` of the last frame over x and z."""
    last = xz.isel(time=-1)
    x, z = np.asarray(last["x"]), np.asarray(last["z"])
    mesh = ax.pcolormesh(x, z, values, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=label)
    bx = xz.attrs.get("barrier_x_m")
    if bx is not None:
        ax.axvline(float(bx), color="w", lw=1)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{title}, t = {float(last['time']):.1f} s", fontsize=9)


def _bed_panel(ax, xz) -> None:
    last = xz.isel(time=-1)
    x = np.asarray(last["x"])
    title = "(C) bed-normal stress against the column's weight, last frame"
    if "bed_normal_stress" in last:
        ax.plot(x, np.asarray(last["bed_normal_stress"]) / 1e3, "C0-", label="bed-normal stress")
    else:
        title = "(C) the column's weight, last frame (no contact stress)"
    ax.plot(x, np.asarray(last["normal_weight"]) / 1e3, "k--", label="g cos(theta) int rho dz")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("stress [kPa]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def draw_case(rec: FieldsCase, xz, t_star: float):
    """The four panels of one case (module docstring)."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), gridspec_kw={"width_ratios": [2, 3]})
    _profile_panel(axes[0, 0], xz, t_star)
    last = xz.isel(time=-1)
    _map_panel(fig, axes[0, 1], xz, np.asarray(last["solid_fraction"]), "solid fraction [-]",
               "(B) solid fraction")
    pressure, title = _pressure(last)
    _map_panel(fig, axes[1, 1], xz, pressure, "pressure [Pa]", title)
    if "normal_weight" in xz:
        _bed_panel(axes[1, 0], xz)
    fig.suptitle(f"Fields of {rec.case} ({rec.kernel} kernel, w = {rec.width:g} m)")
    fig.tight_layout()
    return fig


def fields_figures(files: dict[str, Path], metrics: pd.DataFrame, folder: Path
                   ) -> tuple[list[FieldsCase], dict[str, list[Path]]]:
    """The section's records and its figures (``fig_fields_<case>``), by figure title."""
    t_star = dict(zip(metrics["case"], metrics.get("design_time", pd.Series(dtype=float)),
                      strict=False))
    records, figures = [], {}
    for cid, path in files.items():
        rec, xz = summarise(cid, path)
        records.append(rec)
        if xz is None:
            continue
        fig = draw_case(rec, xz, float(t_star.get(cid, math.nan)))
        rec.figure = _save(fig, folder, f"fig_fields_{cid}")
        plt.close(fig)
        figures[f"Fields of {cid}"] = rec.figure
    return records, figures


def markdown_section(records: list[FieldsCase], root: Path) -> list[str]:
    """The Fields section's lines (none without a fields file); ``root`` is the report's
    folder, which the file and figure links are relative to."""
    if not records:
        return []
    out = ["", "## Fields", "",
           "Coarse-grained fields (`slitflow fields`, docs/fields.md) of the cases that have a "
           "fields file. Statics: the bed-normal stress over the weight of the column above it "
           f"in the last frame, summed over the columns deeper than {DEPOSIT_DEPTH_D:g} D50 (and "
           "the range of the columns' own ratios): 1 for a uniform layer at rest; a barrier's "
           "face friction moves load onto or off the bed, and arching moves it along x.", "",
           "| case | file | frames | kernel, w [m] | contact stress | statics |",
           "|---|---|---|---|---|---|"]
    for r in records:
        try:
            shown = r.path.relative_to(root).as_posix()
        except ValueError:
            shown = r.path.as_posix()
        out.append(f"| {r.case} | {shown} | {r.times.size} | {r.kernel}, {r.width:g} | "
                   f"{'yes' if r.contact_stress else 'no'} | {r.statics_text} |")
    notes = [r.note for r in records if r.note]
    if notes:
        out += [""] + [f"- {n}" for n in notes]
    for r in records:
        if r.figure:
            rel = r.figure[0].relative_to(root).as_posix()
            out += ["", f"### Fields of {r.case}", "", f"![Fields of {r.case}]({rel})"]
    return out + [""]
