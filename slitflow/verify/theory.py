"""Analytical (or exactly integrated) answers the benchmarks are checked against.

The elementary Hertz and linear spring-dashpot results live in :mod:`slitflow.physics`; here
are the ones specific to the benchmarks.
"""

from __future__ import annotations

import math

import numpy as np

from slitflow.kernel.laws import hertz_beta
from slitflow.kernel.normal import SQRT_FIVE_SIXTHS

# ---- linear spring-dashpot with and without the force limit ------------------------------


def hooke_limited(kn: float, m_eff: float, gamma_n: float, speed: float) -> dict[str, float]:
    """Linear spring-dashpot whose attractive tail is clipped (``limitForce on``).

    With ``x = (v0/w) exp(-b t) sin(w t)``, ``b = gamma_n/2`` (per unit mass) and
    ``w = sqrt(kn/m - b^2)``, the force ``m (w0^2 x + 2 b x')`` vanishes at ``w t* = pi -
    atan(2 b w / (w^2 - b^2))`` (for ``b < w0/sqrt 2``); from then on the spheres separate
    force-free, so ``e = exp(-b t*)`` (Schwager & Poeschel 2007, Phys. Rev. E 75:051304,
    Eq. 13) and the overlap lasts ``t* + x(t*) / |x'(t*)|``. Returns restitution and the
    duration of the overlap.
    """
    w0 = math.sqrt(kn / m_eff)
    b = 0.5 * gamma_n
    if b >= w0:
        raise ValueError("overdamped contact")
    w = math.sqrt(w0**2 - b**2)
    phi = math.atan2(2.0 * b * w, w**2 - b**2)   # in (0, pi)
    t_star = (math.pi - phi) / w
    e = math.exp(-b * t_star)
    x_star = speed / w * math.exp(-b * t_star) * math.sin(w * t_star)
    return {"restitution": e, "contact_time": t_star + x_star / (e * speed)}


# ---- Hertz with LIGGGHTS' Tsuji-type damping: exact integration of the model ODE ----------


def hertz_damped_restitution(restitution_in, limit_force: bool, n: int = 20000) -> np.ndarray:
    """Output restitution of LIGGGHTS' damped Hertz law, by RK4 quadrature of its ODE.

    ``m x'' = -(4/3) Y sqrt(R) x^1.5 - 2 sqrt(5/6) |beta| sqrt(2 Y sqrt(R) m) x^0.25 x'``:
    scaling ``x`` by ``x0 = (m v^2 / (Y sqrt R))^0.4`` and time by ``x0 / v`` removes every
    parameter but ``beta`` (the damping scales as ``d^(1/4)``, Tsuji et al. 1992), so ``e_out``
    depends on ``e_in`` only. Integrated with ``n`` classical RK4 steps over a generous window
    and the zero crossing of the overlap (or of the force, with ``limit_force``) interpolated;
    independent of the DEM integrators. Vectorised over ``restitution_in``.
    """
    e_in = np.atleast_1d(np.asarray(restitution_in, float))
    beta = np.array([abs(hertz_beta(e)) if e < 1.0 else 0.0 for e in e_in])
    c = 2.0 * SQRT_FIVE_SIXTHS * beta * math.sqrt(2.0)

    def acc(x, v):
        xp = np.maximum(x, 0.0)
        f = (4.0 / 3.0) * xp**1.5 + c * xp**0.25 * v
        if limit_force:
            f = np.maximum(f, 0.0)
        return -f, f

    t_end = 8.0
    h = t_end / n
    x = np.zeros_like(e_in)
    v = np.ones_like(e_in)
    done = np.zeros(len(e_in), bool)
    out = np.full(len(e_in), np.nan)
    for _ in range(n):
        k1x, (k1v, _) = v, acc(x, v)
        k2x, (k2v, _) = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
        k3x, (k3v, _) = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
        k4x, (k4v, _) = v + h * k3v, acc(x + h * k3x, v + h * k3v)
        xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if limit_force:
            _, fn = acc(xn, vn)
            ended = (~done) & (vn < 0) & (fn <= 0.0)
        else:
            ended = (~done) & (xn <= 0.0) & (vn < 0)
        if ended.any():
            # once the force is off the velocity is constant; at x = 0 interpolate linearly
            if limit_force:
                out[ended] = -vn[ended]
            else:
                s = x[ended] / (x[ended] - xn[ended])
                out[ended] = -(v[ended] + s * (vn[ended] - v[ended]))
            done |= ended
        x, v = xn, vn
        if done.all():
            break
    return out


# ---- rigid-body results -------------------------------------------------------------------


def oblique_rigid(angle_deg: float, speed: float, radius: float, mu: float, e_n: float
                  ) -> dict[str, float]:
    """Rigid-body impact of a non-spinning solid sphere on a plane (Maw, Barber & Fawcett 1976,
    Wear 38:101; Wu, Thornton & Li 2003; Chung & Ooi 2011, Test 6).

    Incidence ``angle_deg`` from the normal; with ``Dv_t = mu (1 + e_n) v_n`` the sphere slides
    throughout if ``tan(angle) > 7/2 mu (1 + e_n)``: ``e_t = 1 - mu (1+e_n) / tan(angle)`` and
    ``w' R = 5/2 mu (1 + e_n) v_n``; otherwise it ends rolling: ``e_t = 5/7``, ``w' R = 5/7 v_t``.
    """
    a = math.radians(angle_deg)
    vn, vt = speed * math.cos(a), speed * math.sin(a)
    sliding = math.tan(a) > 3.5 * mu * (1.0 + e_n)
    if sliding:
        et = 1.0 - mu * (1.0 + e_n) * vn / vt
        w = 2.5 * mu * (1.0 + e_n) * vn / radius
    else:
        et = 5.0 / 7.0
        w = 5.0 / 7.0 * vt / radius
    return {"tangential_restitution": et, "spin": w, "sliding": sliding,
            "critical_angle_deg": math.degrees(math.atan(3.5 * mu * (1.0 + e_n)))}
