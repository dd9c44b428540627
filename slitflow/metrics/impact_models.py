"""Published relations between the hydrodynamic coefficient alpha and the Froude number, and
the momentum-balance fit of a design study's alpha(Fr).

alpha = F / (rho v^2 h w) is the peak load over the momentum flux of the approaching flow.
The relations drawn beside a study's alpha(Fr) (``docs/design.md`` says what of each source
could be checked):

* Cui, Zeng & Lei (2015), viscous debris flow in a flume: ``alpha = 5.3 Fr^-1.5`` (as
  attributed to it by the SPEC-debris-barrier platform; not verified against the paper).
* Hübl et al. (2009): ``p_max = 5 rho v^0.8 (g h)^0.6``, i.e. ``alpha = 5 Fr^-0.4``.
* The momentum balance of a flow stopped by a wall, ``F = a rho v^2 h w + (k/2) rho g h^2 w
  cos(theta)``: the dynamic term and an earth-pressure term with coefficient k on the
  deposit's height. Divided by ``rho v^2 h w``: ``alpha = a + k / (2 Fr^2)`` with
  ``Fr = v / sqrt(g h cos(theta))``. ``a = k = 1`` is the hydrodynamic plus hydrostatic
  load (e.g. Armanini 1997; Hübl et al. 2009 review it with the hydrostatic models); the
  fit here estimates a and k by least squares, linear in both, with their intervals.

The static coefficient kappa = F_st / (0.5 rho g cos(theta) h^2 w) is drawn beside the
earth-pressure coefficients of a cohesionless fill behind a vertical wall with a level
surface, at the grains' friction angle phi: Rankine's (1857) active and passive
``K_a = (1 - sin phi) / (1 + sin phi)``, ``K_p = 1 / K_a`` (a smooth wall), and Jaky's (1944)
at rest ``K_0 = 1 - sin phi``; kappa = 1 is the hydrostatic load of the guidelines' models.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["MomentumFit", "alpha_cui", "alpha_hubl", "alpha_momentum", "earth_pressure",
           "fit_momentum"]


def alpha_cui(froude):
    """``alpha = 5.3 Fr^-1.5`` (Cui, Zeng & Lei 2015, as attributed; see the module text)."""
    return 5.3 * np.asarray(froude, float) ** -1.5


def alpha_hubl(froude):
    """``alpha = 5 Fr^-0.4`` (Hübl et al. 2009, p = 5 rho v^0.8 (g h)^0.6)."""
    return 5.0 * np.asarray(froude, float) ** -0.4


def alpha_momentum(froude, a: float = 1.0, k: float = 1.0):
    """``alpha = a + k / (2 Fr^2)``: the momentum balance of the module text."""
    return a + k / (2.0 * np.asarray(froude, float) ** 2)


def earth_pressure(friction_angle_deg: float) -> dict[str, float]:
    """Rankine's active and passive and Jaky's at-rest coefficients at ``friction_angle_deg``
    (see the module text), keyed ``K_a``, ``K_0``, ``K_p``."""
    s = math.sin(math.radians(float(friction_angle_deg)))
    k_a = (1.0 - s) / (1.0 + s)
    return {"K_a": k_a, "K_0": 1.0 - s, "K_p": 1.0 / k_a}


@dataclass(frozen=True)
class MomentumFit:
    """Least-squares ``alpha = a + k / (2 Fr^2)`` over ``n`` cases.

    Attributes
    ----------
    a, k : float
        The estimates.
    a_ci, k_ci : tuple of float
        Their ``confidence`` intervals (t distribution, n - 2 degrees of freedom).
    r2 : float
        Coefficient of determination.
    n : int
        Cases fitted.
    confidence : float
        Level of the intervals.
    """

    a: float
    k: float
    a_ci: tuple[float, float]
    k_ci: tuple[float, float]
    r2: float
    n: int
    confidence: float

    def predict(self, froude):
        return alpha_momentum(froude, self.a, self.k)


def fit_momentum(froude, alpha, confidence: float = 0.95) -> MomentumFit | None:
    """Fit ``alpha = a + k / (2 Fr^2)`` to the finite pairs; None with fewer than 3.

    Ordinary least squares (statsmodels) on the regressor ``x = 1 / (2 Fr^2)``: alpha is
    linear in a and k, so the intervals are exact under normal, equal-variance residuals;
    with a handful of cases they are wide, and they say so.

    Parameters
    ----------
    froude, alpha : array_like
        Fr and alpha of each case.
    confidence : float
        Level of the intervals.

    Returns
    -------
    MomentumFit or None
    """
    import statsmodels.api as sm

    fr, al = np.asarray(froude, float), np.asarray(alpha, float)
    ok = np.isfinite(fr) & np.isfinite(al) & (fr > 0)
    if ok.sum() < 3:
        return None
    x = sm.add_constant(1.0 / (2.0 * fr[ok] ** 2))
    res = sm.OLS(al[ok], x).fit()
    ci = res.conf_int(alpha=1.0 - confidence)
    r2 = float(res.rsquared) if math.isfinite(res.rsquared) else math.nan
    return MomentumFit(a=float(res.params[0]), k=float(res.params[1]),
                       a_ci=(float(ci[0][0]), float(ci[0][1])),
                       k_ci=(float(ci[1][0]), float(ci[1][1])), r2=r2, n=int(ok.sum()),
                       confidence=confidence)
