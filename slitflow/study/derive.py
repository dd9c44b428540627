"""Quantities derived from a resolved study or case: outlet widths, lattice sites, contact
input, contact times, timestep.

The timestep is chosen from the *damped* contact duration of the stiffest contact the case can
have (particle-particle has half the effective mass of particle-wall, so it is the shorter):
``dt = min(t_c,pp, t_c,pw) / run.timestep_factor``. Fifty steps per contact is the usual
resolution for a linear spring-dashpot (Luding 2008); the stable limit enforced on a user's
timestep is a tenth of the shortest contact, below which Verlet integration of a damped
oscillator loses the restitution badly. For Hertz the contact time depends on the impact
speed; slitflow takes the free-fall speed from the top of the block to the barrier's foot,
the fastest normal approach a grain can reach, which gives the shortest contact.
"""

from __future__ import annotations

import math

from slitflow import physics
from slitflow.physics import GRAVITY
from slitflow.prepare.contact import ContactInput
from slitflow.study import grading

#: The approach gauge section, in grain diameters D: centred ``APPROACH_GAUGE_UPSTREAM_D``
#: upstream of the barrier's face, ``APPROACH_GAUGE_HALF_LENGTH_D`` long either side. The deck
#: sums the grains in it into the series, and the report's default gauge is the same section,
#: far enough upstream that a fast front crosses it a few dump frames before impact (10 D = 1 m
#: at D = 0.1 m is 0.3 s at 3 m/s).
APPROACH_GAUGE_UPSTREAM_D = 10.0
APPROACH_GAUGE_HALF_LENGTH_D = 2.0

#: The free-field gauge of a barrier-less case (``barrier.kind = "none"``), in grain diameters D:
#: the x-extent of the barrier that is not there (its upstream face to its downstream face)
#: widened by ``FREE_FIELD_GAUGE_MARGIN_D`` on either side, because a thin plate has no extent
#: to count grains in. 2 D a side makes the window 4 D long at a thin plate, the approach
#: gauge's length, long enough to hold a few grains in every y column of a dense flow and short
#: enough that a surge's depth changes little across it.
FREE_FIELD_GAUGE_MARGIN_D = 2.0


def free_field_window(barrier_x: float, thickness: float, diameter: float) -> tuple[float, float]:
    """(x_lo, x_hi) [m] of the free-field gauge: the barrier's x-extent
    ``[barrier_x, barrier_x + thickness]`` widened by :data:`FREE_FIELD_GAUGE_MARGIN_D` D."""
    margin = FREE_FIELD_GAUGE_MARGIN_D * diameter
    return barrier_x - margin, barrier_x + thickness + margin


def slit_widths(study: dict) -> list[float]:
    """Outlet widths S [m] of the sweep, whichever unit the file used. A barrier given by its
    openings has one outlet layout, whose S is the narrowest opening's width (in y)."""
    openings = study["barrier"].get("openings")
    if openings:
        return [round(min(o["y"][1] - o["y"][0] for o in openings), 12)]
    sw = study["sweep"]
    if sw["slit_width"] is not None:
        return list(sw["slit_width"])
    r = 0.5 * grading.reference_diameter(study["particles"])
    return [s * r for s in sw["slit_over_r"]]


def lattice_sites(study: dict) -> tuple[int, int, int]:
    """Sites of the cubic lattice of spacing >= D that fills the released block."""
    g, D = study["geometry"], study["particles"]["diameter"]
    eps = 1e-9
    return (int(g["block_length"] / D + eps), int(g["block_width"] / D + eps),
            int(g["block_height"] / D + eps))


def contact_input(study: dict, dt: float | None = None) -> ContactInput:
    """The contact parameters of a resolved study or case; with ``dt`` and
    ``run.restitution_correction`` on, a linear law's damping is solved for that timestep."""
    if not (study.get("run", {}).get("restitution_correction") and
            study["contact"]["model"] == "hooke"):
        dt = None
    c, p = study["contact"], study["particles"]
    diameters = grading.grading(p).diameters if grading.is_graded(p) else ()
    return ContactInput(
        model=c["model"],
        diameter=p["diameter"],
        density=p["density"],
        kn=c["kn"],
        kt=c["kn"] * c["kt_over_kn"],
        restitution_pp=c["restitution"],
        restitution_pw=c["restitution_wall"],
        friction_pp=c["friction"],
        friction_pw=c["friction_wall"],
        rolling=c["rolling"],
        rolling_friction_pp=c["rolling_friction"],
        rolling_friction_pw=c["rolling_friction_wall"],
        rolling_viscous_damping=c["rolling_viscous_damping"],
        rolling_stiffness=c["rolling_stiffness"],
        youngs_modulus=c["youngs_modulus"],
        poisson_ratio=c["poisson_ratio"],
        wall_youngs_modulus=c["wall_youngs_modulus"],
        wall_poisson_ratio=c["wall_poisson_ratio"],
        tangential_damping=c["tangential_damping"],
        limit_force=c["limit_force"],
        timestep=dt,
        diameters=diameters,
    )


def impact_speed(study: dict, slope_deg: float) -> float:
    """Free-fall speed [m/s] from the block's top to the barrier's foot: an upper bound of the
    normal approach speed of any contact in the case."""
    g = study["geometry"]
    drop = g["block_height"] + (g["barrier_x"] - (g["block_front"] - g["block_length"])) \
        * math.sin(math.radians(slope_deg))
    return math.sqrt(2.0 * GRAVITY * max(drop, g["block_height"]))


def smallest_diameter(p: dict) -> float:
    """The smallest grain [m]: ``diameter``, or the smallest size class of a distribution."""
    return grading.grading(p).diameters[0] if grading.is_graded(p) else p["diameter"]


def contact_times(study: dict, model: str, slope_deg: float) -> dict[str, float]:
    """Contact durations [s] of the particle-particle and particle-wall contacts of the
    smallest grain, the shortest of all (with one stiffness kn, t_c grows as sqrt(m_eff); a
    Hertz contact's t_c grows as D)."""
    c, p = study["contact"], study["particles"]
    d = smallest_diameter(p)
    m = physics.sphere_mass(d, p["density"])
    r = 0.5 * d
    if model == "hooke":
        return {
            "particle_particle": physics.hooke_contact_time(c["kn"], m / 2.0, c["restitution"]),
            "particle_wall": physics.hooke_contact_time(c["kn"], m, c["restitution_wall"]),
        }
    v = impact_speed(study, slope_deg)
    y_pp = physics.effective_youngs(c["youngs_modulus"], c["poisson_ratio"],
                                    c["youngs_modulus"], c["poisson_ratio"])
    y_pw = physics.effective_youngs(c["youngs_modulus"], c["poisson_ratio"],
                                    c["wall_youngs_modulus"], c["wall_poisson_ratio"])
    return {
        "particle_particle": physics.hertz_contact_time(m / 2.0, r / 2.0, y_pp, v),
        "particle_wall": physics.hertz_contact_time(m, r, y_pw, v),
        "impact_speed": v,
        "rayleigh": physics.rayleigh_time(d, p["density"], c["youngs_modulus"],
                                          c["poisson_ratio"]),
    }


def _models(study: dict) -> list[str]:
    return study["sweep"]["model"] or [study["contact"]["model"]]


def stable_timestep_limit(study: dict) -> float:
    """Largest timestep accepted from a user: a tenth of the shortest contact of any case."""
    worst = max(study["sweep"]["slopes"])
    times = []
    for model in _models(study):
        t = contact_times(study, model, worst)
        times += [t["particle_particle"], t["particle_wall"]]
    return min(times) / 10.0


def timestep(case: dict) -> tuple[float, str]:
    """The case's timestep [s] and a sentence saying how it was chosen."""
    run = case["run"]
    if run["timestep"] is not None:
        return run["timestep"], "set in the study file (run.timestep)"
    t = contact_times(case, case["contact"]["model"], case["case"]["slope"])
    tc = min(t["particle_particle"], t["particle_wall"])
    factor = run["timestep_factor"]
    which = "particle-particle"
    if grading.is_graded(case["particles"]):
        which += f" of the smallest size class, D = {smallest_diameter(case['particles']):.6g} m"
    return tc / factor, (f"shortest damped contact duration {tc:.6g} s "
                         f"({which}) / run.timestep_factor {factor:g}")


def steps(interval: float, dt: float) -> int:
    """Whole number of steps nearest to ``interval`` seconds (at least one)."""
    return max(1, int(round(interval / dt)))
