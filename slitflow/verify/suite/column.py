"""A static column of stacked spheres on the floor: the floor force against the weight, and the
energy and drift left once it has settled.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from slitflow.verify.compare import Row
from slitflow.verify.scenario import Atom, Scenario
from slitflow.verify.suite.base import Benchmark, Result, register
from slitflow.verify.suite.setups import PAPER, G

COLUMN = dict(n=3, spin=1.0, duration=0.3, fast_duration=0.15, dt=2.0e-5)


def build_column(full: bool) -> list[Scenario]:
    """Three spheres stacked on one vertical line on the floor, just touching (zero overlap),
    each spun at ``spin`` rad/s about y; CDT and EPSD (``fast``: CDT over a shorter run).

    Why this set-up: the centres lie exactly on the z axis, so every contact normal is vertical
    and gravity has no lateral component; the spin is the only perturbation. It slips every
    contact, so friction and rolling resistance must absorb it under the column's weight. The
    column survives the sub-millimetre drift this leaves because rolling resistance holds it:
    a sphere on a sphere at contact angle theta needs a rolling torque ``tan(theta) <= mu_r``
    (Ai et al. 2011, Powder Technol. 206:269), and under EPSD the rolling spring
    ``kr = 2.25 kn mu_r^2 R*^2`` (6.5 N m/rad pair, 103 N m/rad floor) must beat the toppling
    stiffness ``W_above h_above`` of the spheres above each contact: 2.6 and 5.8 N m/rad for
    three spheres, but 10 N m/rad at the first pair contact of a five-sphere column, which does
    topple slowly under EPSD (tried). Side walls would add contacts of unknown load.
    """
    o = COLUMN
    duration = o["duration"] if full else o["fast_duration"]
    out = []
    for model in ("cdt", "epsd"):
        c = replace(PAPER, rolling=model)
        r = 0.5 * c.diameter
        atoms = tuple(Atom(x=(0.0, 0.0, r + 2 * r * k), omega=(0.0, o["spin"], 0.0),
                           diameter=c.diameter, density=c.density) for k in range(o["n"]))
        h = 2 * r * o["n"]
        out.append(Scenario(name=model, contact=c, atoms=atoms, dt=o["dt"],
                            steps=int(round(duration / o["dt"])), every=20, floor=True,
                            gravity=G, box=(-4 * r, 4 * r, -4 * r, 4 * r, -r, h + 2 * r),
                            meta=dict(model=model)))
    return out if full else out[:1]


def _column_energy(scn: Scenario, tr) -> np.ndarray:
    """Translational plus rotational kinetic energy of all spheres per frame (I = 2/5 m r^2)."""
    m = np.array([a.mass for a in scn.atoms])
    inertia = 0.4 * m * np.array([0.5 * a.diameter for a in scn.atoms]) ** 2
    return (0.5 * (m[None, :] * (tr["v"] ** 2).sum(2)).sum(1)
            + 0.5 * (inertia[None, :] * (tr["omega"] ** 2).sum(2)).sum(1))


def evaluate_column(scns, ligs, kers) -> Result:
    """Floor force (mean over the last third of the run, after the column has settled) against
    the weight N m g, and the kinetic + rotational energy left over the last tenth, as a
    fraction scale of the spin energy put in (``E0``)."""
    rows, curves = [], []
    for scn, lg, kr in zip(scns, ligs, kers, strict=True):
        weight = sum(a.mass for a in scn.atoms) * G
        e0 = float(_column_energy(scn, kr)[0])
        t_end = scn.steps * scn.dt

        def measure(tr, t_end=t_end, scn=scn):
            t, fz = tr["t"], tr["fwall"][:, :, 2].sum(1)
            e = _column_energy(scn, tr)
            return (float(fz[t >= 2 / 3 * t_end].mean()), float(e[t >= 0.9 * t_end].mean()),
                    float(np.abs(tr["x"][-1, :, :2]).max()))

        a, b = measure(lg), measure(kr)
        model = scn.meta["model"]
        rows.append(Row("column", f"floor_force ({model})", "N", weight, a[0], b[0],
                        timestep=scn.dt,
                        note=f"{len(scn.atoms)} spheres at rest: floor carries N m g; "
                             f"fix wall/gran store_force, mean over t >= {2 / 3 * t_end:.2g} s"))
        if model == "cdt":
            note = ("CDT's torque keeps mu_r Fn R as w -> 0 and flips with w every step: "
                    "chatter, no rest state (Ai et al. 2011); scales with dt")
        else:
            note = ("EPSD has a rest state, but the column's rocking mode on the rolling "
                    "springs decays slowly (e-fold ~0.7 s, docs); reference only")
        rows.append(Row("column", f"residual_energy ({model})", "J", 0.0, a[1], b[1],
                        tolerance=math.nan, timestep=scn.dt, scale=e0,
                        note=f"kinetic + rotational, mean over the last 10 % of "
                             f"{t_end:.2g} s; E0 = {e0:.4g} J (initial spin); {note}"))
        rows.append(Row("column", f"lateral_drift ({model})", "m", 0.0, a[2], b[2],
                        tolerance=math.nan, timestep=scn.dt, scale=0.5 * scn.atoms[0].diameter,
                        note="max |x|, |y| of any centre at the end; column upright if << R "
                             "(errors relative to R)"))
        for code, tr in (("LIGGGHTS", lg), ("kernel", kr)):
            curves.append(dict(label=f"{model} {code}", t=tr["t"],
                               force=tr["fwall"][:, :, 2].sum(1) / weight,
                               energy=_column_energy(scn, tr) / e0))
    return Result(rows, {"column": curves})


register(Benchmark("column", "Static column of stacked spheres on the floor: floor force, rest",
                   build_column, evaluate_column))
