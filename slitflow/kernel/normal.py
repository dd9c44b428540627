"""Normal contact force, vectorised over contacts.

Sign convention (as in LIGGGHTS ``surface_model_default.h``): ``en`` points from body j to body
i, ``vn = (v_i - v_j) . en`` is negative while the bodies approach, ``overlap = r_i + r_j - |x_i -
x_j|`` (for a wall ``r_i - distance``). A positive ``fn`` is repulsive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slitflow.kernel.laws import ContactLaw

SQRT_FIVE_SIXTHS = math.sqrt(5.0 / 6.0)


@dataclass
class NormalResult:
    """Total normal force ``fn`` [N], its elastic part ``fn_elastic`` = kn * overlap, and the
    stiffness/damping the tangential and rolling laws reuse (``gammat`` in N s/m)."""

    fn: np.ndarray
    fn_elastic: np.ndarray
    kn: np.ndarray
    kt: np.ndarray
    gamman: np.ndarray
    gammat: np.ndarray


def hooke(law: ContactLaw, overlap, vn, meff) -> NormalResult:
    """Linear spring-dashpot ``Fn = kn d - gamman m_eff vn`` (LIGGGHTS manual
    *gran model hooke/stiffness*, ``absolute_damping off``; Luding 2008, Eur. J. Env. Civ. Eng.
    12:785, Eq. 2). With ``limit_force`` the attractive tail at the end of a damped contact is
    clipped to zero, which raises the restitution above the input (Schwager & Poeschel 2007,
    Phys. Rev. E 75:051304)."""
    overlap = np.asarray(overlap, float)
    kn = np.full_like(overlap, law.kn)
    kt = np.full_like(overlap, law.kt)
    gn = np.asarray(meff, float) * law.gamman
    gt = np.asarray(meff, float) * (law.gammat if law.tangential_damping else 0.0)
    return _finish(law, kn * overlap, -gn * vn, kn, kt, gn * np.ones_like(overlap), gt)


def hertz(law: ContactLaw, overlap, vn, meff, reff) -> NormalResult:
    """Hertz with the Tsuji-type damping of LIGGGHTS *gran model hertz*:

    ``kn = 4/3 Y* sqrt(R* d)``, ``Sn = 2 Y* sqrt(R* d)``, ``kt = St = 8 G* sqrt(R* d)``,
    ``gamma_n = -2 sqrt(5/6) beta sqrt(Sn m*)``, ``gamma_t = -2 sqrt(5/6) beta sqrt(St m*)``,
    ``beta = ln e / sqrt(ln^2 e + pi^2)``; ``Fn = kn d - gamma_n vn`` (Hertz 1882; Tsuji, Tanaka &
    Ishida 1992, Powder Technol. 71:239; coefficients as in ``normal_model_hertz.h``). The
    damping is proportional to ``d^(1/4)``, so the restitution does not depend on speed, but
    it is not exactly the input ``e`` (see ``docs/contact-laws.md``)."""
    overlap = np.asarray(overlap, float)
    sqrtval = np.sqrt(np.asarray(reff, float) * overlap)
    sn = 2.0 * law.y_eff * sqrtval
    st = 8.0 * law.g_eff * sqrtval
    kn = 4.0 / 3.0 * law.y_eff * sqrtval
    meff = np.asarray(meff, float)
    gn = -2.0 * SQRT_FIVE_SIXTHS * law.beta * np.sqrt(sn * meff)
    gt = -2.0 * SQRT_FIVE_SIXTHS * law.beta * np.sqrt(st * meff)
    if not law.tangential_damping:
        gt = np.zeros_like(gt)
    return _finish(law, kn * overlap, -gn * vn, kn, st, gn, gt)


def _finish(law, f_el, f_damp, kn, kt, gn, gt) -> NormalResult:
    fn = f_el + f_damp
    if law.limit_force:
        fn = np.maximum(fn, 0.0)
    return NormalResult(fn=fn, fn_elastic=f_el, kn=kn, kt=kt, gamman=gn, gammat=gt)


def normal_force(law: ContactLaw, overlap, vn, meff, reff) -> NormalResult:
    """Dispatch on ``law.normal``."""
    if law.normal == "hooke":
        return hooke(law, overlap, vn, meff)
    if law.normal == "hertz":
        return hertz(law, overlap, vn, meff, reff)
    raise ValueError(f"unknown normal law {law.normal!r}")
