"""The paper's linear spring-dashpot (Table 1) in head-on impacts, particle-particle and
particle-wall: contact time and restitution against the closed form.
"""

from __future__ import annotations

from dataclasses import replace

from slitflow import physics
from slitflow.verify import analysis
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import PAPER, impact_scenario


def build_paper_linear(full: bool) -> list[Scenario]:
    c = replace(PAPER, rolling="off")
    m = physics.sphere_mass(c.diameter, c.density)
    pp = impact_scenario("particle-particle", c, True, 1.0,
                         physics.hooke_contact_time(c.kn, m / 2, c.restitution_pp), 1000)
    pw = impact_scenario("particle-wall", c, False, 1.0,
                         physics.hooke_contact_time(c.kn, m, c.restitution_pw), 1000)
    return [pp, pw]


def evaluate_paper_linear(scns, ligs, kers) -> Result:
    rows = []
    for scn, lg, kr in zip(scns, ligs, kers, strict=True):
        pair = scn.meta["pair"]
        c = scn.contact
        m = physics.sphere_mass(c.diameter, c.density)
        m_eff = m / 2 if pair else m
        r = 0.5 * c.diameter
        a, b = analysis.impact(lg, r, pair), analysis.impact(kr, r, pair)
        tc = physics.hooke_contact_time(c.kn, m_eff, c.restitution_pp)
        rows.append(Row("paper_linear", f"contact_time ({scn.name})", "s", tc,
                        a["contact_time"], b["contact_time"], timestep=scn.dt,
                        note="pi / sqrt(kn/m* - (gamma_n/2)^2) (Luding 2008)"))
        rows.append(Row("paper_linear", f"restitution ({scn.name})", "-", c.restitution_pp,
                        a["restitution"], b["restitution"], timestep=scn.dt,
                        note="Table 1, zeta = 0.2"))
    return Result(rows, {})


register(Benchmark("paper_linear", "Paper's linear spring-dashpot: contact time, restitution",
                   build_paper_linear, evaluate_paper_linear))
