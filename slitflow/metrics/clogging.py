"""Clogging statistics over replicates: logistic fits of P(clog) against S/D, the critical
width with its confidence interval, and time-to-clog survival curves (``docs/design.md``).

Why these methods:

* **Logistic GLM** (statsmodels ``GLM(Binomial(logit))``) on the 0/1 outcome of every finished
  open-barrier case: a designer needs P(clog) between the few tested widths, and the S/D at
  which it crosses 0.5 and 0.9.
* **Profile-likelihood sets** for the critical width ``x_p = (logit p - b0) / b1``: a
  ratio of estimates whose sampling distribution is skewed with a few dozen 0/1 outcomes, so
  the symmetric delta-method interval can leave the tested range or cover impossible widths.
  The profile set is every x_p the data do not reject at the chosen level (likelihood ratio
  against chi2(1)); it is invariant to the parametrisation, and it is reported as computed
  (:mod:`slitflow.metrics.profile`): one interval, or several disjoint pieces, open (inf) on
  a side the data do not bound. Like Fieller's set of a ratio, it is unbounded on both sides
  exactly when the S/D coefficient is not significant, which is the honest answer with few
  replicates.
* **The slope coefficient** of the model with slope as a covariate, with its profile-likelihood
  interval and the likelihood-ratio test against the same data fitted without slope
  (deviance difference against chi2(1)): the interval and the test come from one likelihood,
  so the interval excludes 0 exactly when p < 1 - confidence. The log-likelihood of a logistic
  GLM is concave in its coefficients, so the profile of one coefficient is convex and its set
  is one interval (open on a side the data do not bound).
* **Separation**: when one width threshold splits clogged from free runs (complete, or
  quasi-complete with one mixed width), the maximum-likelihood slope is infinite and any fitted
  interval is fake. Then the result is the bracket between the largest always-clogging and the
  smallest never-clogging S/D, flagged ``separated``.
* **Kaplan-Meier** of the clogging time per cell: :mod:`slitflow.metrics.survival`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import stats
from statsmodels.tools.sm_exceptions import PerfectSeparationError, PerfectSeparationWarning

from slitflow.metrics.likelihood import (
    coefficient_interval,
    covariate_lr_p,
    critical_set,
    logit,
)
from slitflow.metrics.profile import ProfileSet

#: P(clog) levels the critical width is reported at.
LEVELS = (0.5, 0.9)


@dataclass
class CriticalWidth:
    """S_c/D at one P(clog) level: the estimate and its profile-likelihood set
    (:class:`~slitflow.metrics.profile.ProfileSet`: one or more pieces, open where unbounded);
    ``low``/``high`` are the set's smallest and largest values (NaN where not defined)."""

    level: float
    estimate: float = math.nan
    set: ProfileSet = field(default_factory=ProfileSet)

    @property
    def low(self) -> float:
        return self.set.low

    @property
    def high(self) -> float:
        return self.set.high


@dataclass
class LogisticFit:
    """A logistic fit of clogged against S/D (and optionally slope) and its critical widths."""

    n: int = 0
    n_clogged: int = 0
    status: str = "no data"  # "fitted", "separated", "one outcome", "no data", "failed"
    params: dict = field(default_factory=dict)
    cov: np.ndarray | None = field(default=None, repr=False)
    deviance: float = math.nan
    null_deviance: float = math.nan
    aic: float = math.nan
    mcfadden_r2: float = math.nan
    bracket: tuple[float, float] = (math.nan, math.nan)
    critical: dict[float, CriticalWidth] = field(default_factory=dict)
    #: Profile-likelihood interval of the covariate's coefficient [per covariate unit] and the
    #: likelihood-ratio p-value against the model without the covariate (NaN without one).
    covariate_low: float = math.nan
    covariate_high: float = math.nan
    covariate_p_lr: float = math.nan

    def summary(self) -> dict:
        out = {k: v for k, v in asdict(self).items()
               if k not in ("params", "cov", "critical", "bracket", "covariate_low",
                            "covariate_high", "covariate_p_lr")}
        out["bracket_low"], out["bracket_high"] = self.bracket
        for name, v in self.params.items():
            out[f"b_{name}"] = v
        if "covariate" in self.params:
            out["b_covariate_low"], out["b_covariate_high"] = \
                self.covariate_low, self.covariate_high
            out["b_covariate_p_lr"] = self.covariate_p_lr
        for lev, c in self.critical.items():
            tag = f"{round(100 * lev)}"
            out[f"Sc_over_D_{tag}"], out[f"Sc_over_D_{tag}_low"], out[f"Sc_over_D_{tag}_high"] = \
                c.estimate, c.low, c.high
            out[f"Sc_over_D_{tag}_set"] = c.set.text() if c.set.pieces else ""
        return out


def separation_bracket(x, y) -> tuple[float, float] | None:
    """(largest S/D where every run clogged, smallest S/D where none did) when a threshold in
    S/D separates the outcomes completely or quasi-completely (clogging at the narrow side),
    else None. Outcomes that separate the other way round (clogging at the wide side) give
    the bracket the other way round, (largest never-clogging, smallest always-clogging). With
    one outcome only, the bracket is open on one side: (largest S/D, inf) when every run
    clogged, (-inf, smallest S/D) when none did."""
    x, y = np.asarray(x, float), np.asarray(y, bool)
    if not len(y):
        return None
    if y.all():   # one outcome: bounded on one side only
        return (float(x.max()), math.inf)
    if not y.any():
        return (-math.inf, float(x.min()))
    if x[y].max() <= x[~y].min():
        cells = pd.Series(y).groupby(x).agg(["all", "any"])
        return (float(cells.index[cells["all"]].max()), float(cells.index[~cells["any"]].min()))
    if x[~y].max() <= x[y].min():
        cells = pd.Series(y).groupby(x).agg(["all", "any"])
        return (float(cells.index[~cells["any"]].max()), float(cells.index[cells["all"]].min()))
    return None


def _glm(y, exog, offset=None):
    with warnings.catch_warnings():
        warnings.simplefilter("error", PerfectSeparationWarning)
        return sm.GLM(y, exog, family=sm.families.Binomial(), offset=offset).fit()


def logistic_fit(x, y, covariate=None, *, at=None, confidence: float = 0.95,
                 levels=LEVELS) -> LogisticFit:
    """Fit logit P(clog) = b0 + b1 S/D (+ b2 covariate) to 0/1 outcomes.

    Parameters
    ----------
    x : array_like
        Relative opening S/D of each run [-].
    y : array_like of {0, 1}
        Clogged (1) or not (0).
    covariate : array_like, optional
        A second regressor, e.g. the slope [deg].
    at : float, optional
        The covariate value the critical widths are evaluated at (required with a covariate).
    confidence : float
        Level of the profile-likelihood intervals.
    levels : sequence of float
        P(clog) of the critical widths S_c/D reported (e.g. 0.5 and 0.9).

    Returns
    -------
    LogisticFit
        Status (``fitted``, ``separated``, ``one outcome``, ``no data``, ``failed``),
        coefficients, deviances, AIC, McFadden R^2 and each critical width with its interval.

    Notes
    -----
    Perfect or quasi-complete separation in S/D (checked for the model without covariate,
    and caught from statsmodels' PerfectSeparationWarning/Error for either) gives status
    ``separated`` with :func:`separation_bracket` and no fitted interval: the data then say
    only between which widths the switch lies (``docs/design.md``).

    Examples
    --------
    >>> fit = logistic_fit([2, 3, 4, 5, 6, 7, 8, 9], [1, 1, 1, 0, 1, 0, 0, 0])
    >>> fit.status, fit.n, fit.n_clogged, 4 < fit.critical[0.5].estimate < 7
    ('fitted', 8, 4, True)
    """
    if covariate is not None and at is None:
        raise ValueError("logistic_fit: a covariate needs the value `at` to evaluate S_c at")
    x = np.asarray(x, float)
    y = np.asarray(y, bool).astype(float)
    out = LogisticFit(n=len(y), n_clogged=int(y.sum()))
    if not len(y):
        return out
    if y.all() or not y.any():
        out.status = "one outcome"
        out.bracket = separation_bracket(x, y)
        return out
    bracket = separation_bracket(x, y) if covariate is None else None
    extra = None if covariate is None else np.asarray(covariate, float) - float(at)
    exog = sm.add_constant(np.column_stack([x] + ([extra] if extra is not None else [])),
                           has_constant="add")
    names = ["const", "S_over_D"] + (["covariate"] if extra is not None else [])
    res = None
    if bracket is None:
        try:
            res = _glm(y, exog)
        except (PerfectSeparationError, PerfectSeparationWarning):
            res = None
        except (np.linalg.LinAlgError, ValueError):
            out.status = "failed"
            return out
    if res is None:
        out.status = "separated"
        if bracket is None and extra is not None:   # the bracket of the slope evaluated at
            here = np.isclose(extra, 0.0)
            bracket = separation_bracket(x[here], y[here])
        out.bracket = bracket or (math.nan, math.nan)
        return out
    out.status = "fitted"
    out.params = dict(zip(names, map(float, res.params), strict=True))
    out.cov = np.asarray(res.cov_params())
    out.deviance, out.null_deviance = float(res.deviance), float(res.null_deviance)
    out.aic = float(res.aic)
    out.mcfadden_r2 = 1.0 - float(res.llf) / float(res.llnull)
    if extra is not None:
        se = float(np.sqrt(out.cov[2, 2]))
        out.covariate_low, out.covariate_high = coefficient_interval(
            y, x, extra, out.params["covariate"], se, out.deviance, confidence)
        out.covariate_p_lr = covariate_lr_p(y, x, out.deviance)
    b0, b1 = out.params["const"], out.params["S_over_D"]
    for lev in levels:
        est = (logit(lev) - b0) / b1 if b1 != 0 else math.nan
        found = (critical_set(y, x, extra, out.deviance, lev, confidence)
                 if math.isfinite(est) else ProfileSet())
        out.critical[lev] = CriticalWidth(lev, est, found)
    return out


def predict_band(fit: LogisticFit, x, *, at_extra: float = 0.0, confidence: float = 0.95
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, low, high) of a fitted model along S/D ``x``: the Wald band of the linear predictor
    (from the fit's covariance) mapped through the logistic function, so it stays in [0, 1]."""
    x = np.asarray(x, float)
    rows = [np.ones_like(x), x] + ([np.full_like(x, at_extra)] if "covariate" in fit.params
                                   else [])
    X = np.column_stack(rows)
    beta = np.array(list(fit.params.values()))
    eta = X @ beta
    se = np.sqrt(np.einsum("ij,jk,ik->i", X, fit.cov, X))
    z = stats.norm.ppf(0.5 + confidence / 2)
    expit = stats.logistic.cdf
    return expit(eta), expit(eta - z * se), expit(eta + z * se)


def open_outcomes(metrics: pd.DataFrame) -> pd.DataFrame:
    """The finished open-barrier cases with a clogging outcome: slope, S/D, clogged, t_end,
    t_clog (S/D = slit_over_r / 2)."""
    d = metrics[(metrics["state"] == "done") & ~metrics["closed"].astype(bool)]
    d = d[d["jammed"].notna()]
    return pd.DataFrame({
        "case": d["case"], "slope": d["slope"].astype(float),
        "S_over_D": (d["slit_over_r"].astype(float) / 2).round(6),
        "clogged": d["jammed"].astype(bool), "t_end": d["t_end"].astype(float),
        "t_clog": pd.to_numeric(d["t_clog"], errors="coerce")})


@dataclass
class SlopeFit:
    """One fitted clogging model evaluated at one slope.

    Attributes
    ----------
    slope : float
        The slope it is evaluated at [deg].
    model : str
        "per slope" (the cases of that slope alone) or "slope covariate" (the cases of every
        slope in ``slopes``, with slope as a covariate).
    fit : LogisticFit
        The fit (:func:`logistic_fit`).
    slopes : (float, float)
        Lowest and highest slope of the covariate fit's cases (NaN for a per-slope fit).

    Examples
    --------
    >>> SlopeFit(40.0, "per slope", LogisticFit()).fit.status
    'no data'
    """

    slope: float
    model: str
    fit: LogisticFit
    slopes: tuple[float, float] = (math.nan, math.nan)


def slope_fits(metrics: pd.DataFrame, confidence: float = 0.95,
               covariate_slopes: tuple[float, float] | None = None) -> list[SlopeFit]:
    """The fitted clogging models of a study, each evaluated at one slope.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Metrics rows (``metrics.csv``, or pooled with ``--pool``).
    confidence : float
        Level of the critical widths' intervals.
    covariate_slopes : (float, float), optional
        Lowest and highest slope [deg] of the slope-covariate fit (None: all slopes).

    Returns
    -------
    list of SlopeFit
        The per-slope fit of every slope, then, where more than one slope lies within
        ``covariate_slopes``, the slope-covariate fit over those slopes evaluated at each of
        them: the fits the design table lists and the design chart draws.

    Examples
    --------
    >>> import pandas as pd
    >>> fits = slope_fits(pd.read_csv("docs/reproduction/paper/metrics.csv"))
    >>> sorted({f.model for f in fits}), [f.slope for f in fits][:3]
    (['per slope', 'slope covariate'], [10.0, 20.0, 30.0])
    """
    o = open_outcomes(metrics)
    out = [SlopeFit(slope, "per slope",
                    logistic_fit(g["S_over_D"], g["clogged"], confidence=confidence),
                    (slope, slope))
           for slope, g in o.groupby("slope", sort=True)]
    if covariate_slopes is not None:
        lo, hi = sorted(map(float, covariate_slopes))
        o = o[o["slope"].between(lo - 1e-9, hi + 1e-9)]
    if o["slope"].nunique() > 1:
        span = (float(o["slope"].min()), float(o["slope"].max()))
        out += [SlopeFit(slope, "slope covariate",
                         logistic_fit(o["S_over_D"], o["clogged"], o["slope"], at=slope,
                                      confidence=confidence), span)
                for slope in sorted(o["slope"].unique())]
    return out


def fits_table(fits: list[SlopeFit]) -> pd.DataFrame:
    """One row per :class:`SlopeFit`: slope, model, the slopes of its cases (``fit_slope_min``,
    ``fit_slope_max``) and the fit's :meth:`LogisticFit.summary`."""
    return pd.DataFrame([{"slope": f.slope, "model": f.model, "fit_slope_min": f.slopes[0],
                          "fit_slope_max": f.slopes[1], **f.fit.summary()} for f in fits])


def fits_per_slope(metrics: pd.DataFrame, confidence: float = 0.95,
                   covariate_slopes: tuple[float, float] | None = None) -> pd.DataFrame:
    """The clogging fits of a study as a table, one row per slope and model.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Metrics rows (``metrics.csv``, or pooled).
    confidence : float
        Level of the critical widths' intervals.
    covariate_slopes : (float, float), optional
        Lowest and highest slope [deg] of the slope-covariate fit (None: all slopes).

    Returns
    -------
    pandas.DataFrame
        The "slope" rows of ``design.csv``: ``model`` ("per slope" or "slope covariate"),
        ``slope`` [deg], the fit's status, coefficients and ``Sc_over_D_50``/``_90`` with
        their intervals.

    Examples
    --------
    >>> import pandas as pd
    >>> t = fits_per_slope(pd.read_csv("docs/reproduction/paper/metrics.csv"))
    >>> list(t["model"].unique())
    ['per slope', 'slope covariate']
    """
    return fits_table(slope_fits(metrics, confidence, covariate_slopes))
