"""The damping the decks get: restitution of a linear spring-dashpot as LIGGGHTS integrates it,
and its inverse.

The closed-form damping ratio of :func:`slitflow.physics.damping_ratio` gives the input
restitution only in the limit dt -> 0. LIGGGHTS integrates the contact with velocity Verlet
(``fix nve/sphere``: half kick, drift, force at the new position with the *half-step*
velocity in the dashpot, half kick), so at a finite timestep the restitution it produces drifts
away from the input, and the drift depends on where between two steps the contact begins.

A head-on contact reduces exactly to one degree of freedom, the overlap ``d`` with approach
speed ``u = dd/dt``, whatever the masses (the effective mass cancels):

    du/dt = -(w0^2 d + 2 zeta w0 u)   while d > 0,

so the discrete restitution is a function of ``w0 dt``, ``zeta`` and the onset phase only.
:func:`discrete_restitution` integrates this scheme step for step as LIGGGHTS does (the same
order of operations as LIGGGHTS' ``fix nve/sphere``) for a set of onset phases and returns
the mean; :func:`corrected_damping_ratio` solves for the damping ratio whose discrete
restitution equals the target. Scaling: restitution is independent of the impact speed for a
linear law, which is why one solve per timestep and contact kind suffices.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from slitflow import physics

#: Onset phases of the first overlapping step, as fractions of one step of approach travel.
N_PHASES = 64


def discrete_restitution(w0_dt: float, zeta: float, phases: int | np.ndarray = N_PHASES,
                         ) -> np.ndarray:
    """Restitution of one head-on contact per onset phase (array), integrated as LIGGGHTS does.

    ``w0_dt`` is the undamped angular frequency times the timestep; ``zeta`` the damping ratio
    of the dashpot as written into the deck (``gamman = 2 zeta w0``). ``phases`` is a count of
    evenly spaced onset phases in (0, 1] or an array of them: the overlap after the first
    drift into contact is ``phase * u0 * dt``. The speed unit is the approach speed, so the
    returned value is ``-u_end / u0`` once the overlap is back to zero.
    """
    if isinstance(phases, int):
        phi = (np.arange(phases) + 0.5) / phases
    else:
        phi = np.asarray(phases, float)
    h = float(w0_dt)  # time in units of 1/w0, speed in units of u0
    two_zeta = 2.0 * zeta
    d = phi * h          # overlap after the drift of the first contact step (u = 1, no force)
    u = np.ones_like(phi)
    acc = -(d + two_zeta * u)   # force at the new position with the half-step velocity
    u = u + 0.5 * h * acc       # final half kick
    live = np.ones_like(phi, dtype=bool)
    out = np.zeros_like(phi)
    max_steps = int(20.0 * math.pi / h) + 20
    for _ in range(max_steps):
        uh = u + 0.5 * h * acc
        d = d + h * uh
        ended = live & (d <= 0.0)
        # overlap gone: no force, final half kick with zero force
        out[ended] = -uh[ended]
        live &= ~ended
        if not live.any():
            break
        acc = np.where(live, -(d + two_zeta * uh), 0.0)
        u = uh + 0.5 * h * acc
    else:
        out[live] = 0.0  # never separated: overdamped within the horizon
    return out


def mean_discrete_restitution(w0_dt: float, zeta: float) -> float:
    """Phase-averaged restitution of :func:`discrete_restitution`."""
    return float(np.mean(discrete_restitution(w0_dt, zeta)))


@functools.lru_cache(maxsize=4096)
def corrected_damping_ratio(restitution: float, w0_dt: float, tol: float = 1e-10) -> float:
    """Damping ratio whose phase-averaged discrete restitution at ``w0_dt`` is ``restitution``.

    Bisection on zeta in [0, 1): the discrete restitution falls monotonically with zeta over
    that range for the timesteps slitflow accepts (dt <= t_c / 10). Each bisection integrates
    dozens of contacts, and every case of a study asks for the same few pairs, so the results
    are kept (a pure function of its arguments).
    """
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution must be in (0, 1], got {restitution}")
    lo, hi = 0.0, 0.999
    if mean_discrete_restitution(w0_dt, hi) > restitution:
        raise ValueError(f"no damping gives restitution {restitution} at w0*dt = {w0_dt}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if mean_discrete_restitution(w0_dt, mid) > restitution:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def damping_correction(kn: float, m_eff: float, restitution: float, dt: float) -> dict:
    """The nominal and corrected ``gamman`` [1/s] of a linear contact at timestep ``dt`` [s],
    with the discrete restitution each gives (phase mean, min and max), for ``case.json``."""
    w0 = math.sqrt(kn / m_eff)
    zeta0 = physics.damping_ratio(restitution)
    zeta1 = corrected_damping_ratio(restitution, w0 * dt)
    e0 = discrete_restitution(w0 * dt, zeta0)
    e1 = discrete_restitution(w0 * dt, zeta1)
    return {
        "timestep": dt,
        "steps_per_contact": physics.hooke_contact_time(kn, m_eff, restitution) / dt,
        "gamma_n_nominal": 2.0 * zeta0 * w0,
        "gamma_n": 2.0 * zeta1 * w0,
        "restitution_discrete_nominal": float(np.mean(e0)),
        "restitution_discrete": float(np.mean(e1)),
        "restitution_discrete_min": float(np.min(e1)),
        "restitution_discrete_max": float(np.max(e1)),
    }
