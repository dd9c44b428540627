"""Set-ups several benchmarks share: materials, the paper's law, impacts and spheres on a plane.

Chung & Ooi (2011), Table 1, gives the materials; the paper's own linear law (Table 1: kN = 1e6
N/m, kS = 2/7 kN, e = 0.2, mu = 0.577, mu_r = 0.0678 / 0.1356, D = 0.1 m, rho = 2500 kg/m3) is
:data:`PAPER`. Time steps are chosen from the contact time so that every contact is resolved.
"""

from __future__ import annotations

import math

from slitflow import physics
from slitflow.physics import GRAVITY as G
from slitflow.prepare.contact import ContactInput
from slitflow.verify.scenario import Atom, Scenario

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


def hertz_input(mat: str, diameter: float, restitution: float = 1.0, rigid_wall: bool = True,
                **kw) -> ContactInput:
    m = MATERIALS[mat]
    return ContactInput(model="hertz", diameter=diameter, density=m["rho"],
                        youngs_modulus=m["E"], poisson_ratio=m["nu"],
                        wall_youngs_modulus=RIGID if rigid_wall else m["E"],
                        wall_poisson_ratio=m["nu"], restitution_pp=restitution,
                        restitution_pw=restitution, rolling="off", **kw)


def impact_scenario(name, c: ContactInput, pair: bool, speed: float, t_c: float,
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


def wall_contact_time(c: ContactInput, speed: float) -> float:
    m = physics.sphere_mass(c.diameter, c.density)
    if c.model == "hooke":
        return physics.hooke_contact_time(c.kn, m, c.restitution_pw)
    y = physics.effective_youngs(c.youngs_modulus, c.poisson_ratio, c.wall_youngs_modulus,
                                 c.wall_poisson_ratio)
    return physics.hertz_contact_time(m, 0.5 * c.diameter, y, speed)


def resting_atom(c: ContactInput, v=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0)) -> Atom:
    """A sphere at its static overlap m g / kn on the floor."""
    m = physics.sphere_mass(c.diameter, c.density)
    z = 0.5 * c.diameter - m * G / c.kn
    return Atom(x=(0.0, 0.0, z), v=v, omega=omega, diameter=c.diameter, density=c.density)


def plane_scenario(name, c, atom, duration, dt, **meta) -> Scenario:
    r = 0.5 * c.diameter
    steps = int(round(duration / dt))
    span = 1.5 * (abs(atom.v[0]) * duration) + 4 * r
    return Scenario(name=name, contact=c, atoms=(atom,), dt=dt, steps=steps, every=10,
                    floor=True, gravity=G, box=(-span, span, -4 * r, 4 * r, -r, 4 * r),
                    meta=dict(meta))
