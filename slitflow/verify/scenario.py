"""One benchmark set-up, runnable on LIGGGHTS and on the reference kernel alike.

A :class:`Scenario` holds the contact inputs (a
:class:`slitflow.prepare.contact.ContactInput`, the study code path), the spheres, whether there
is a floor (the plane z = 0, atom type 2), gravity and the time step. :func:`run_kernel` turns
the same :func:`slitflow.prepare.contact.contact_settings` tables LIGGGHTS receives into kernel
laws, so both codes see identical numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from slitflow import physics
from slitflow.kernel import Plane, Simulation, law_from_settings
from slitflow.prepare.contact import ContactInput, contact_settings


@dataclass(frozen=True)
class Atom:
    """One sphere: position, velocity, spin (SI) and size/density."""

    x: tuple[float, float, float]
    v: tuple[float, float, float] = (0.0, 0.0, 0.0)
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)
    diameter: float = 0.1
    density: float = 2500.0

    @property
    def mass(self) -> float:
        return physics.sphere_mass(self.diameter, self.density)


@dataclass(frozen=True)
class Scenario:
    """A benchmark run: ``steps`` steps of ``dt``, frames every ``every`` steps."""

    name: str
    contact: ContactInput
    atoms: tuple[Atom, ...]
    dt: float
    steps: int
    every: int = 1
    floor: bool = False
    gravity: float = 0.0
    box: tuple[float, ...] = (-1.0, 1.0, -1.0, 1.0, -0.5, 1.0)
    skin: float | None = None
    meta: dict = field(default_factory=dict, hash=False, compare=False)

    @property
    def settings(self):
        return contact_settings(self.contact)

    @property
    def neighbor_skin(self) -> float:
        return self.skin if self.skin is not None else 0.1 * min(a.diameter for a in self.atoms)


def run_kernel(scn: Scenario, liggghts: bool = True) -> dict[str, np.ndarray]:
    """Run ``scn`` on the reference kernel; frames as in ``kernel.simulation.Trajectory``."""
    s = scn.settings
    sim = Simulation(
        x=[a.x for a in scn.atoms],
        v=[a.v for a in scn.atoms],
        omega=[a.omega for a in scn.atoms],
        radius=[0.5 * a.diameter for a in scn.atoms],
        mass=[a.mass for a in scn.atoms],
        law_pp=law_from_settings(s, "pp"),
        law_pw=law_from_settings(s, "pw"),
        dt=scn.dt,
        walls=[Plane()] if scn.floor else [],
        gravity=(0.0, 0.0, -scn.gravity) if scn.gravity else None,
        liggghts=liggghts,
    )
    out = sim.run(scn.steps, scn.every)
    out["t"] = out["step"] * scn.dt
    return out
