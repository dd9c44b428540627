"""A sphere rolling on a plane under CDT and EPSD rolling resistance: deceleration 5/7 mu_r g and
stopping distance, against rigid-body theory.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from slitflow.verify import analysis
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import PAPER, G, plane_scenario, resting_atom


def build_rolling(full: bool) -> list[Scenario]:
    v0 = 0.2
    out = []
    for model in ("cdt", "epsd"):
        c = replace(PAPER, rolling=model)
        a = 5.0 / 7.0 * c.rolling_friction_pw * G
        r = 0.5 * c.diameter
        t_stop = v0 / a
        out.append(plane_scenario(model, c, resting_atom(c, v=(v0, 0, 0), omega=(0, v0 / r, 0)),
                                  1.15 * t_stop, 2.0e-5, v0=v0, a=a, t_stop=t_stop))
    return out if full else out[:1]


def evaluate_rolling(scns, ligs, kers) -> Result:
    rows = []
    for scn, lg, kr in zip(scns, ligs, kers, strict=True):
        v0, acc, t_stop = scn.meta["v0"], scn.meta["a"], scn.meta["t_stop"]

        def measure(tr, t_stop=t_stop):
            t, vx, x = tr["t"], tr["v"][:, 0, 0], tr["x"][:, 0, 0]
            ts = analysis.first_crossing(t, vx)
            return (-analysis.slope(t, vx, 0.1 * t_stop, 0.7 * t_stop),
                    float(np.interp(ts, t, x) - x[0]))

        a, b = measure(lg), measure(kr)
        note = f"{scn.name}: a = 5/7 mu_r g (rigid body, I = 2/5 m R^2)"
        rows.append(Row("rolling", f"deceleration ({scn.name})", "m/s2", acc, a[0], b[0],
                        timestep=scn.dt, note=note))
        epsd = scn.name != "cdt"
        rows.append(Row("rolling", f"stopping_distance ({scn.name})", "m", v0**2 / (2 * acc),
                        a[1], b[1], timestep=scn.dt, tolerance=math.nan if epsd else 0.01,
                        note="v0^2 / (2 a)" + (
                            "; EPSD's viscous torque is uncapped while the spring loads "
                            "(first ~10 steps): an onset impulse, reference only" if epsd
                            else "")))
    return Result(rows, {})


register(Benchmark("rolling", "Sphere rolling on a plane under CDT / EPSD", build_rolling,
                   evaluate_rolling))
