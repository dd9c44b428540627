"""Elastic Hertz impacts (Chung & Ooi 2011, tests 1 and 2): two spheres head on, and one sphere on
a rigid plane; maximum overlap, maximum force and contact time against Hertz theory.
"""

from __future__ import annotations

import numpy as np

from slitflow import physics
from slitflow.prepare.contact import ContactInput
from slitflow.verify import analysis
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import hertz_input, impact_scenario


def _hertz_theory(c: ContactInput, pair: bool, speed: float):
    m = physics.sphere_mass(c.diameter, c.density)
    r = 0.5 * c.diameter
    m_eff = physics.effective_mass(m, m if pair else None)
    r_eff = physics.effective_radius(r, r if pair else None)
    y = physics.effective_youngs(c.youngs_modulus, c.poisson_ratio,
                                 c.youngs_modulus if pair else None, c.poisson_ratio)
    return m_eff, r_eff, y, {
        "max_overlap": physics.hertz_max_overlap(m_eff, r_eff, y, speed),
        "max_force": physics.hertz_max_force(m_eff, r_eff, y, speed),
        "contact_time": physics.hertz_contact_time(m_eff, r_eff, y, speed),
    }


def _build_elastic(pair: bool, materials, diameter, speed):
    def build(full: bool) -> list[Scenario]:
        out = []
        for mat in materials:
            c = hertz_input(mat, diameter)
            *_, th = _hertz_theory(c, pair, speed)
            out.append(impact_scenario(mat, c, pair, speed, th["contact_time"], mat=mat))
        return out
    return build


def _evaluate_elastic(bench: str):
    units = {"max_overlap": "m", "max_force": "N", "contact_time": "s"}

    def evaluate(scns, ligs, kers) -> Result:
        rows, curves = [], []
        for scn, lg, kr in zip(scns, ligs, kers, strict=True):
            pair = scn.meta["pair"]
            r = 0.5 * scn.atoms[0].diameter
            m_eff, r_eff, y, th = _hertz_theory(scn.contact, pair, scn.meta["speed"])
            a, b = analysis.impact(lg, r, pair), analysis.impact(kr, r, pair)
            for q, unit in units.items():
                rows.append(Row(bench, f"{q} ({scn.name})", unit, th[q], a[q], b[q],
                                timestep=scn.dt,
                                note="Hertz, e = 1; t_c = 2.868 (m*^2/(R* Y*^2 v))^0.2"
                                if q == "contact_time" else "Hertz, e = 1"))
            curves.append(dict(label=scn.name, y_eff=y, r_eff=r_eff,
                               liggghts=(analysis.overlap(lg, r, pair),
                                         np.linalg.norm(lg["f"][:, 0], axis=1)),
                               kernel=(analysis.overlap(kr, r, pair),
                                       np.linalg.norm(kr["f"][:, 0], axis=1))))
        return Result(rows, {"force_overlap": curves})
    return evaluate


register(Benchmark("hertz_pp", "Elastic normal impact of two spheres (Chung & Ooi test 1)",
                   _build_elastic(True, ("glass", "limestone"), 0.02, 20.0),
                   _evaluate_elastic("hertz_pp")))
register(Benchmark("hertz_pw", "Elastic normal impact of a sphere on a rigid plane (test 2)",
                   _build_elastic(False, ("aluminium", "magnesium"), 0.2, 0.2),
                   _evaluate_elastic("hertz_pw")))
