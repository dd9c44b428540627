"""A sphere spun in place on a frictionless plane (mu = 0): the rolling torque mu_r Fn R* of CDT
and EPSD, about a horizontal and a tilted axis, and the torsion that must stay zero.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from slitflow import physics
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import PAPER, G, plane_scenario, resting_atom


def build_spin(full: bool) -> list[Scenario]:
    w = 5.0
    out = []
    for model in ("cdt", "epsd"):
        c = replace(PAPER, rolling=model, friction_pw=0.0)
        out.append(plane_scenario(f"{model}", c, resting_atom(c, omega=(0.0, w, 0.0)),
                                  0.04, 1.0e-5, tilt=0.0, model=model))
        s2 = math.sqrt(0.5)
        out.append(plane_scenario(f"{model}, 45 deg tilted axis", c,
                                  resting_atom(c, omega=(w * s2, 0.0, w * s2)),
                                  0.04, 1.0e-5, tilt=45.0, model=model))
    return out if full else out[1:2]


def evaluate_spin(scns, ligs, kers) -> Result:
    rows = []
    for scn, lg, kr in zip(scns, ligs, kers, strict=True):
        c = scn.contact
        m = physics.sphere_mass(c.diameter, c.density)
        r = 0.5 * c.diameter
        full_torque = c.rolling_friction_pw * m * G * r
        tilt = math.radians(scn.meta["tilt"])
        # CDT computes mu_r Fn R along w / |w| and then drops the normal part; EPSD's spring
        # sees only the tangential spin and saturates at the full mobilisation torque.
        expect = full_torque
        label = ("rolling_torque x |w|/|w_t|" if scn.meta["model"] == "cdt" and tilt
                 else "rolling_torque")

        def measure(tr, cdt=scn.meta["model"] == "cdt"):
            t, tq, w = tr["t"], tr["torque"][:, 0], tr["omega"][:, 0]
            win = (t > 0.005) & (t < 0.03)
            tt = np.linalg.norm(tq[win][:, :2], axis=1)
            if cdt:
                # CDT: |M_t| = mu_r Fn R |w_t| / |w|; undo the instantaneous projection factor
                tt = tt * np.linalg.norm(w[win], axis=1) / np.linalg.norm(w[win][:, :2], axis=1)
            return float(tt.mean()), float(np.abs(tq[win][:, 2]).max())

        a, b = measure(lg), measure(kr)
        rows.append(Row("spin", f"{label} ({scn.name})", "N m", expect, a[0], b[0],
                        timestep=scn.dt, note="mu = 0; |M| = mu_r Fn R* (Eq. 1)"))
        if scn.meta["tilt"]:
            rows.append(Row("spin", f"torsion_torque ({scn.name})", "N m", 0.0, a[1], b[1],
                            timestep=scn.dt, scale=full_torque,
                            note="torsion removed; error relative to mu_r Fn R*"))
    return Result(rows, {})


register(Benchmark("spin", "Sphere spun in place (mu = 0): rolling torque", build_spin,
                   evaluate_spin))
