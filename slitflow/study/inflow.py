"""The inflow release: a prescribed approach flow through an inlet section, in numbers.

``release.mode = "inflow"`` replaces the released block by grains inserted through the inlet
section x = ``release.inlet_x`` (y across the channel, z from the bed to the flow depth h) at
velocity v along the bed and mass discharge Q [kg/s], for a duration, a total mass or volume,
or a hydrograph of (time, discharge) pairs. This module is the arithmetic shared by the
study's checks (:func:`problems`) and ``prepare`` (:mod:`slitflow.prepare.inflow`):

* Froude number at the inlet, ``Fr = v / sqrt(g h cos theta)`` (the bed-normal part of gravity
  sets the hydrostatic pressure of a shallow flow on a slope; Savage & Hutter 1989, Hungr 1995);
* solid fraction the inlet asks for, ``phi = Q / (rho_s v A)`` with ``A = h W`` (mass
  conservation through the section: Q = rho_s phi v A);
* the event as pieces of constant discharge, each with its start and end time and its mass
  (what one LIGGGHTS ``fix insert/stream`` delivers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from slitflow import physics
from slitflow.physics import GRAVITY
from slitflow.study import grading
from slitflow.study.derive import APPROACH_GAUGE_HALF_LENGTH_D, APPROACH_GAUGE_UPSTREAM_D

__all__ = ["INSERTION_LENGTH_D", "LINEAR_PIECES", "PHI_RANGE", "Piece", "d_max", "event_mass",
           "froude", "inlet_x", "is_inflow", "mean_grain_mass", "pieces", "problems",
           "solid_fraction", "velocity"]

#: Length of the insertion volume upstream of the inlet face, in D_max: LIGGGHTS needs at
#: least 3 bounding radii (1.5 D_max); 4 D_max leaves room for a random packet.
INSERTION_LENGTH_D = 4.0
#: Constant pieces per interval of a linear hydrograph.
LINEAR_PIECES = 4
#: Solid fractions an inlet may ask for: a dilute stream of 0.05 up to random close packing.
PHI_RANGE = (0.05, 0.64)
#: Fields that only an inflow reads.
INFLOW_FIELDS = ("inlet_x", "depth", "velocity", "froude", "discharge", "duration", "mass",
                 "volume", "hydrograph")


@dataclass(frozen=True)
class Piece:
    """One stretch of constant discharge: from ``start`` to ``end`` [s] at ``discharge``
    [kg/s], delivering ``mass`` [kg] (zero discharge: a pause, nothing inserted)."""

    start: float
    end: float
    discharge: float
    mass: float


def is_inflow(study: dict) -> bool:
    """True when the study releases an inflow rather than the block."""
    return study.get("release", {}).get("mode", "block") == "inflow"


def d_max(particles: dict) -> float:
    """Largest grain diameter [m]: D_max of a distribution, else ``diameter``."""
    return grading.bounds(particles)[1] if grading.is_graded(particles) \
        else float(particles["diameter"])


def mean_grain_mass(particles: dict) -> float:
    """Number-mean grain mass [kg]: one sphere, or for the size classes of a distribution with
    mass fractions w_k, ``1 / sum(w_k / m_k)`` (total mass over total count), which is LIGGGHTS'
    ``mass_expect`` of a mass-based ``particledistribution/discrete``."""
    rho = particles["density"]
    if not grading.is_graded(particles):
        return physics.sphere_mass(particles["diameter"], rho)
    g = grading.grading(particles)
    return 1.0 / sum(w / physics.sphere_mass(d, rho)
                     for d, w in zip(g.diameters, g.mass_fractions, strict=True) if w > 0.0)


def inlet_x(study: dict) -> float:
    """x of the inlet face [m]: ``release.inlet_x``, or the insertion volume's length plus one
    grain, (:data:`INSERTION_LENGTH_D` + 1) D_max, from the back wall."""
    x = study["release"]["inlet_x"]
    return float(x) if x is not None else (INSERTION_LENGTH_D + 1.0) * d_max(study["particles"])


def velocity(release: dict, slope_deg: float) -> float:
    """Inlet velocity v [m/s]: ``release.velocity``, or ``Fr sqrt(g h cos theta)``."""
    if release["velocity"] is not None:
        return float(release["velocity"])
    h = release["depth"]
    return float(release["froude"]) * math.sqrt(GRAVITY * h * math.cos(math.radians(slope_deg)))


def froude(v: float, depth: float, slope_deg: float) -> float:
    """``Fr = v / sqrt(g h cos theta)`` at the inlet."""
    return v / math.sqrt(GRAVITY * depth * math.cos(math.radians(slope_deg)))


def solid_fraction(discharge: float, density: float, v: float, depth: float,
                   width: float) -> float:
    """``phi = Q / (rho_s v h W)``: the solid fraction of the stream through the inlet."""
    return discharge / (density * v * depth * width)


def event_mass(study: dict) -> float:
    """Mass [kg] of a constant-discharge event: ``release.mass``, ``rho_s`` x
    ``release.volume``, ``Q`` x ``release.duration``, or by default the block's mass
    (:func:`slitflow.study.grading.target_mass`: Table 1's 10 000 kg)."""
    r, p = study["release"], study["particles"]
    if r["mass"] is not None:
        return float(r["mass"])
    if r["volume"] is not None:
        return float(r["volume"]) * p["density"]
    if r["duration"] is not None:
        return float(r["discharge"]) * float(r["duration"])
    return grading.target_mass(p)


def pieces(study: dict) -> list[Piece]:
    """The event as pieces of constant discharge, in time order. A hydrograph of steps holds
    each pair's discharge until the next time; a linear one is cut into
    :data:`LINEAR_PIECES` pieces per interval, each with the exact mass of the linear law
    over it (the trapezoid) at its mean discharge."""
    r = study["release"]
    if r["hydrograph"] is None:
        q = float(r["discharge"])
        m = event_mass(study)
        return [Piece(0.0, m / q, q, m)]
    pts = [(float(t), float(q)) for t, q in r["hydrograph"]]
    out = []
    for (t0, q0), (t1, q1) in zip(pts, pts[1:], strict=False):
        if r["hydrograph_shape"] == "steps":
            out.append(Piece(t0, t1, q0, q0 * (t1 - t0)))
            continue
        for k in range(LINEAR_PIECES):
            a = t0 + (t1 - t0) * k / LINEAR_PIECES
            b = t0 + (t1 - t0) * (k + 1) / LINEAR_PIECES
            qa = q0 + (q1 - q0) * (a - t0) / (t1 - t0)
            qb = q0 + (q1 - q0) * (b - t0) / (t1 - t0)
            out.append(Piece(a, b, 0.5 * (qa + qb), 0.5 * (qa + qb) * (b - a)))
    return out


# ---- checks ---------------------------------------------------------------------------------

def problems(study: dict) -> list[str]:
    """The checks of an inflow release (or, for the block, that no inflow field is given),
    one line per problem naming the field and what is allowed."""
    r = study["release"]
    if not is_inflow(study):
        return [f"release.{k} = {r[k]!r}: only used with release.mode = 'inflow'"
                for k in INFLOW_FIELDS if r[k] is not None]
    out = _given_problems(r)
    if out:
        return out
    out = _hydrograph_problems(r) + _place_problems(study)
    if out:
        return out
    return _stream_problems(study)


def _given_problems(r: dict) -> list[str]:
    """Depth required; velocity or Froude number; discharge and amount, or a hydrograph."""
    out = []
    if r["depth"] is None:
        out.append("release.depth: required with release.mode = 'inflow' (flow depth at the "
                   "inlet, m)")
    if (r["velocity"] is None) == (r["froude"] is None):
        out.append("release.velocity and release.froude: give exactly one of them with "
                   "release.mode = 'inflow'")
    amounts = [k for k in ("duration", "mass", "volume") if r[k] is not None]
    if r["hydrograph"] is not None:
        for k in [k for k in ("discharge", *amounts) if r[k] is not None]:
            out.append(f"release.{k} = {r[k]!r}: not with release.hydrograph, which gives the "
                       f"discharge and the amount")
    elif r["discharge"] is None:
        out.append("release.discharge: required with release.mode = 'inflow' (kg/s > 0), or "
                   "give release.hydrograph")
    elif len(amounts) > 1:
        out.append(f"release.{' and release.'.join(amounts)}: give at most one of duration, "
                   f"mass and volume")
    return out


def _hydrograph_problems(r: dict) -> list[str]:
    """At least two pairs, times strictly increasing, some discharge."""
    h = r["hydrograph"]
    if h is None:
        return []
    times = [t for t, _ in h]
    if len(h) < 2:
        return [f"release.hydrograph = {h}: needs at least two [time, discharge] pairs (the "
                f"last time ends the event)"]
    if any(b <= a for a, b in zip(times, times[1:], strict=False)):
        return [f"release.hydrograph: times {times} must increase strictly (sorted in time)"]
    used = [q for _, q in (h[:-1] if r["hydrograph_shape"] == "steps" else h)]
    if max(used) <= 0.0:
        return ["release.hydrograph: every discharge is 0; at least one must be > 0 kg/s"]
    return []


def _place_problems(study: dict) -> list[str]:
    """The inlet inside the domain with its insertion volume, upstream of the approach gauge
    and the barrier, its depth under the lid."""
    g, r, p = study["geometry"], study["release"], study["particles"]
    out = []
    x, dmax = inlet_x(study), d_max(p)
    need = (INSERTION_LENGTH_D + 1.0) * dmax
    if x < need:
        out.append(f"release.inlet_x = {x:g}: must be >= {need:g} m, the insertion volume "
                   f"({INSERTION_LENGTH_D:g} D_max) and one grain upstream of it")
    d_ref = grading.reference_diameter(p)
    reach = APPROACH_GAUGE_UPSTREAM_D + APPROACH_GAUGE_HALF_LENGTH_D
    gauge_lo = g["barrier_x"] - reach * d_ref
    if x >= gauge_lo:
        out.append(f"release.inlet_x = {x:g}: must be < {gauge_lo:g} m, upstream of the "
                   f"approach gauge (which begins {reach:g} D upstream of geometry.barrier_x "
                   f"= {g['barrier_x']:g} m) and the barrier")
    h = r["depth"]
    if h < dmax:
        out.append(f"release.depth = {h:g}: must be >= D_max = {dmax:g} m (a grain must fit "
                   f"the inlet)")
    if g["lid"] and h >= g["height"]:
        out.append(f"release.depth = {h:g}: must be < geometry.height = {g['height']:g} m "
                   f"(the inlet lies below the lid)")
    if dmax > g["width"]:
        out.append(f"geometry.width = {g['width']:g}: must be >= D_max = {dmax:g} m")
    return out


def _stream_problems(study: dict) -> list[str]:
    """At every slope: the solid fraction of each piece at most :data:`PHI_RANGE`'s upper
    bound and the peak's at least its lower one, each piece at least one grain, the event over
    before ``run.end_time``."""
    g, r, p = study["geometry"], study["release"], study["particles"]
    ps = pieces(study)
    m1 = mean_grain_mass(p)
    field = "release.hydrograph" if r["hydrograph"] is not None else "release.discharge"
    for piece in ps:
        if 0.0 < piece.mass < m1:
            return [f"{field}: the piece {piece.start:g}..{piece.end:g} s delivers "
                    f"{piece.mass:.4g} kg, less than one grain ({m1:.4g} kg); use a larger "
                    f"discharge or a longer interval"]
    peak = max(piece.discharge for piece in ps)
    for slope in study["sweep"]["slopes"]:
        v = velocity(r, slope)
        for piece in ps:
            if piece.discharge <= 0.0:
                continue
            phi = solid_fraction(piece.discharge, p["density"], v, r["depth"], g["width"])
            # a hydrograph's limbs run through low discharges: the lower bound is the peak's
            low = PHI_RANGE[0] if piece.discharge == peak else 0.0
            if not low <= phi <= PHI_RANGE[1]:
                at = (f" at {piece.start:g}..{piece.end:g} s" if len(ps) > 1 else "")
                return [f"{field}: the inlet's solid fraction Q / (rho_s v h W) = {phi:.3g}"
                        f"{at} (slope {slope:g} deg, v = {v:.4g} m/s) must lie in "
                        f"[{PHI_RANGE[0]:g}, {PHI_RANGE[1]:g}]; change the discharge, "
                        f"release.velocity (or froude) or release.depth"]
    # the last packet is inserted up to one packet period (INSERTION_LENGTH_D D_max / v) late
    v_min = min(velocity(r, s) for s in study["sweep"]["slopes"])
    end = ps[-1].end + INSERTION_LENGTH_D * d_max(p) / v_min
    if end > study["run"]["end_time"]:
        return [f"run.end_time = {study['run']['end_time']:g}: must be >= {end:.4g} s, the "
                f"inflow's end {ps[-1].end:g} s plus one packet period (the event must be "
                f"delivered before the run stops)"]
    return []
