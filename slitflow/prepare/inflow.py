"""The inflow release of one case: what ``templates/partials/inflow.j2`` inserts, and when.

An inflow case starts from an empty channel (``particles.data`` holds no grain, or only a rough
bed's) and LIGGGHTS inserts the grains with ``fix insert/stream``: the insertion face is the
inlet section (``meshes/inlet.stl``, x = inlet_x, 0 <= y <= W, 0 <= z <= h), each packet is
placed at random without overlaps (``overlapcheck yes``, ``all_in yes``) in the volume extruded
upstream of it, moved at the inlet velocity until it crosses the face, and then released to
gravity and contacts. Packets come every ``insert_every`` steps, so that the volume is
``insert_every dt v`` long (about :data:`slitflow.study.inflow.INSERTION_LENGTH_D` D_max) and
each holds ``Q insert_every dt`` of mass: the stream's solid fraction is then
``Q / (rho_s v h W)`` (:func:`slitflow.study.inflow.solid_fraction`).

Each piece of constant discharge (:func:`slitflow.study.inflow.pieces`) is one insertion fix
with its ``massrate``, its count and its ``start`` step, so a hydrograph is a sequence of
insertions. The count is the piece's mass over the mean grain mass, rounded to the nearest
(LIGGGHTS' own ``mass`` keyword rounds down, up to a grain short: 2 % of a 50-grain event).
LIGGGHTS keeps each insertion's count, mass and next step in the restart file, so the resume
deck issues the same fixes again and each one continues where it stopped; their ``start`` is
past ``end_step`` there, which only a finished insertion keeps (LIGGGHTS restores the schedule
of the others), so that a finished one never inserts again.
"""

from __future__ import annotations

import math

from slitflow import physics
from slitflow.folders.case import CASE_FILES
from slitflow.study import grading
from slitflow.study import inflow as spec
from slitflow.study.derive import steps
from slitflow.study.typed import Case

__all__ = ["INFLOW_LOG", "INLET_MESH", "expected_grading", "inflow_plan", "prime_at_least"]

INLET_MESH = CASE_FILES["inlet"]
INFLOW_LOG = CASE_FILES["inflow"]
#: Offsets of the seeds of the size templates, the distribution and the insertions from the
#: case's packing seed (each LIGGGHTS random stream its own prime).
_SEED_BASE = {"template": 10_007, "distribution": 20_011, "insert": 30_011}


def prime_at_least(n: int) -> int:
    """The smallest prime >= ``n`` (LIGGGHTS asks for prime seeds of its insertion fixes)."""
    n = max(n, 2)
    while any(n % k == 0 for k in range(2, math.isqrt(n) + 1)):
        n += 1
    return n


def _seed(kind: str, case_seed: int, k: int = 0) -> int:
    return prime_at_least(_SEED_BASE[kind] + (case_seed % 1_000_000) * 16 + 1_000 * k)


def _templates(p: dict, case_seed: int) -> list[dict]:
    """One ``particletemplate/sphere`` per size class with its mass fraction (a single one
    of weight 1 for one diameter); classes the curve gives no mass are left out."""
    if not grading.is_graded(p):
        return [{"id": "inflow_t1", "seed": _seed("template", case_seed), "type": 1,
                 "radius": 0.5 * p["diameter"], "density": p["density"], "weight": 1.0}]
    g = grading.grading(p)
    return [{"id": f"inflow_t{k + 1}", "seed": _seed("template", case_seed, k), "type": k + 1,
             "radius": 0.5 * d, "density": p["density"], "weight": w}
            for k, (d, w) in enumerate(zip(g.diameters, g.mass_fractions, strict=True))
            if w > 0.0]


def inflow_plan(case: dict, dt: float) -> dict | None:
    """The inflow of one case (None for a block release): the inlet, the velocity and
    Froude number at the case's slope, the insertion period, one insertion per piece of
    constant discharge (start step, mass rate, mass, the grains LIGGGHTS will insert), the
    targets the halt waits for, and the numbers ``case.json: derived.inflow`` records.

    Parameters
    ----------
    case : dict
        One resolved case.
    dt : float
        The case's timestep [s].

    Returns
    -------
    dict or None
        The plan, as the deck context and ``case.json`` use it.
    """
    if not spec.is_inflow(case):
        return None
    c = Case.from_dict(case)
    r, g, p = c.release, c.geometry, case["particles"]
    slope = c.case.slope
    v = spec.velocity(case["release"], slope)
    dmax = spec.d_max(p)
    every = max(1, math.ceil(spec.INSERTION_LENGTH_D * dmax / (v * dt)))
    m1 = spec.mean_grain_mass(p)
    inserts = []
    for k, piece in enumerate(spec.pieces(case)):
        if piece.discharge <= 0.0:
            continue  # a pause of the hydrograph
        n = int(round(piece.mass / m1))  # the nearest count: within half a grain of the mass
        inserts.append({"id": f"inflow_{len(inserts) + 1}",
                        "seed": _seed("insert", c.case.seed, k),
                        "massrate": piece.discharge, "mass": piece.mass,
                        "start": steps(piece.start, dt),
                        "start_time": piece.start, "end_time": piece.end,
                        "count": n, "solid_fraction": spec.solid_fraction(
                            piece.discharge, p["density"], v, r.depth, g.width)})
    ps = spec.pieces(case)
    total = sum(i["mass"] for i in inserts)
    q_max = max(i["massrate"] for i in inserts)
    return {
        "x": spec.inlet_x(case), "depth": r.depth, "width": g.width,
        "area": r.depth * g.width,
        "velocity": v, "froude": spec.froude(v, r.depth, slope),
        "discharge": q_max if r.hydrograph is not None else r.discharge,
        "hydrograph": [list(t) for t in r.hydrograph] if r.hydrograph is not None else None,
        "hydrograph_shape": r.hydrograph_shape if r.hydrograph is not None else None,
        "solid_fraction": spec.solid_fraction(q_max, p["density"], v, r.depth, g.width),
        "insert_every": every, "extrude_length": every * dt * v,
        "mean_grain_mass": m1,
        "target_mass": total,
        "expected_mass": sum(i["count"] for i in inserts) * m1,
        "expected_count": sum(i["count"] for i in inserts),
        "start_time": ps[0].start, "end_time": ps[-1].end,
        "end_step": steps(ps[-1].end, dt),
        "templates": _templates(p, c.case.seed),
        "distribution_seed": _seed("distribution", c.case.seed),
        "inserts": inserts,
        "mesh": INLET_MESH, "log": INFLOW_LOG,
    }


def expected_grading(p: dict, mass: float) -> dict:
    """``case.json: derived.grading`` of an inflow of a distribution: the curve's size classes
    with the mass and count the event is expected to deliver of each (LIGGGHTS draws the
    grains while inserting; the dumps hold the ones it drew)."""
    g = grading.grading(p)
    rho = p["density"]
    classes = []
    for k, (d, w) in enumerate(zip(g.diameters, g.mass_fractions, strict=True)):
        classes.append({"type": k + 1, "diameter": d, "lo": g.edges[k], "hi": g.edges[k + 1],
                        "mass_fraction_curve": w, "mass": w * mass,
                        "count": int(round(w * mass / physics.sphere_mass(d, rho)))})
    return {
        "distribution": g.kind, "percentiles_by": "mass", "expected": True,
        "d10": grading.curve_percentile(p, 0.1), "d50": grading.curve_percentile(p, 0.5),
        "d90": grading.curve_percentile(p, 0.9),
        "d_min": grading.bounds(p)[0], "d_max": grading.bounds(p)[1],
        "curve": {"d10": grading.curve_percentile(p, 0.1),
                  "d50": grading.curve_percentile(p, 0.5),
                  "d90": grading.curve_percentile(p, 0.9), "d_min": grading.bounds(p)[0],
                  "d_max": grading.bounds(p)[1]},
        "target_mass": mass, "released_mass": mass,
        "count": sum(c["count"] for c in classes), "classes": classes,
    }
