"""A metric's trend against a positive covariate, per doubling of it: ``y = c + b log2 x``.

A design question such as "how much more passes the slit when the flow is twice as fast?"
asks for b, the change of y per doubling of x, with its interval. On a log axis the
published impact relations are power laws (alpha = 5.3 Fr^-1.5); a metric bounded like %nr is
better read as a slope per doubling over the range measured than as a power law, and the fit
says nothing beyond that range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LogTrend", "fit_log_trend"]


@dataclass(frozen=True)
class LogTrend:
    """``y = c + b log2 x`` by least squares: b per doubling of x, with its interval."""

    c: float
    b: float
    b_ci: tuple[float, float]
    r2: float
    n: int
    confidence: float
    x_range: tuple[float, float]

    def predict(self, x):
        return self.c + self.b * np.log2(np.asarray(x, float))


def fit_log_trend(x, y, confidence: float = 0.95) -> LogTrend | None:
    """Fit ``y = c + b log2 x`` to the finite pairs with x > 0; None with fewer than 3.

    Ordinary least squares (statsmodels) on the regressor log2 x; the interval of b is the
    t interval, exact under normal, equal-variance residuals, and wide with a handful of
    cases.

    Parameters
    ----------
    x, y : array_like
        Covariate (> 0) and metric of each case.
    confidence : float
        Level of the interval.

    Returns
    -------
    LogTrend or None
    """
    import statsmodels.api as sm

    xv, yv = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(xv) & np.isfinite(yv) & (xv > 0)
    if ok.sum() < 3:
        return None
    res = sm.OLS(yv[ok], sm.add_constant(np.log2(xv[ok]))).fit()
    ci = res.conf_int(alpha=1.0 - confidence)
    r2 = float(res.rsquared) if math.isfinite(res.rsquared) else math.nan
    return LogTrend(c=float(res.params[0]), b=float(res.params[1]),
                    b_ci=(float(ci[1][0]), float(ci[1][1])), r2=r2, n=int(ok.sum()),
                    confidence=confidence,
                    x_range=(float(xv[ok].min()), float(xv[ok].max())))
