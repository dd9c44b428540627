"""``slitflow fields`` as a function: check the options against the case, then coarse-grain
the chosen frames into a :class:`FieldSet` (nothing is written here).

Every check of the options happens in :func:`plan`, before a frame is read, so a bad option
costs nothing and leaves nothing behind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from slitflow.fields.contacts import contact_stress, read_contacts
from slitflow.fields.derived import column_quantities, dense_ratios, shear_rate
from slitflow.fields.errors import FieldsError
from slitflow.fields.grid import AXES, Grid, make_grid, parse_dims
from slitflow.fields.kernels import KERNELS, Kernel
from slitflow.fields.source import FrameRef, Source, select_frames
from slitflow.fields.sums import TENSOR, grain_fields

__all__ = ["FieldSet", "Options", "Plan", "compute", "plan"]


#: The fields of every chosen frame are held in memory until they are written: at most this.
MAX_BYTES = 2 * 2**30
_VARIABLES_WITH_CONTACTS = 32  # grain fields, 2 x 6 stress components, invariants, ratios


@dataclass(frozen=True)
class Options:
    """What ``slitflow fields`` was asked (see ``docs/fields.md``)."""

    dims: str = "xz"
    kernel: str = "lucy"
    width: float | None = None  # default: D50
    cell: tuple[float, ...] | None = None  # default: the width
    n: tuple[int, ...] | None = None
    ranges: dict = field(default_factory=dict)  # axis -> (lo, hi)
    contact_stress: str = "auto"  # auto, yes, no
    phi_min: float = 0.25
    times: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Plan:
    """The checked options, resolved against the case."""

    source: Source
    grid: Grid
    kernel: Kernel
    width: float
    frames: list[FrameRef]
    contacts: bool
    phi_min: float


@dataclass
class FieldSet:
    """The fields of the chosen frames: ``variables`` ``name -> (T, nx, ny, nz)`` and
    ``columns`` ``name -> (T, nx, ny)`` (z dropped); ``totals`` the grains' mass [kg] and
    momentum [kg m/s] per frame, for the checks."""

    plan: Plan
    steps: np.ndarray
    times: np.ndarray
    variables: dict[str, np.ndarray]
    columns: dict[str, np.ndarray]
    totals: dict[str, np.ndarray]


def _check_width(w: float, source: Source) -> None:
    r = 0.5 * source.d50
    width = source.channel_width
    if not (math.isfinite(w) and r <= w <= width):
        raise FieldsError(f"--width {w:g}: the kernel width must lie between a grain radius "
                          f"({r:g} m, D50/2) and the channel width ({width:g} m)")


def plan(source: Source, opts: Options) -> Plan:
    """Check ``opts`` against ``source``; :class:`FieldsError` names the option at fault."""
    dims = parse_dims(opts.dims)
    if opts.kernel not in KERNELS:
        raise FieldsError(f"--kernel {opts.kernel!r}: one of {', '.join(KERNELS)}")
    w = source.d50 if opts.width is None else float(opts.width)
    _check_width(w, source)
    if not (0.0 < opts.phi_min < 1.0):
        raise FieldsError(f"--phi-min {opts.phi_min:g}: a solid fraction in (0, 1)")
    if opts.contact_stress not in ("auto", "yes", "no"):
        raise FieldsError(f"--contact-stress {opts.contact_stress!r}: one of auto, yes, no")
    if opts.contact_stress == "yes" and source.contacts is None:
        raise FieldsError(f"--contact-stress yes: {source.path} has no contact output "
                          f"(post/contacts_*.dump); run the case with output.contacts = true, "
                          f"or use --contact-stress no")
    dom = source.domain()
    box = np.column_stack([dom.lo, dom.hi])
    for name in opts.ranges:
        if name not in AXES:
            raise FieldsError(f"--{name}: ranges are --x, --y, --z")
    grid = make_grid(dims, box, cell=opts.cell, n=opts.n, ranges=opts.ranges, default_cell=w)
    frames = select_frames(source.frames, list(opts.times) if opts.times else None)
    use = source.contacts is not None and opts.contact_stress != "no"
    need = len(frames) * grid.size * (_VARIABLES_WITH_CONTACTS if use else 14) * 8
    if need > MAX_BYTES:
        raise FieldsError(f"--times/--cell: {len(frames)} frames of {grid.size} cells hold "
                          f"{need / 2**30:.1f} GiB of fields, more than "
                          f"{MAX_BYTES / 2**30:.0f} GiB; choose fewer frames (--times) or "
                          f"larger cells (--cell, --n)")
    if use:
        missing = [f for f in frames if not (source.path / source.contacts["pairs"].replace(
            "*", str(f.step))).is_file()]
        if missing:
            raise FieldsError(f"--times: no contact output at step {missing[0].step} "
                              f"(t = {missing[0].time:g} s) of {source.path}; the contacts "
                              f"were dumped at {len(frames) - len(missing)} of the "
                              f"{len(frames)} frames asked")
    return Plan(source, grid, KERNELS[opts.kernel], w, frames, use, opts.phi_min)


def _frame(p: Plan, ref: FrameRef) -> tuple[dict, dict, dict]:
    src, grid, dom = p.source, p.grid, p.source.domain()
    gr = src.grains(ref)
    g = grain_fields(gr.pos, gr.vel, gr.mass, gr.radius, grid, p.kernel, p.width, dom)
    out = {"density": g.density, "solid_fraction": g.solid_fraction,
           "granular_temperature": g.temperature}
    for k, c in enumerate("xyz"):
        out[f"velocity_{c}"] = g.velocity[k]
    for k, c in enumerate(TENSOR):
        out[f"kinetic_stress_{c}"] = g.kinetic_stress[k]
    out["shear_rate"] = shear_rate(g.velocity, grid)
    if p.contacts:
        con = read_contacts(src.path, ref.step, src.contacts, gr.ids, gr.pos, gr.radius)
        sc = contact_stress(con, grid, p.kernel, p.width, dom)
        total = g.kinetic_stress + sc
        for k, c in enumerate(TENSOR):
            out[f"contact_stress_{c}"] = sc[k]
            out[f"stress_{c}"] = total[k]
        out.update(dense_ratios(total, g.solid_fraction, out["shear_rate"], src.d50,
                                src.grain_density, p.phi_min))
    cols = {}
    if "z" in grid.dims:
        gz = float(np.linalg.norm(src.gravity))
        at_bed = grid.lo[2] <= src.bed_top + 1e-9  # the lowest cells touch the bed
        if not p.contacts:
            for name in ("inertial_number", "friction_coefficient"):
                out.setdefault(name, np.full(grid.shape, np.nan))
        cols = column_quantities(out, grid, src.slope, gz, p.phi_min, at_bed and p.contacts)
        if not p.contacts:
            for name in ("inertial_number", "friction_coefficient"):
                del out[name], cols[f"depth_averaged_{name}"]
    totals = {"mass": gr.mass.sum(), "momentum": (gr.mass[:, None] * gr.vel).sum(axis=0)}
    return out, cols, totals


def compute(p: Plan, progress=None) -> FieldSet:
    """Coarse-grain every frame of the plan (``progress(i, n, ref)`` after each, if given)."""
    per: list[tuple[dict, dict, dict]] = []
    for i, ref in enumerate(p.frames):
        per.append(_frame(p, ref))
        if progress is not None:
            progress(i + 1, len(p.frames), ref)
    names = list(per[0][0])
    cols = list(per[0][1])
    return FieldSet(
        plan=p,
        steps=np.array([f.step for f in p.frames], dtype=np.int64),
        times=np.array([f.time for f in p.frames], dtype=float),
        variables={n: np.stack([f[0][n] for f in per]) for n in names},
        columns={n: np.stack([f[1][n] for f in per]) for n in cols},
        totals={"mass": np.array([f[2]["mass"] for f in per]),
                "momentum": np.stack([f[2]["momentum"] for f in per])},
    )
