"""Damped normal impacts on a plane (Chung & Ooi 2011, test 3): restitution out against
restitution in, for the linear and the Hertz law, with and without ``limitForce``.
"""

from __future__ import annotations

import math
from dataclasses import replace

from slitflow import physics
from slitflow.prepare.contact import ContactInput
from slitflow.verify import analysis, theory
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import PAPER, impact_scenario, wall_contact_time


def _damped_input(model: str, e: float, limit: bool) -> ContactInput:
    if model == "hooke":
        return replace(PAPER, restitution_pp=e, restitution_pw=e, rolling="off",
                       limit_force=limit)
    return replace(PAPER, model="hertz", restitution_pp=e, restitution_pw=e, rolling="off",
                   limit_force=limit, youngs_modulus=1.0e8, poisson_ratio=0.25,
                   wall_youngs_modulus=1.0e8, wall_poisson_ratio=0.25)


E_FULL = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
E_FAST = (0.2,)
VARIANTS = (("hooke", False), ("hooke", True), ("hertz", False), ("hertz", True))


def build_restitution(full: bool) -> list[Scenario]:
    out = []
    for model, limit in VARIANTS if full else VARIANTS[:2] + VARIANTS[3:]:
        for e in E_FULL if full else E_FAST:
            if model == "hertz" and e <= 0.05:
                e = 0.051  # LIGGGHTS: "0.05 < coefficientRestitution <= 1 required" for Hertz
            c = _damped_input(model, e, limit)
            t_c = wall_contact_time(c, 1.0)
            name = f"{model}{'_limited' if limit else ''}_e{e:g}"
            scn = impact_scenario(name, c, False, 1.0, t_c, resolution=1000, model=model,
                                  limit=limit, e=e)
            if model == "hertz":
                # strongly damped Hertz contacts last longer than the elastic t_c
                scn = replace(scn, steps=3 * scn.steps)
            out.append(scn)
    return out


def _restitution_theory(scn: Scenario) -> tuple[float, float, str]:
    """(restitution, overlap duration, note) for the linear or Hertz damped impact."""
    c, e, limit = scn.contact, scn.meta["e"], scn.meta["limit"]
    m = physics.sphere_mass(c.diameter, c.density)
    if c.model == "hooke":
        if not limit or e == 1.0:
            return e, physics.hooke_contact_time(c.kn, m, e), "closed form (Luding 2008)"
        lim = theory.hooke_limited(c.kn, m, physics.hooke_gamma(c.kn, m, e), 1.0)
        return lim["restitution"], lim["contact_time"], "force limit: Schwager & Poeschel 2007"
    e_out = float(theory.hertz_damped_restitution([e], limit)[0])
    note = ("force limit: exact quadrature of the model ODE" if limit
            else "quadrature of the model ODE (equals e_in)")
    return e_out, math.nan, note


def evaluate_restitution(scns, ligs, kers) -> Result:
    rows, pts = [], []
    for scn, lg, kr in zip(scns, ligs, kers, strict=True):
        r = 0.5 * scn.atoms[0].diameter
        a, b = analysis.impact(lg, r, False), analysis.impact(kr, r, False)
        e_th, tc_th, note = _restitution_theory(scn)
        label = f"{scn.meta['model']}{', limitForce' if scn.meta['limit'] else ''}"
        rows.append(Row("restitution", f"e_out ({label}, e_in = {scn.meta['e']:g})", "-",
                        e_th, a["restitution"], b["restitution"], timestep=scn.dt, note=note))
        if math.isfinite(tc_th):
            rows.append(Row("restitution", f"contact_time ({label}, e_in = {scn.meta['e']:g})",
                            "s", tc_th, a["contact_time"], b["contact_time"], timestep=scn.dt,
                            note=note))
        pts.append(dict(variant=label, e_in=scn.meta["e"], theory=e_th,
                        liggghts=a["restitution"], kernel=b["restitution"]))
    return Result(rows, {"restitution": pts})


register(Benchmark("restitution", "Damped normal impact: restitution out vs in (test 3)",
                   build_restitution, evaluate_restitution))
