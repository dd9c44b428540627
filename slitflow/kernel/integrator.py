"""Velocity Verlet for spheres, step for step as LIGGGHTS' ``fix nve/sphere`` (fix_nve_sphere.cpp).

``initial``: ``v += dt/2 f/m``, ``x += dt v``, ``w += dt/2 T/I``; then the forces are evaluated
at the new positions; ``final``: ``v += dt/2 f/m``, ``w += dt/2 T/I``, with ``I = 0.4 m r^2``
(solid sphere, LIGGGHTS' ``INERTIA``). There is no orientation to integrate for a sphere.
"""

from __future__ import annotations

INERTIA = 0.4


def initial(x, v, omega, f, torque, mass, radius, dt):
    dtf = 0.5 * dt
    v += (dtf / mass)[:, None] * f
    x += dt * v
    omega += (dtf / (INERTIA * mass * radius**2))[:, None] * torque


def final(v, omega, f, torque, mass, radius, dt):
    dtf = 0.5 * dt
    v += (dtf / mass)[:, None] * f
    omega += (dtf / (INERTIA * mass * radius**2))[:, None] * torque
