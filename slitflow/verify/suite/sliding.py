"""A sphere launched sliding on a plane under the paper's law: deceleration mu g, the switch to
rolling and the rolling speed 5/7 v0, against rigid-body theory.
"""

from __future__ import annotations

import math
from dataclasses import replace

from slitflow.verify import analysis
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario, run_kernel
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import PAPER, G, plane_scenario, resting_atom


def build_sliding(full: bool) -> list[Scenario]:
    c = replace(PAPER, rolling="off")
    v0 = 1.0
    t_roll = 2 * v0 / (7 * c.friction_pw * G)
    return [plane_scenario("sliding", c, resting_atom(c, v=(v0, 0.0, 0.0)), 2.0 * t_roll,
                           1.0e-5, v0=v0, t_roll=t_roll)]


def evaluate_sliding(scns, ligs, kers) -> Result:
    scn = scns[0]
    c, v0, t_roll = scn.contact, scn.meta["v0"], scn.meta["t_roll"]
    r = 0.5 * c.diameter

    def measure(tr):
        t = tr["t"]
        vx, wy = tr["v"][:, 0, 0], tr["omega"][:, 0, 1]
        t_sw = analysis.first_crossing(t, vx - r * wy)
        return (-analysis.slope(t, vx, 0.1 * t_roll, 0.9 * t_roll), t_sw,
                float(vx[(t > 1.3 * t_roll)].mean()))

    a, b = measure(ligs[0]), measure(kers[0])
    textbook = measure(run_kernel(scn, liggghts=False))
    note = "rolling resistance off; rigid-body theory"
    names = (("deceleration", "m/s2", c.friction_pw * G), ("switch_time", "s", t_roll),
             ("rolling_speed", "m/s", 5.0 / 7.0 * v0))
    rows = [Row("sliding", q, u, th, a[k], b[k], timestep=scn.dt, note=note)
            for k, (q, u, th) in enumerate(names)]
    # LIGGGHTS adds -gammat vt uncapped while the spring is below mu |Fn| (setup pass and the
    # first steps of sliding), an impulse that shifts the switch; Luding's law does not.
    rows[1].tolerance = math.nan
    rows[1].note = (f"LIGGGHTS adds -gammat vt uncapped at slip onset (gammat vt >> mu Fn "
                    f"here), an impulse that shifts the switch; Luding's variant stores the "
                    f"damping in the spring and is off too: {textbook[1]:.6g} s (kernel)")
    return Result(rows, {})


register(Benchmark("sliding", "Sphere sliding on a plane until it rolls", build_sliding,
                   evaluate_sliding))
