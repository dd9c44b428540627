"""Oblique impact on a plane (Chung & Ooi 2011, test 6): tangential restitution and rebound spin
against the rigid-body theory, in the sliding and the sticking regime.
"""

from __future__ import annotations

import math
from dataclasses import replace

from slitflow.verify import theory
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import hertz_input, impact_scenario, wall_contact_time

ANGLES_FULL = (5, 15, 25, 35, 45, 55, 65, 75, 85)
ANGLES_FAST = (15, 65)
OBLIQUE = dict(mat="alumina", diameter=5.0e-3, speed=3.9, mu=0.092, e=0.98)


def build_oblique(full: bool) -> list[Scenario]:
    o = OBLIQUE
    c = hertz_input(o["mat"], o["diameter"], restitution=o["e"], friction_pp=o["mu"],
                    friction_pw=o["mu"])
    out = []
    for ang in ANGLES_FULL if full else ANGLES_FAST:
        a = math.radians(ang)
        vn, vt = o["speed"] * math.cos(a), o["speed"] * math.sin(a)
        t_c = wall_contact_time(c, vn)
        s = impact_scenario(f"{ang}deg", c, False, vn, t_c, resolution=1000, angle=ang)
        atom = replace(s.atoms[0], v=(vt, 0.0, -vn))
        r = 0.5 * o["diameter"]
        span = vt * s.steps * s.dt + r
        out.append(replace(s, atoms=(atom,), box=(-2 * r, 2 * r + span, -2 * r, 2 * r, -r, 4 * r)))
    return out


def evaluate_oblique(scns, ligs, kers) -> Result:
    o = OBLIQUE
    r = 0.5 * o["diameter"]
    rows, pts = [], []
    for scn, lg, kr in zip(scns, ligs, kers, strict=True):
        ang = scn.meta["angle"]
        th = theory.oblique_rigid(ang, o["speed"], r, o["mu"], o["e"])
        vt0 = scn.atoms[0].v[0]
        vals = {}
        for key, tr in (("liggghts", lg), ("kernel", kr)):
            vals[key] = (tr["v"][-1, 0, 0] / vt0, tr["omega"][-1, 0, 1])
        tol = 0.01 if th["sliding"] else math.nan
        note = ("sliding: rigid-body limit" if th["sliding"] else
                "sticking: tangential compliance, rigid-body value for reference "
                "(Maw et al. 1976)")
        rows.append(Row("oblique", f"tangential_restitution ({ang} deg)", "-",
                        th["tangential_restitution"], vals["liggghts"][0], vals["kernel"][0],
                        tolerance=tol, timestep=scn.dt, note=note))
        rows.append(Row("oblique", f"rebound_spin ({ang} deg)", "rad/s", th["spin"],
                        vals["liggghts"][1], vals["kernel"][1], tolerance=tol,
                        timestep=scn.dt, note=note))
        pts.append(dict(angle=ang, theory=th["tangential_restitution"],
                        liggghts=vals["liggghts"][0], kernel=vals["kernel"][0],
                        critical=th["critical_angle_deg"]))
    return Result(rows, {"oblique": pts})


register(Benchmark("oblique", "Oblique impact on a plane (test 6)", build_oblique,
                   evaluate_oblique))
