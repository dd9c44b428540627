"""Stage (a) of a case's metrics: a raw case folder -> the per-case tables the metrics need.

Why two stages: the dumps of a full-scale case are gigabytes, but what the metrics read from them
is small -- per frame, the grain count and kinetic-energy sum of every slit-window interval, the
retained mass and the approach-gauge values. :class:`CaseTables` holds exactly that plus the
barrier series, the passed-grain list and the last frame. ``slitflow archive`` stores these
tables (:mod:`slitflow.archive`), and stage (b) (:func:`slitflow.metrics.case.metrics_from_tables`)
turns them into a metrics row the same way whether they came from a run folder or an archive.

The per-frame tables depend on a few geometric settings (:data:`TABLE_SETTINGS`); everything else
in :class:`~slitflow.metrics.config.MetricsConfig` (KE threshold, rotational KE, arch rule,
force threshold, windows) is applied in stage (b).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow import liggghts
from slitflow.errors import SlitflowError
from slitflow.folders import CaseFolder, Derived, FolderError, read_json_object
from slitflow.metrics import core
from slitflow.metrics.config import DEFAULT, MetricsConfig

#: Settings the per-frame tables are computed with (an archive records them).
TABLE_SETTINGS = ("n_intervals", "window_up_D", "window_down_D", "gauge_upstream_D",
                  "gauge_half_length_D", "front_band_D")

#: case.json fields stage (b) reads; a case.json without one of them is unusable.
REQUIRED = (("case", "id"), ("case", "slope"), ("case", "slit_width"), ("case", "slit_over_r"),
            ("case", "closed"))
#: ... and the fields of its ``derived`` record (:class:`~slitflow.folders.Derived`).
REQUIRED_DERIVED = ("released_mass", "grain_mass", "timestep", "gauge_x", "barrier")


class CaseReadError(SlitflowError):
    """A case whose inputs cannot be used at all; the message is the one-line reason and
    ``state`` what metrics.csv shows for it (``missing`` or ``invalid``)."""

    def __init__(self, reason: str, state: str = "invalid"):
        super().__init__(reason)
        self.state = state


def table_config(cfg: MetricsConfig) -> dict:
    """The settings of ``cfg`` that shape the per-frame tables."""
    return {k: getattr(cfg, k) for k in TABLE_SETTINGS}


@dataclass
class FrameTable:
    """One row per dump frame; ``count``/``ke``/``ke_rot`` are ``(frames, n_intervals)``.

    ``ke`` is the translational KE sum 1/2 m |v|^2 of the interval's grains, ``ke_rot`` the
    rotational one 1/5 m r^2 |w|^2 (NaN when the dump has no omega columns). ``ap_depth``,
    ``ap_vx`` and ``front_vx`` are :func:`slitflow.metrics.core.approach_from_frame` of the frame.
    """

    step: np.ndarray
    time: np.ndarray
    retained_mass: np.ndarray
    count: np.ndarray
    ke: np.ndarray
    ke_rot: np.ndarray
    ap_depth: np.ndarray
    ap_vx: np.ndarray
    front_vx: np.ndarray

    NAMES = ("step", "time", "retained_mass", "count", "ke", "ke_rot", "ap_depth", "ap_vx",
             "front_vx")

    def __len__(self) -> int:
        return len(self.step)

    @classmethod
    def empty(cls, n: int) -> FrameTable:
        z = np.zeros(0)
        return cls(np.zeros(0, np.int64), z, z, np.zeros((0, n), np.int64), np.zeros((0, n)),
                   np.zeros((0, n)), z, z, z)


@dataclass
class FinalFrame:
    """The last good dump frame, every column."""

    step: int
    time: float
    box: np.ndarray
    columns: dict[str, np.ndarray]


@dataclass
class CaseTables:
    """Everything stage (b) needs of one case, and what an archive keeps of it."""

    case_json: dict
    status: dict | None
    state: str
    reason: str | None
    flags: list[str] = field(default_factory=list)
    series: pd.DataFrame | None = None
    passed: pd.DataFrame | None = None
    frames: FrameTable | None = None
    final: FinalFrame | None = None
    config: dict = field(default_factory=lambda: table_config(DEFAULT))
    #: The barrier-load frames of ``output.barrier_pressure``
    #: (:class:`slitflow.metrics.load_frames.LoadTable`); None without that output.
    load: object | None = None


def check_case_json(cj, where: str = "case.json") -> dict:
    """``cj`` if it has every :data:`REQUIRED` field, else :class:`CaseReadError`."""
    if not isinstance(cj, dict):
        raise CaseReadError(f"{where}: not a JSON object")
    for a, b in REQUIRED:
        if not isinstance(cj.get(a), dict) or b not in cj[a]:
            raise CaseReadError(f"{where}: missing field {a}.{b}")
    missing = (Derived.of(cj).missing(REQUIRED_DERIVED) if isinstance(cj.get("derived"), dict)
               else REQUIRED_DERIVED)
    if missing:
        raise CaseReadError(f"{where}: missing field derived.{missing[0]}")
    return cj


def read_case_json(case_dir: Path) -> dict:
    """``case.json`` with the fields stage (b) reads; :class:`CaseReadError` (``missing`` when
    there is no folder or file) otherwise."""
    folder = CaseFolder(case_dir)
    if not folder.case_json_path.is_file() and not folder.case_json_path.is_dir():
        raise CaseReadError("case folder or case.json missing", "missing")
    try:
        cj = read_json_object(folder.case_json_path, "case.json")
    except FolderError as exc:
        raise CaseReadError(f"case.json unreadable: {exc.reason}") from None
    return check_case_json(cj)


def read_state(case_dir: Path) -> tuple[str, str | None, dict | None, str | None]:
    """(state, reason, status.json, flag). Without a usable ``status.json`` (a bare
    ``liggghts`` run, or a corrupt file, which is flagged) the state comes from the deck's
    ``SLITFLOW_HALT`` line in ``log.liggghts``/``out.txt``; else ``pending``."""
    folder = CaseFolder(case_dir)
    read = folder.read_status()
    if read.status is not None:
        return str(read.status["state"]), read.status.get("reason"), read.status, None
    flag = None if read.problem is None else \
        f"status.json unreadable ({read.problem}); state taken from the LIGGGHTS log"
    for key in ("liggghts_log", "out"):
        halt = liggghts.halt_line(liggghts.read_text(folder.file(key)))
        if halt:
            return "done", halt["reason"], None, flag
    return "pending", None, None, flag


def reference_sizes(cj: dict) -> tuple[float, float]:
    """(D50, D_max) [m] of a case: for a grain-size distribution (``derived.grading`` in
    case.json) the input curve's mass-median D50 and the largest size class released; for one
    diameter D both are D."""
    d = Derived.of(cj)
    if d.grading is not None:
        return float(d.grading.curve_d50), float(d.grading.d_max)
    diameter = 2.0 * float(d.contact_radius) or float(cj["parameters"]["particles"]["diameter"])
    return diameter, diameter


def bed_lift(cj: dict) -> float:
    """Height [m] of the floor the released grains flow on: the top of a rough bed's fixed
    grains (``derived.bed.lift``), 0 for the flat bed. Depths LIGGGHTS measures from z = 0
    (the approach gauge's ``max z + r``, a deposit's top) are measured from here instead."""
    return float(Derived.of(cj).bed_lift)


def above_bed(depth, cj: dict) -> np.ndarray:
    """A depth column measured from z = 0 as a depth above the bed (:func:`bed_lift`); NaN
    (no grain in the section) stays NaN, 0 stays 0."""
    h = np.asarray(depth, float)
    lift = bed_lift(cj)
    return h if lift == 0.0 else np.where(h > 0, np.maximum(h - lift, 0.0), h)


def grain_types(cj: dict) -> int:
    """Number of grain atom types of a case (1..K; the walls are K + 1)."""
    d = Derived.of(cj)
    return len(d.size_classes) if d.grading is not None else 1


def case_geometry(cj: dict) -> tuple[core.SlitGeometry, float]:
    """The slit volume of the case and its reference grain size: D, or D50 for a
    distribution (the lengths the metrics give in D are in D50 then)."""
    b = Derived.of(cj).barrier
    diameter = reference_sizes(cj)[0]
    geom = core.SlitGeometry(barrier_x=float(b.x), thickness=float(b.thickness),
                             height=float(b.height), slits=list(b.slits), diameter=diameter)
    return geom, diameter


def _dump_error(err) -> str:
    path = getattr(err, "path", None)
    if path is None:
        return str(err)
    where = f"{Path(path).name}:{err.line}" if err.line is not None else Path(path).name
    return f"{where}: {err.reason}"


def frame_tables(case_dir: Path, cj: dict, cfg: MetricsConfig, flags: list[str]
                 ) -> tuple[FrameTable, FinalFrame | None]:
    """Stream the dumps once (one frame in memory at a time) into the per-frame table."""
    from slitflow.io import iter_frames

    n = cfg.n_intervals
    d = Derived.of(cj)
    geom, diameter = case_geometry(cj)
    n_types = grain_types(cj)
    dt, gauge_x = float(d.timestep), float(d.gauge_x)
    try:
        reader = iter_frames(str(CaseFolder(case_dir).file("dump")),
                             on_error="ignore")
    except FileNotFoundError:
        return FrameTable.empty(n), None
    rows: dict[str, list] = {k: [] for k in FrameTable.NAMES}
    last = None
    try:
        for fr in reader:
            g = fr["type"] <= n_types if "type" in fr else np.ones(fr.natoms, bool)
            x, y, z, m = fr["x"][g], fr["y"][g], fr["z"][g], fr["mass"][g]
            vx, r = fr["vx"][g], fr["radius"][g]
            ke = 0.5 * m * (vx ** 2 + fr["vy"][g] ** 2 + fr["vz"][g] ** 2)
            if all(c in fr for c in ("omegax", "omegay", "omegaz")):
                w2 = fr["omegax"][g] ** 2 + fr["omegay"][g] ** 2 + fr["omegaz"][g] ** 2
                ke_rot = 0.5 * 0.4 * m * r ** 2 * w2
            else:
                ke_rot = np.full(m.shape, math.nan)
            count, (kes, kers) = core.interval_sums(x, y, z, [ke, ke_rot], geom, cfg)
            af = core.approach_from_frame(x, z, vx, r, barrier_x=geom.barrier_x,
                                          diameter=diameter, slope_deg=float(cj["case"]["slope"]),
                                          cfg=cfg)
            for k, v in (("step", fr.timestep), ("time", fr.timestep * dt),
                         ("retained_mass", float(np.sum(m[x < gauge_x]))), ("count", count),
                         ("ke", kes), ("ke_rot", kers), ("ap_depth", af.depth),
                         ("ap_vx", af.gauge_velocity), ("front_vx", af.front_velocity)):
                rows[k].append(v)
            last = fr
    except KeyError as exc:
        flags.append(f"dump lacks a column the metrics need ({exc.args[0]})")
        return FrameTable.empty(n), None
    if reader.errors:
        more = len(reader.errors) - 1
        flags.append(f"corrupt dump: {_dump_error(reader.errors[0])}"
                     + (f" (+{more} more)" if more else ""))
    if not rows["step"]:
        return FrameTable.empty(n), None
    ft = FrameTable(
        step=np.asarray(rows["step"], np.int64), time=np.asarray(rows["time"], float),
        retained_mass=np.asarray(rows["retained_mass"], float),
        count=np.asarray(rows["count"], np.int64).reshape(-1, n),
        ke=np.asarray(rows["ke"], float).reshape(-1, n),
        ke_rot=np.asarray(rows["ke_rot"], float).reshape(-1, n),
        ap_depth=np.asarray(rows["ap_depth"], float), ap_vx=np.asarray(rows["ap_vx"], float),
        front_vx=np.asarray(rows["front_vx"], float))
    final = FinalFrame(step=int(last.timestep), time=last.timestep * dt,
                       box=np.asarray(last.box, float), columns=dict(last.columns))
    return ft, final


def read_case_folder(case_dir: str | Path, cfg: MetricsConfig = DEFAULT) -> CaseTables:
    """Stage (a) on a run folder. :class:`CaseReadError` when case.json is missing or unusable;
    every other problem (status, series, dumps) is a flag on the returned tables."""
    from slitflow.io.series import read_passed, read_series

    case_dir = Path(case_dir)
    cj = read_case_json(case_dir)
    state, reason, status, flag = read_state(case_dir)
    t = CaseTables(cj, status, state, reason, flags=[flag] if flag else [],
                   config=table_config(cfg))
    if state != "done":
        return t
    folder = CaseFolder(case_dir)
    if not folder.series_path.exists():
        t.flags.append("no post/series.txt")
    else:
        try:
            t.series = read_series(folder.series_path, on_error="ignore")
        except Exception as exc:  # one unreadable series must not stop the report
            t.flags.append(f"series unreadable: {exc}")
        else:
            if t.series.attrs.get("errors"):
                t.flags.append(f"series: {len(t.series.attrs['errors'])} bad line(s)")
            missing = {"step", "time", "fx", "fy", "fz", "mx", "my", "passed_mass"} \
                - set(t.series.columns)
            if missing:
                t.flags.append(f"series unreadable: no column(s) {' '.join(sorted(missing))}")
                t.series = None
    if folder.passed_path.exists():
        try:
            t.passed = read_passed(folder.passed_path, on_error="ignore")
        except Exception as exc:
            t.flags.append(f"passed_particles.txt unreadable: {exc}")
    if t.series is not None:
        t.frames, t.final = frame_tables(case_dir, cj, cfg, t.flags)
    from slitflow.metrics.load_frames import read_load

    t.load = read_load(case_dir, cj, t.series, case_geometry(cj)[1])
    return t
