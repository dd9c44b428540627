"""The verification benchmarks: set-ups, theory and the quantities compared.

Chung & Ooi (2011), *Benchmark tests for verifying discrete element modelling codes at particle
impact level*, Granular Matter 13:643-656, tests 1, 2, 3 and 6, and the paper's own linear law
(Table 1: kN = 1e6 N/m, kS = 2/7 kN, e = 0.2, mu = 0.577, mu_r = 0.0678 / 0.1356, D = 0.1 m,
rho = 2500 kg/m3) in sliding, rolling and spinning tests on a plane and in a static column of
stacked spheres (issue benchmark 9).

Each benchmark builds :class:`~slitflow.verify.scenario.Scenario` objects (``fast`` selects the
small subset run by the test suite) and turns the two trajectories of each into
:class:`~slitflow.verify.compare.Row` objects. Time steps resolve the contact (stated per row).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from slitflow import physics
from slitflow.prepare.contact import ContactInput
from slitflow.verify import analysis, theory
from slitflow.verify.compare import Row
from slitflow.verify.scenario import Atom, Scenario, run_kernel

G = 9.81
RIGID = 1.0e30  # Young's modulus [Pa] standing for a rigid wall (Y* then equals the grain's)

# Chung & Ooi (2011), Table 1
MATERIALS = {
    "glass": dict(E=48.0e9, nu=0.20, rho=2800.0),
    "limestone": dict(E=20.0e9, nu=0.25, rho=2500.0),
    "aluminium": dict(E=70.0e9, nu=0.33, rho=2700.0),
    "magnesium": dict(E=40.0e9, nu=0.35, rho=1800.0),
    "alumina": dict(E=380.0e9, nu=0.23, rho=4000.0),
}

PAPER = ContactInput(model="hooke", diameter=0.1, density=2500.0)


@dataclass
class Result:
    rows: list[Row]
    plots: dict


@dataclass(frozen=True)
class Benchmark:
    name: str
    title: str
    build: Callable[[bool], list[Scenario]]
    evaluate: Callable[[list[Scenario], list[dict], list[dict]], Result]


def _hertz_input(mat: str, diameter: float, restitution: float = 1.0, rigid_wall: bool = True,
                 **kw) -> ContactInput:
    m = MATERIALS[mat]
    return ContactInput(model="hertz", diameter=diameter, density=m["rho"],
                        youngs_modulus=m["E"], poisson_ratio=m["nu"],
                        wall_youngs_modulus=RIGID if rigid_wall else m["E"],
                        wall_poisson_ratio=m["nu"], restitution_pp=restitution,
                        restitution_pw=restitution, rolling="off", **kw)


# ---- 1 + 2: elastic Hertz impacts -------------------------------------------------------------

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


def _impact_scenario(name, c: ContactInput, pair: bool, speed: float, t_c: float,
                     resolution: int = 2000, **meta) -> Scenario:
    """Head-on impact at relative normal ``speed``: two spheres along x, or one onto z = 0."""
    r = 0.5 * c.diameter
    dt = t_c / resolution
    gap = 20 * dt * speed          # about 20 steps of free flight before contact
    steps = int(math.ceil((gap / speed + 1.25 * t_c) / dt))
    if pair:
        s = 0.5 * gap
        atoms = (Atom(x=(-(r + s), 0.0, 0.0), v=(0.5 * speed, 0.0, 0.0), diameter=c.diameter,
                      density=c.density),
                 Atom(x=(r + s, 0.0, 0.0), v=(-0.5 * speed, 0.0, 0.0), diameter=c.diameter,
                      density=c.density))
        box = (-6 * r, 6 * r, -2 * r, 2 * r, -2 * r, 2 * r)
    else:
        atoms = (Atom(x=(0.0, 0.0, r + gap), v=(0.0, 0.0, -speed), diameter=c.diameter,
                      density=c.density),)
        box = (-2 * r, 2 * r, -2 * r, 2 * r, -r, 4 * r)
    return Scenario(name=name, contact=c, atoms=atoms, dt=dt, steps=steps, floor=not pair,
                    box=box, meta=dict(pair=pair, speed=speed, **meta))


def _build_elastic(pair: bool, materials, diameter, speed):
    def build(full: bool) -> list[Scenario]:
        out = []
        for mat in materials:
            c = _hertz_input(mat, diameter)
            *_, th = _hertz_theory(c, pair, speed)
            out.append(_impact_scenario(mat, c, pair, speed, th["contact_time"], mat=mat))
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


# ---- 3 + 5: damped normal impacts ----------------------------------------------------------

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


def _wall_contact_time(c: ContactInput, speed: float) -> float:
    m = physics.sphere_mass(c.diameter, c.density)
    if c.model == "hooke":
        return physics.hooke_contact_time(c.kn, m, c.restitution_pw)
    y = physics.effective_youngs(c.youngs_modulus, c.poisson_ratio, c.wall_youngs_modulus,
                                 c.wall_poisson_ratio)
    return physics.hertz_contact_time(m, 0.5 * c.diameter, y, speed)


def build_restitution(full: bool) -> list[Scenario]:
    out = []
    for model, limit in VARIANTS if full else VARIANTS[:2] + VARIANTS[3:]:
        for e in E_FULL if full else E_FAST:
            if model == "hertz" and e <= 0.05:
                e = 0.051  # LIGGGHTS: "0.05 < coefficientRestitution <= 1 required" for Hertz
            c = _damped_input(model, e, limit)
            t_c = _wall_contact_time(c, 1.0)
            name = f"{model}{'_limited' if limit else ''}_e{e:g}"
            scn = _impact_scenario(name, c, False, 1.0, t_c, resolution=1000, model=model,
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


def build_paper_linear(full: bool) -> list[Scenario]:
    c = replace(PAPER, rolling="off")
    m = physics.sphere_mass(c.diameter, c.density)
    pp = _impact_scenario("particle-particle", c, True, 1.0,
                          physics.hooke_contact_time(c.kn, m / 2, c.restitution_pp), 1000)
    pw = _impact_scenario("particle-wall", c, False, 1.0,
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


# ---- 4: oblique impact -------------------------------------------------------------------------

ANGLES_FULL = (5, 15, 25, 35, 45, 55, 65, 75, 85)
ANGLES_FAST = (15, 65)
OBLIQUE = dict(mat="alumina", diameter=5.0e-3, speed=3.9, mu=0.092, e=0.98)


def build_oblique(full: bool) -> list[Scenario]:
    o = OBLIQUE
    c = _hertz_input(o["mat"], o["diameter"], restitution=o["e"], friction_pp=o["mu"],
                     friction_pw=o["mu"])
    out = []
    for ang in ANGLES_FULL if full else ANGLES_FAST:
        a = math.radians(ang)
        vn, vt = o["speed"] * math.cos(a), o["speed"] * math.sin(a)
        t_c = _wall_contact_time(c, vn)
        s = _impact_scenario(f"{ang}deg", c, False, vn, t_c, resolution=1000, angle=ang)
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


# ---- 6-8: the paper's law on a plane ----------------------------------------------------------

def _resting_atom(c: ContactInput, v=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0)) -> Atom:
    """A sphere at its static overlap m g / kn on the floor."""
    m = physics.sphere_mass(c.diameter, c.density)
    z = 0.5 * c.diameter - m * G / c.kn
    return Atom(x=(0.0, 0.0, z), v=v, omega=omega, diameter=c.diameter, density=c.density)


def _plane_scenario(name, c, atom, duration, dt, **meta) -> Scenario:
    r = 0.5 * c.diameter
    steps = int(round(duration / dt))
    span = 1.5 * (abs(atom.v[0]) * duration) + 4 * r
    return Scenario(name=name, contact=c, atoms=(atom,), dt=dt, steps=steps, every=10,
                    floor=True, gravity=G, box=(-span, span, -4 * r, 4 * r, -r, 4 * r),
                    meta=dict(meta))


def build_sliding(full: bool) -> list[Scenario]:
    c = replace(PAPER, rolling="off")
    v0 = 1.0
    t_roll = 2 * v0 / (7 * c.friction_pw * G)
    return [_plane_scenario("sliding", c, _resting_atom(c, v=(v0, 0.0, 0.0)), 2.0 * t_roll,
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


def build_rolling(full: bool) -> list[Scenario]:
    v0 = 0.2
    out = []
    for model in ("cdt", "epsd"):
        c = replace(PAPER, rolling=model)
        a = 5.0 / 7.0 * c.rolling_friction_pw * G
        r = 0.5 * c.diameter
        t_stop = v0 / a
        out.append(_plane_scenario(model, c, _resting_atom(c, v=(v0, 0, 0), omega=(0, v0 / r, 0)),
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


def build_spin(full: bool) -> list[Scenario]:
    w = 5.0
    out = []
    for model in ("cdt", "epsd"):
        c = replace(PAPER, rolling=model, friction_pw=0.0)
        out.append(_plane_scenario(f"{model}", c, _resting_atom(c, omega=(0.0, w, 0.0)),
                                   0.04, 1.0e-5, tilt=0.0, model=model))
        s2 = math.sqrt(0.5)
        out.append(_plane_scenario(f"{model}, 45 deg tilted axis", c,
                                   _resting_atom(c, omega=(w * s2, 0.0, w * s2)),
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

# ---- 9: static column --------------------------------------------------------------------------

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


BENCHMARKS: dict[str, Benchmark] = {b.name: b for b in (
    Benchmark("hertz_pp", "Elastic normal impact of two spheres (Chung & Ooi test 1)",
              _build_elastic(True, ("glass", "limestone"), 0.02, 20.0),
              _evaluate_elastic("hertz_pp")),
    Benchmark("hertz_pw", "Elastic normal impact of a sphere on a rigid plane (test 2)",
              _build_elastic(False, ("aluminium", "magnesium"), 0.2, 0.2),
              _evaluate_elastic("hertz_pw")),
    Benchmark("restitution", "Damped normal impact: restitution out vs in (test 3)",
              build_restitution, evaluate_restitution),
    Benchmark("oblique", "Oblique impact on a plane (test 6)", build_oblique, evaluate_oblique),
    Benchmark("paper_linear", "Paper's linear spring-dashpot: contact time, restitution",
              build_paper_linear, evaluate_paper_linear),
    Benchmark("sliding", "Sphere sliding on a plane until it rolls", build_sliding,
              evaluate_sliding),
    Benchmark("rolling", "Sphere rolling on a plane under CDT / EPSD", build_rolling,
              evaluate_rolling),
    Benchmark("spin", "Sphere spun in place (mu = 0): rolling torque", build_spin,
              evaluate_spin),
    Benchmark("column", "Static column of stacked spheres on the floor: floor force, rest",
              build_column, evaluate_column),
)}
