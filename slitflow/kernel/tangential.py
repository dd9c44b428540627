"""Tangential history spring with Coulomb cap, vectorised over contacts.

``shear`` is the per-contact tangential displacement (history, N x 3), ``vtr`` the relative
tangential velocity of the contact points (N x 3), ``en`` the contact normals (N x 3).
"""

from __future__ import annotations

import numpy as np


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def history(shear, vtr, en, kt, gammat, mu, fn, dt, update=True, liggghts=True):
    """Return ``(ft, shear)``: the tangential force on body i and the updated displacement.

    Both variants integrate the spring ``xi += vtr dt`` and keep it in the tangent plane, then
    cap the force by Coulomb, ``|Ft| <= mu |Fn|``, rescaling the spring on sliding so that
    ``xi = -Ft / kt`` (Luding 2008, Eur. J. Env. Civ. Eng. 12:785, Sect. 2.3; LIGGGHTS manual
    *gran tangential history*). They differ where LIGGGHTS 3.8 (``tangential_model_history.h``)
    departs from Luding:

    * ``liggghts=True``: the normal component of ``xi`` is *projected out* (the spring shortens
      as the contact rotates); the cap compares only the spring ``kt |xi|`` with ``mu |Fn|``;
      below the cap the damping ``-gammat vtr`` is added *uncapped* (so ``|Ft|`` may exceed
      ``mu |Fn|``, also on the first step of a contact, where ``xi = vtr dt``); on sliding no
      damping is added. ``|Fn|`` is the total normal force, even when it is attractive.
    * ``liggghts=False`` (Luding 2008): ``xi`` is *rotated* into the tangent plane with its length
      kept; the trial force ``-kt xi - gammat vtr`` is capped as a whole against
      ``mu max(Fn, 0)``, and on sliding ``xi = -(Ft + gammat vtr) / kt``.

    ``update=False`` reproduces LIGGGHTS' setup pass (``shearupdate`` false): the history is
    used but not advanced.
    """
    shear = np.array(shear, float, copy=True)
    vtr = np.asarray(vtr, float)
    en = np.asarray(en, float)
    kt = np.asarray(kt, float)
    gammat = np.asarray(gammat, float)
    fn = np.asarray(fn, float)
    if update:
        old_len = np.linalg.norm(shear, axis=1)
        shear = shear + vtr * dt
        if not liggghts:
            # Luding: rotate the old spring into the new tangent plane before adding the increment
            old = shear - vtr * dt
            proj = old - _dot(old, en)[:, None] * en
            plen = np.linalg.norm(proj, axis=1)
            scale = np.where(plen > 0, old_len / np.where(plen > 0, plen, 1.0), 0.0)
            shear = proj * scale[:, None] + vtr * dt
        shear = shear - _dot(shear, en)[:, None] * en
    if liggghts:
        ft = -kt[:, None] * shear
        ft_shear = kt * np.linalg.norm(shear, axis=1)
        ft_friction = mu * np.abs(fn)
        slide = ft_shear > ft_friction
        ratio = np.where(slide & (ft_shear > 0), ft_friction / np.where(ft_shear > 0, ft_shear, 1),
                         1.0)
        ft = ft * ratio[:, None]
        ft = np.where((slide & (ft_shear == 0))[:, None], 0.0, ft)
        with np.errstate(divide="ignore", invalid="ignore"):
            new_shear = np.where(kt[:, None] > 0, -ft / kt[:, None], 0.0)
        shear = np.where(slide[:, None], new_shear, shear)
        ft = np.where(slide[:, None], ft, ft - gammat[:, None] * vtr)
        return ft, shear
    trial = -kt[:, None] * shear - gammat[:, None] * vtr
    tmag = np.linalg.norm(trial, axis=1)
    limit = mu * np.maximum(fn, 0.0)
    slide = tmag > limit
    ratio = np.where(slide & (tmag > 0), limit / np.where(tmag > 0, tmag, 1.0), 1.0)
    ft = trial * ratio[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        new_shear = np.where(kt[:, None] > 0, -(ft + gammat[:, None] * vtr) / kt[:, None], 0.0)
    shear = np.where(slide[:, None], new_shear, shear)
    return ft, shear
