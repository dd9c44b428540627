"""Rolling resistance torques, vectorised over contacts.

Every function returns the torque ``m`` that LIGGGHTS *subtracts* from body i and adds to body
j (``i_forces.delta_torque -= r_torque``), so ``m`` points along the relative rolling velocity
``wr = w_i - w_j``. Torsion (the component of ``wr`` along the normal) is removed in all
models, as in LIGGGHTS' default ``torsionTorque off``.
"""

from __future__ import annotations

import numpy as np


def _tangential(vec, en):
    return vec - np.einsum("ij,ij->i", vec, en)[:, None] * en


def cdt(wr, en, fn_elastic, mu_r, arm):
    """Constant directional torque (the paper's Eq. 1-2; Ai et al. 2011, Powder Technol.
    206:269, model A; LIGGGHTS manual *gran rolling_friction cdt*):

    ``M = mu_r Fn_el A_r wr/|wr|`` with the torsion component removed afterwards, where
    ``Fn_el = kn d`` is the elastic normal force and ``A_r = r_i r_j / (r_i + r_j)`` (particle
    pairs). LIGGGHTS uses ``arm = r_i - d/2`` for a wall instead of ``r_i``; the caller passes
    the arm. The torque does not vanish as ``|wr| -> 0``, which makes resting contacts chatter.
    """
    wr = np.asarray(wr, float)
    mag = np.linalg.norm(wr, axis=1)
    safe = np.where(mag > 0, mag, 1.0)
    m = (mu_r * np.asarray(fn_elastic) * np.asarray(arm) / safe)[:, None] * wr
    m = np.where((mag > 0)[:, None], m, 0.0)
    return _tangential(m, en)


def epsd(hist, wr, en, kn, kt, fn, reff, mu_r, dt, inertia, eta_r, variant="epsd",
         stiffness_coeff=2.25):
    """Elastic-plastic spring-dashpot rolling resistance; returns ``(m, hist)``.

    Spring (incremental, Iwashita & Oda 1998, J. Eng. Mech. 124:285; Ai et al. 2011, model C):
    ``M_k <- M_k + kr wr_t dt``, capped at full mobilisation ``|M_k| <= mu_r |Fn| R*``, with

    * ``epsd``:  ``kr = 2.25 kn mu_r^2 R*^2`` (Ai et al. 2011, Eq. 18) and a viscous term
      ``M_d = eta_r 2 sqrt(I_r kr) wr_t`` added only while the spring is below the cap, where
      ``I_r`` is the reduced moment of inertia about the contact point (7/5 m r^2 for a wall;
      LIGGGHTS uses ``1.4 / (1/(m_i r_i^2) + 1/(m_j r_j^2))`` for pairs);
    * ``epsd2``: ``kr = kt R*^2`` (Iwashita & Oda 1998) and no viscous term;
    * ``epsd3``: ``kr = stiffness_coeff kn mu_r^2 R*^2`` with the viscous term.

    ``hist`` (N x 3) is the stored spring torque, ``fn`` the total normal force, ``wr`` the
    relative rotation rate (LIGGGHTS' wall branch passes the scaled ``(r - d/2)/(r - d) w``).
    As in ``rolling_model_epsd.h`` the spring history is advanced on every force evaluation.
    """
    wr_t = _tangential(np.asarray(wr, float), en)
    kn = np.asarray(kn, float)
    if variant == "epsd2":
        kr = np.asarray(kt, float) * reff**2
    else:
        coeff = 2.25 if variant == "epsd" else stiffness_coeff
        kr = coeff * kn * mu_r**2 * reff**2
    m = np.asarray(hist, float) + (kr * dt)[:, None] * wr_t
    mag = np.linalg.norm(m, axis=1)
    mmax = np.abs(fn) * reff * mu_r
    full = mag > mmax
    factor = np.where(full, mmax / np.where(mag > 0, mag, 1.0), 1.0)
    m = m * factor[:, None]
    hist = m.copy()
    if variant != "epsd2":
        coef = eta_r * 2.0 * np.sqrt(np.asarray(inertia) * kr)
        m = np.where(full[:, None], m, m + coef[:, None] * wr_t)
    return m, hist
