"""A small DEM system stepped by the reference kernel.

The order of operations follows one LIGGGHTS time step: ``initial`` integration, forces
(pair contacts, then walls, then gravity), ``final`` integration. :meth:`Simulation.setup`
mirrors LIGGGHTS' setup pass, which evaluates forces once before the first step without
advancing the tangential history. Contact history (tangential spring, EPSD torque) lives
only while a contact overlaps, as in LIGGGHTS, where ``surfacesClose`` zeroes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from slitflow.kernel import integrator, normal, rolling, tangential
from slitflow.kernel.geometry import sphere_pairs
from slitflow.kernel.laws import ContactLaw


def _cross(a, b):
    return np.cross(a, b)


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


@dataclass
class Trajectory:
    """Frames recorded every ``every`` steps (step 0 is the state after setup), like a
    ``dump custom ... id x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz``; ``fwall``
    is the summed force of all walls on each sphere (``fix wall/gran ... store_force yes``)."""

    step: list = field(default_factory=list)
    x: list = field(default_factory=list)
    v: list = field(default_factory=list)
    f: list = field(default_factory=list)
    omega: list = field(default_factory=list)
    torque: list = field(default_factory=list)
    fwall: list = field(default_factory=list)

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(getattr(self, k)) for k in
                ("step", "x", "v", "f", "omega", "torque", "fwall")}


class Simulation:
    """Spheres with positions ``x``, velocities ``v``, spins ``omega`` (N x 3), ``radius`` and
    ``mass`` (N), interacting through ``law_pp`` with each other and ``law_pw`` with ``walls``
    (objects with a ``delta(x)`` method, see :mod:`slitflow.kernel.geometry`).

    ``liggghts=True`` reproduces LIGGGHTS 3.8 exactly; ``False`` uses the textbook variants
    listed in ``docs/contact-laws.md`` (Luding's tangential spring, rolling arm ``R``).
    """

    def __init__(self, x, v, omega, radius, mass, law_pp: ContactLaw, law_pw: ContactLaw,
                 dt: float, walls=(), gravity=None, liggghts: bool = True):
        self.x = np.array(x, float).reshape(-1, 3)
        n = len(self.x)
        self.v = np.array(v, float).reshape(n, 3)
        self.omega = np.array(omega, float).reshape(n, 3)
        self.radius = np.broadcast_to(np.asarray(radius, float), (n,)).copy()
        self.mass = np.broadcast_to(np.asarray(mass, float), (n,)).copy()
        self.law_pp = law_pp
        self.law_pw = law_pw
        self.walls = list(walls)
        self.dt = float(dt)
        self.gravity = None if gravity is None else np.asarray(gravity, float)
        self.liggghts = liggghts
        self.f = np.zeros_like(self.x)
        self.torque = np.zeros_like(self.x)
        self.fwall = np.zeros_like(self.x)
        self.hist: dict[tuple, np.ndarray] = {}
        self.steps = 0

    # ---- forces -----------------------------------------------------------------------
    def _history(self, keys):
        return np.array([self.hist.get(k, np.zeros(6)) for k in keys]).reshape(len(keys), 6)

    def _contact(self, law, keys, i, j, delta, overlap, r, vr, wr_s, meff, reff, cri, crj,
                 wr_roll, arm, inertia, update, f, tq):
        en = delta / r[:, None]
        vn = _dot(vr, en)
        vt = vr - vn[:, None] * en
        vtr = vt - _cross(wr_s, delta)
        nres = normal.normal_force(law, overlap, vn, meff, reff)
        h = self._history(keys)
        ft, shear = tangential.history(h[:, :3], vtr, en, nres.kt, nres.gammat, law.mu,
                                       nres.fn, self.dt, update=update, liggghts=self.liggghts)
        force = nres.fn[:, None] * en + ft
        tor = _cross(en, ft)
        ti = -cri[:, None] * tor
        tj = -crj[:, None] * tor if crj is not None else None
        roll_hist = h[:, 3:]
        if law.rolling == "cdt":
            m = rolling.cdt(wr_roll, en, nres.fn_elastic, law.mu_r, arm)
        elif law.rolling in ("epsd", "epsd2", "epsd3"):
            m, roll_hist = rolling.epsd(roll_hist, wr_roll, en, nres.kn, nres.kt, nres.fn, reff,
                                        law.mu_r, self.dt, inertia, law.eta_r, law.rolling,
                                        law.rolling_stiffness)
        else:
            m = np.zeros_like(ti)
        ti = ti - m
        np.add.at(f, i, force)
        np.add.at(tq, i, ti)
        if j is not None:
            tj = tj + m
            np.add.at(f, j, -force)
            np.add.at(tq, j, tj)
        for k, key in enumerate(keys):
            self.hist[key] = np.concatenate([shear[k], roll_hist[k]])
        return force

    def compute_forces(self, update: bool = True):
        """Evaluate all contact forces and torques plus gravity into ``self.f``/``self.torque``."""
        f = np.zeros_like(self.x)
        tq = np.zeros_like(self.x)
        fwall = np.zeros_like(self.x)
        live = set()
        rad, m = self.radius, self.mass
        i, j = sphere_pairs(self.x, rad)
        if len(i):
            keys = [("p", a, b) for a, b in zip(i.tolist(), j.tolist(), strict=True)]
            live.update(keys)
            delta = self.x[i] - self.x[j]
            r = np.linalg.norm(delta, axis=1)
            overlap = rad[i] + rad[j] - r
            cri, crj = rad[i] - 0.5 * overlap, rad[j] - 0.5 * overlap
            wr_s = (cri[:, None] * self.omega[i] + crj[:, None] * self.omega[j]) / r[:, None]
            reff = rad[i] * rad[j] / (rad[i] + rad[j])
            meff = m[i] * m[j] / (m[i] + m[j])
            ii, jj = m[i] * rad[i] ** 2, m[j] * rad[j] ** 2
            inertia = 1.4 * ii * jj / (ii + jj)
            self._contact(self.law_pp, keys, i, j, delta, overlap, r, self.v[i] - self.v[j],
                          wr_s, meff, reff, cri, crj, self.omega[i] - self.omega[j], reff,
                          inertia, update, f, tq)
        for w, wall in enumerate(self.walls):
            delta = wall.delta(self.x)
            r = np.linalg.norm(delta, axis=1)
            touch = r < rad
            if not touch.any():
                continue
            i = np.nonzero(touch)[0]
            keys = [("w", w, a) for a in i.tolist()]
            live.update(keys)
            delta, r = delta[i], r[i]
            overlap = rad[i] - r
            cr = rad[i] - 0.5 * overlap
            wr_s = (cr / r)[:, None] * self.omega[i]
            if self.liggghts:
                wr_roll, arm = wr_s, cr   # LIGGGHTS' wall branch: scaled spin, arm r - d/2
            else:
                wr_roll, arm = self.omega[i], rad[i]
            force = self._contact(self.law_pw, keys, i, None, delta, overlap, r, self.v[i],
                                  wr_s, m[i], rad[i], cr, None, wr_roll, arm,
                                  1.4 * m[i] * rad[i] ** 2, update, f, tq)
            np.add.at(fwall, i, force)
        for key in [k for k in self.hist if k not in live]:
            del self.hist[key]
        if self.gravity is not None:
            f += m[:, None] * self.gravity[None, :]
        self.f, self.torque, self.fwall = f, tq, fwall

    # ---- time stepping ----------------------------------------------------------------
    def setup(self):
        """LIGGGHTS' setup pass: forces at the initial state, tangential history not advanced."""
        self.compute_forces(update=False)

    def step(self):
        integrator.initial(self.x, self.v, self.omega, self.f, self.torque, self.mass,
                           self.radius, self.dt)
        self.compute_forces(update=True)
        integrator.final(self.v, self.omega, self.f, self.torque, self.mass, self.radius,
                         self.dt)
        self.steps += 1

    def _record(self, traj: Trajectory):
        traj.step.append(self.steps)
        traj.x.append(self.x.copy())
        traj.v.append(self.v.copy())
        traj.f.append(self.f.copy())
        traj.omega.append(self.omega.copy())
        traj.torque.append(self.torque.copy())
        traj.fwall.append(self.fwall.copy())

    def run(self, steps: int, every: int = 1) -> dict[str, np.ndarray]:
        """Setup, then ``steps`` steps, recording every ``every`` steps; returns the frames."""
        traj = Trajectory()
        self.setup()
        self._record(traj)
        for _ in range(steps):
            self.step()
            if self.steps % every == 0:
                self._record(traj)
        return traj.arrays()
