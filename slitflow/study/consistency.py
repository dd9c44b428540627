"""Checks of a study that involve several fields: that its geometry can be built and is
physical, and that every point of its ``sweep.fields`` is a study that passes them too.

:func:`slitflow.study.load.resolve` runs them after each field has passed its own check
(:mod:`slitflow.study.schema`); every problem is one line naming the field, its value and what
is allowed, so that a user fixing a file sees all of them at once.
"""

from __future__ import annotations

import math
from typing import Any

from slitflow.study import grading, inflow
from slitflow.study.axes import apply_point, sweep_points
from slitflow.study.derive import lattice_sites, slit_widths, stable_timestep_limit

__all__ = ["MAX_PACKING_FRACTION", "barrier_bed_problems", "consistency_problems", "shown",
           "sweep_point_problems"]

MAX_PACKING_FRACTION = math.pi / 6.0  # simple cubic lattice, the packing slitflow builds


def shown(value: Any) -> str:
    """A value as a study file writes it (strings quoted, booleans in lower case)."""
    return repr(value) if isinstance(value, str) else str(value).lower() \
        if isinstance(value, bool) else str(value)


def consistency_problems(study: dict) -> list[str]:
    """Checks that involve several fields: the geometry must be buildable and physical.

    Parameters
    ----------
    study : dict
        A resolved study whose fields each passed their own check.

    Returns
    -------
    list of str
        One line per problem, naming the field, its value and what is allowed; ``[]`` for a
        consistent study.

    Notes
    -----
    In order, each group only when the ones before it passed (a later check would otherwise
    repeat an earlier problem in other words): the outlet widths, the grain-size
    distribution, the block and the gauge in the domain, then the packing, openings, bed,
    slits, timestep and output intervals.
    """
    problems = _outlet_problems(study["sweep"])
    if problems:
        return problems
    problems = grading.problems(study) + inflow.problems(study)
    if problems:
        return problems
    p = study["particles"]
    D = grading.bounds(p)[1] if grading.is_graded(p) else p["diameter"]
    block = not inflow.is_inflow(study)  # an inflow has no block to check
    problems = _domain_problems(study["geometry"], study["run"], D, block)
    if problems:
        return problems
    return ((_packing_problems(study, D) if block else []) + barrier_bed_problems(study)
            + _slit_problems(study) + _time_problems(study) + _free_field_problems(study))


def _free_field_problems(study: dict) -> list[str]:
    """A free-field companion removes the barrier, so the study must have one to remove."""
    if study["sweep"].get("free_field") and study["barrier"].get("kind") == "none":
        return ["sweep.free_field = true: barrier.kind = 'none' has no barrier to remove; "
                "set barrier.kind = 'rigid' or sweep.free_field = false"]
    return []


def _outlet_problems(sw: dict) -> list[str]:
    """The outlets are given once: by width or by S/r."""
    if sw["slit_width"] is not None and sw["slit_over_r"] is not None:
        return ["sweep.slit_width and sweep.slit_over_r: give one of them, not both"]
    if sw["slit_width"] is None and sw["slit_over_r"] is None:
        return ["sweep.slit_over_r: give the outlet widths (or sweep.slit_width)"]
    return []


def _domain_problems(g: dict, run: dict, D: float, block: bool = True) -> list[str]:
    """The released block upstream of the barrier and inside the channel (``block``), the
    gauge (and a sink past it) inside the domain, the block at least one grain of ``D`` [m]
    in each direction."""
    problems = [] if block else _gauge_problems(g, run)
    if not block:
        return problems
    rear = g["block_front"] - g["block_length"]
    if rear < 0:
        problems.append(f"geometry.block_front = {g['block_front']}: the block's rear face "
                        f"x = {rear:g} m is outside the domain; must be >= block_length "
                        f"({g['block_length']} m)")
    if g["block_front"] >= g["barrier_x"]:
        problems.append(f"geometry.block_front = {g['block_front']}: the block must lie "
                        f"upstream of the barrier, i.e. < barrier_x = {g['barrier_x']} m")
    if g["block_width"] > g["width"]:
        problems.append(f"geometry.block_width = {g['block_width']}: must be <= channel width "
                        f"{g['width']} m")
    if g["block_height"] > g["height"]:
        problems.append(f"geometry.block_height = {g['block_height']}: must be <= domain "
                        f"height {g['height']} m")
    problems += _gauge_problems(g, run)
    for name in ("block_length", "block_width", "block_height"):
        if g[name] < D:
            problems.append(f"geometry.{name} = {g[name]}: must be >= particles.diameter {D} m")
    return problems


def _gauge_problems(g: dict, run: dict) -> list[str]:
    """The gauge plane (and a sink past it) inside the domain."""
    gauge = g["barrier_x"] + g["barrier_thickness"] + g["gauge_offset"]
    if gauge + run["delete_distance"] >= g["length"]:
        return [f"geometry.gauge_offset = {g['gauge_offset']}: the gauge plane "
                f"(x = {gauge + run['delete_distance']:g} m with run.delete_distance) must "
                f"lie inside the domain, i.e. < length = {g['length']} m"]
    return []


def _packing_problems(study: dict, D: float) -> list[str]:
    """One diameter: the grains fit the block's cubic lattice (a physical packing fraction)."""
    g, p = study["geometry"], study["particles"]
    sites = lattice_sites(study)
    n_sites = sites[0] * sites[1] * sites[2]
    phi = p["count"] * math.pi * D**3 / 6.0 / (g["block_length"] * g["block_width"]
                                                * g["block_height"])
    if p["count"] > n_sites and not grading.is_graded(p):
        return [f"particles.count = {p['count']}: does not fit the block at a physical packing "
                f"fraction (packing fraction {phi:.3f} > {MAX_PACKING_FRACTION:.3f} of the cubic "
                f"lattice; the block holds at most {n_sites} spheres of D = {D} m)"]
    return []


def _slit_problems(study: dict) -> list[str]:
    """Slits of every swept width apart from each other and narrower, together, than the
    channel (the first width that fails is named); a barrier-less study has none."""
    g, b = study["geometry"], study["barrier"]
    n_slits = b["slit_count"]
    widths = [] if b["openings"] or b.get("kind") == "none" else slit_widths(study)
    for s in widths:
        total = n_slits * s
        if n_slits > 1 and b["slit_spacing"] < s:
            return [f"barrier.slit_spacing = {b['slit_spacing']}: slits of width {s:g} m "
                    f"overlap; spacing must be >= the slit width"]
        span = (n_slits - 1) * b["slit_spacing"] + s
        if total >= g["width"] or span >= g["width"]:
            return [f"sweep slit width {s:g} m x {n_slits} slit(s): the outlets "
                    f"(spanning {span:g} m) must be narrower than the channel width "
                    f"{g['width']} m"]
    return []


def _time_problems(study: dict) -> list[str]:
    """A given timestep below the stable limit; output and check intervals within the run."""
    run, out = study["run"], study["output"]
    problems = []
    if run["timestep"] is not None:
        limit = stable_timestep_limit(study)
        if run["timestep"] > limit:
            problems.append(f"run.timestep = {run['timestep']}: must be below the stable limit "
                            f"{limit:.3g} s (a tenth of the shortest contact duration)")
    for key in ("dump_interval", "series_interval", "thermo_interval", "restart_interval"):
        if out[key] > run["end_time"]:
            problems.append(f"output.{key} = {out[key]}: must be <= run.end_time "
                            f"{run['end_time']} s")
    if run["check_interval"] > run["end_time"]:
        problems.append(f"run.check_interval = {run['check_interval']}: must be <= run.end_time "
                        f"{run['end_time']} s")
    return problems + _barrier_pressure_problems(run, out)


def _barrier_pressure_problems(run: dict, out: dict) -> list[str]:
    """The barrier-load interval only with the barrier-load output, and within the run."""
    interval = out["barrier_pressure_interval"]
    if interval > 0.0 and not out["barrier_pressure"]:
        return [f"output.barrier_pressure_interval = {interval}: only with "
                "output.barrier_pressure = true (else leave it 0)"]
    if interval > run["end_time"]:
        return [f"output.barrier_pressure_interval = {interval}: must be <= run.end_time "
                f"{run['end_time']} s"]
    return []


def barrier_bed_problems(study: dict) -> list[str]:
    """Declared openings inside the channel and apart from each other, a user mesh with its
    openings, and a rough bed that leaves the released block under the lid."""
    g, b, p = study["geometry"], study["barrier"], study["particles"]
    problems = []
    rects = b["openings"] or []
    for k, r in enumerate(rects, start=1):
        (y0, y1), (z0, z1) = r["y"], r["z"]
        if y0 < 0.0 or y1 > g["width"] or z0 < 0.0 or z1 > g["height"]:
            problems.append(f"barrier.openings: opening {k} (y {y0:g}..{y1:g} m, z {z0:g}.."
                            f"{z1:g} m) must lie inside the channel, 0 <= y <= width "
                            f"{g['width']:g} m and 0 <= z <= height {g['height']:g} m")
        for j, q in enumerate(rects[:k - 1], start=1):
            if min(y1, q["y"][1]) > max(y0, q["y"][0]) and min(z1, q["z"][1]) > max(z0, q["z"][0]):
                problems.append(f"barrier.openings: openings {j} and {k} overlap; each "
                                f"opening must be apart from the others")
    if b["mesh"] is not None and not rects:
        problems.append("barrier.mesh: declare the mesh's openings in barrier.openings "
                        "(a list of {y = [lo, hi], z = [lo, hi]})")
    if g["bed"] == "rough":
        d_bed = g["bed_diameter"] or grading.reference_diameter(p)
        if g["block_height"] + d_bed > g["height"]:
            problems.append(f"geometry.bed_diameter = {d_bed:g}: the block stands on the rough "
                            f"bed, so block_height + bed_diameter must be <= height "
                            f"{g['height']:g} m")
    return problems


def sweep_point_problems(study: dict) -> list[str]:
    """The zipped axes are of one length, and every point of ``sweep.fields`` gives a study
    that passes :func:`consistency_problems` (a swept block height must still fit the domain).
    Only the points are cases, so a base value that every point replaces is not checked; a
    problem the base study has too is reported as it is, one due to a point names the point."""
    axes = study["sweep"]["fields"]
    if study["sweep"]["combine"] == "zip" and len({len(v) for v in axes.values()}) > 1:
        lengths = ", ".join(f"{k} has {len(v)}" for k, v in axes.items())
        return [f"sweep.combine = 'zip': every sweep.fields axis must have the same number of "
                f"values ({lengths}); or combine = 'product'"]
    base = consistency_problems(study)
    for point in sweep_points(study):
        found = consistency_problems(apply_point(study, point))
        if found:
            at = ", ".join(f"{k} = {shown(v)}" for k, v in point.items())
            return [p if p in base else f"sweep.fields at {at}: {p}" for p in found]
    return []
