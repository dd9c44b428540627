"""The likelihood computations behind the clogging fits (:mod:`slitflow.metrics.clogging`):
deviances of the logistic model with a fixed offset, the profile-likelihood set of the
critical width, the covariate coefficient's profile interval and its likelihood-ratio test.

Each constrained model is the logistic GLM (statsmodels, binomial, logit link) with the
constraint written as an offset, so one fitting routine serves every profile: the critical
width's (P = level at S/D = x_c), the covariate's (its coefficient fixed) and the model
without the covariate. A model that cannot be fitted (separated data) has deviance inf, which
the scans treat as outside every set.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import statsmodels.api as sm
from scipy import optimize, stats
from statsmodels.tools.sm_exceptions import PerfectSeparationError

from slitflow.metrics.profile import ProfileSet, scan_set

__all__ = ["coefficient_interval", "covariate_lr_p", "critical_set", "logit", "offset_deviance",
           "profile_deviance"]


def logit(p: float) -> float:
    """log(p / (1 - p)) of a probability ``p``."""
    return math.log(p / (1 - p))


def offset_deviance(y, exog, offset) -> float:
    """Deviance of the GLM with a fixed offset; inf where it cannot be fitted (separated)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            dev = float(sm.GLM(y, exog, family=sm.families.Binomial(), offset=offset)
                        .fit().deviance)
    except (PerfectSeparationError, np.linalg.LinAlgError, ValueError):
        return math.inf
    return dev if math.isfinite(dev) else math.inf


def profile_deviance(y, x, extra, xc: float, level: float) -> float:
    """Deviance of the model constrained to P(clog) = level at S/D = xc (and at the covariate
    values ``extra`` is centred on): logit P = logit(level) + b1 (x - xc) + b2 . extra."""
    exog = np.column_stack([x - xc] + ([extra] if extra is not None else []))
    return offset_deviance(y, exog, np.full(len(y), logit(level)))


def critical_set(y, x, extra, deviance: float, level: float, confidence: float) -> ProfileSet:
    """Profile-likelihood set of the S/D at which P(clog) = ``level``: every x_c with
    D(x_c) - D_min <= chi2_1(confidence), D(x_c) the deviance of the model constrained to
    P = level at x_c (:func:`profile_deviance`). As x_c -> +-inf that model tends to the one
    without S/D (b1 -> 0 with b1 x_c fixed), whose deviance is the limit of D at both ends, so
    the set is unbounded on both sides exactly when the likelihood-ratio test of S/D does not
    reject at ``confidence``. Scanned and refined by :func:`slitflow.metrics.profile.scan_set`
    (its docstring gives the method's limits)."""
    cut = deviance + stats.chi2.ppf(confidence, 1)
    without_x = (np.ones((len(y), 1)) if extra is None
                 else sm.add_constant(extra[:, None], has_constant="add"))
    tail = offset_deviance(y, without_x, None) - cut
    span = max(float(np.ptp(x)), 1.0)
    return scan_set(lambda xc: profile_deviance(y, x, extra, xc, level) - cut,
                    centre=float(np.mean([x.min(), x.max()])), scale=span / 2, tail=tail)

def coefficient_interval(y, x, extra, estimate: float, se: float, deviance: float,
                         confidence: float) -> tuple[float, float]:
    """Profile-likelihood interval of the covariate's coefficient b2: the b2 with
    D(b2) - D_min <= chi2_1(confidence), D(b2) the deviance of logit P = b0 + b1 x + b2 extra
    with b2 fixed (an offset). D is convex in b2 (the logistic log-likelihood is concave), so
    each side has at most one crossing: stepped out from the estimate in growing steps (from
    the Wald standard error ``se``) to 10^4 se, then refined by Brent's method; a side that
    stays below the cut is returned as -inf / +inf."""
    cut = deviance + stats.chi2.ppf(confidence, 1)
    exog = sm.add_constant(x, has_constant="add")

    def f(b2):
        return offset_deviance(y, exog, b2 * extra) - cut

    scale = se if math.isfinite(se) and se > 0 else max(abs(estimate), 1.0)
    ends = []
    for sign in (-1.0, 1.0):
        inner, step, bound = estimate, scale / 4, sign * math.inf
        while abs(inner - estimate) < 1e4 * scale:
            outer = inner + sign * step
            if f(outer) > 0:
                bound = optimize.brentq(f, *sorted((inner, outer)), xtol=1e-9 * scale)
                break
            inner, step = outer, step * 2
        ends.append(float(bound))
    return ends[0], ends[1]


def covariate_lr_p(y, x, deviance: float) -> float:
    """Likelihood-ratio p-value of the covariate: the deviance of logit P = b0 + b1 x (the
    same outcomes without the covariate) minus that of the full model, against chi2(1)."""
    reduced = offset_deviance(y, sm.add_constant(x, has_constant="add"), None)
    if not math.isfinite(reduced):
        return math.nan
    return float(stats.chi2.sf(max(reduced - deviance, 0.0), 1))
