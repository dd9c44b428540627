"""The static load on a slope: F_st beside the sliding-block balance of the retained mass.

Why: the hydrostatic coefficient kappa reads the final load F_st as an earth pressure,
``0.5 rho_b g cos(theta) h_d^2 w`` (:mod:`slitflow.metrics.design`), which is the load of a
deposit whose weight the bed carries. On a steep slope the retained mass is a block that would
slide: along the slope its weight ``W = m_retained g`` pulls with ``W sin(theta)``, and a
Coulomb bed (``|F_T| <= mu_b N``, the paper's Sec. 2 contact law; ``N = W cos(theta)`` on the
bed) can hold at most ``mu_b W cos(theta)`` of it. The barrier must carry the rest, so the
limiting equilibrium of a rigid block on a Coulomb plane bounds the static load by

    W (sin(theta) - mu_b cos(theta))  <=  F_st  <=  W sin(theta)

(the lower bound: the bed's friction fully mobilised; the upper: no friction at all). Below
the friction angle, ``tan(theta) <= mu_b``, the lower bound is <= 0: the bed alone can hold
the block and the balance gives no load, so its ratio is NaN there.

mu_b is the grain-wall sliding friction of the case (study field ``contact.friction_wall``,
LIGGGHTS' ``coefficientFriction`` between the grain types and the wall type:
``slitflow/prepare/contact.py`` ``friction_pw``; 0.577 in Table 1, equal to the grain-grain
friction). The bed is a wall; a rough bed's fixed grains carry the walls' contact properties
too (``geometry.bed``), so mu_b is the bed's friction either way. The balance leaves out the
side walls' and the lid's friction and the deposit's internal shear, which is why F_st can lie
anywhere between the bounds.

A deposit that reaches the barrier's top is confined by the lid (the domain closes at the
barrier's height, ``geometry.height``): it presses on the lid as well, and neither an earth
pressure nor a free block describes it. ``deposit_at_lid`` flags it: the deposit height h_d
(the mean column top against the barrier, :func:`slitflow.metrics.design.deposit_height`) is
within one grain diameter of the barrier's height above the bed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from slitflow.metrics.core import G

#: The per-case columns, in metrics.csv order.
COLUMNS = ["mu_b", "W_downslope_N", "W_basal_limit_N", "F_st_over_W_downslope",
           "F_st_over_W_basal_limit", "deposit_at_lid"]


@dataclass
class StaticLoad:
    """The sliding-block numbers of one case (NaN where the inputs are missing)."""

    mu_b: float = math.nan
    W_downslope_N: float = math.nan
    W_basal_limit_N: float = math.nan
    F_st_over_W_downslope: float = math.nan
    F_st_over_W_basal_limit: float = math.nan
    deposit_at_lid: bool | None = None


def _ratio(a: float, b: float) -> float:
    return float(a / b) if b > 0 and math.isfinite(a) and math.isfinite(b) else math.nan


def sliding_block(F_st: float, retained_mass: float, slope_deg: float, mu_b: float) -> StaticLoad:
    """The downslope weight ``W sin(theta)`` of the retained mass, the basal-friction limit
    ``W (sin(theta) - mu_b cos(theta))`` (W = m_retained g) and F_st over each.

    Parameters
    ----------
    F_st
        The static load on the barrier [N] (``F_st_N``, along the slope).
    retained_mass
        The mass upstream of the gauge at the end [kg] (``retained_mass``).
    slope_deg
        The slope theta [deg].
    mu_b
        The basal (grain-wall) sliding friction [-].
    """
    th = math.radians(slope_deg)
    w = retained_mass * G
    out = StaticLoad(mu_b=float(mu_b), W_downslope_N=w * math.sin(th),
                     W_basal_limit_N=w * (math.sin(th) - mu_b * math.cos(th)))
    out.F_st_over_W_downslope = _ratio(F_st, out.W_downslope_N)
    out.F_st_over_W_basal_limit = _ratio(F_st, out.W_basal_limit_N)
    return out


def deposit_at_lid(h_d: float, barrier_height: float, floor: float, diameter: float
                   ) -> bool | None:
    """True when the deposit height ``h_d`` (above the floor ``floor``) reaches within one
    grain ``diameter`` of the barrier's top (``barrier_height`` above z = 0); None without a
    deposit height or a barrier height."""
    if not (math.isfinite(h_d) and math.isfinite(barrier_height)):
        return None
    return bool(h_d >= (barrier_height - floor) - diameter)
