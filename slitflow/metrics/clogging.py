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
* **Kaplan-Meier** (statsmodels ``SurvfuncRight``) of the clogging time per cell: a run that
  has not clogged by its end time (still discharging, or drained) is right-censored there.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import optimize, stats
from statsmodels.duration.survfunc import SurvfuncRight
from statsmodels.tools.sm_exceptions import PerfectSeparationError, PerfectSeparationWarning

from slitflow.metrics.profile import ProfileSet, scan_set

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


def _logit(p: float) -> float:
    return math.log(p / (1 - p))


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


def _offset_deviance(y, exog, offset) -> float:
    """Deviance of the GLM with a fixed offset; inf where it cannot be fitted (separated)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            dev = float(sm.GLM(y, exog, family=sm.families.Binomial(), offset=offset)
                        .fit().deviance)
    except (PerfectSeparationError, np.linalg.LinAlgError, ValueError):
        return math.inf
    return dev if math.isfinite(dev) else math.inf


def _profile_deviance(y, x, extra, xc: float, level: float) -> float:
    """Deviance of the model constrained to P(clog) = level at S/D = xc (and at the covariate
    values ``extra`` is centred on): logit P = logit(level) + b1 (x - xc) + b2 . extra."""
    exog = np.column_stack([x - xc] + ([extra] if extra is not None else []))
    return _offset_deviance(y, exog, np.full(len(y), _logit(level)))


def critical_set(y, x, extra, deviance: float, level: float, confidence: float) -> ProfileSet:
    """Profile-likelihood set of the S/D at which P(clog) = ``level``: every x_c with
    D(x_c) - D_min <= chi2_1(confidence), D(x_c) the deviance of the model constrained to
    P = level at x_c (:func:`_profile_deviance`). As x_c -> +-inf that model tends to the one
    without S/D (b1 -> 0 with b1 x_c fixed), whose deviance is the limit of D at both ends, so
    the set is unbounded on both sides exactly when the likelihood-ratio test of S/D does not
    reject at ``confidence``. Scanned and refined by :func:`slitflow.metrics.profile.scan_set`
    (its docstring gives the method's limits)."""
    cut = deviance + stats.chi2.ppf(confidence, 1)
    without_x = (np.ones((len(y), 1)) if extra is None
                 else sm.add_constant(extra[:, None], has_constant="add"))
    tail = _offset_deviance(y, without_x, None) - cut
    span = max(float(np.ptp(x)), 1.0)
    return scan_set(lambda xc: _profile_deviance(y, x, extra, xc, level) - cut,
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
        return _offset_deviance(y, exog, b2 * extra) - cut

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
    reduced = _offset_deviance(y, sm.add_constant(x, has_constant="add"), None)
    if not math.isfinite(reduced):
        return math.nan
    return float(stats.chi2.sf(max(reduced - deviance, 0.0), 1))


def logistic_fit(x, y, covariate=None, *, at=None, confidence: float = 0.95,
                 levels=LEVELS) -> LogisticFit:
    """Fit logit P(clog) = b0 + b1 S/D (+ b2 covariate) to 0/1 outcomes ``y``.

    The critical widths are evaluated at covariate value ``at`` (required with a covariate).
    Perfect or quasi-complete separation in S/D (checked for the model without covariate, and
    caught from statsmodels' PerfectSeparationWarning/Error for either) gives status
    ``separated`` with :func:`separation_bracket` and no fitted interval.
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
        est = (_logit(lev) - b0) / b1 if b1 != 0 else math.nan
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
    """One fitted model evaluated at one slope: ``model`` is "per slope" (the cases of that
    slope alone) or "slope covariate" (the cases of every slope in ``slopes``, the lowest and
    highest taken, with slope as a covariate, evaluated at ``slope``)."""

    slope: float
    model: str
    fit: LogisticFit
    slopes: tuple[float, float] = (math.nan, math.nan)


def slope_fits(metrics: pd.DataFrame, confidence: float = 0.95,
               covariate_slopes: tuple[float, float] | None = None) -> list[SlopeFit]:
    """The per-slope fit of every slope, then, where more than one slope lies within
    ``covariate_slopes`` (lowest, highest; None: all), the slope-covariate fit over those
    slopes evaluated at each of them: the fits the design table lists and the design chart
    draws."""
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
    """One row per slope for the per-slope fit (``model = "per slope"``) and one per slope for
    the pooled fit with slope as a covariate (``model = "slope covariate"``)."""
    return fits_table(slope_fits(metrics, confidence, covariate_slopes))


def clog_survival(t_end, t_clog, clogged) -> pd.DataFrame:
    """Kaplan-Meier estimate of P(not yet clogged at t): event = clogged at ``t_clog``, else
    right-censored at ``t_end``. Columns time, survival, se, n_risk, n_events."""
    clogged = np.asarray(clogged, bool)
    t = np.where(clogged, np.asarray(t_clog, float), np.asarray(t_end, float))
    if not len(t):
        return pd.DataFrame(columns=["time", "survival", "se", "n_risk", "n_events"])
    sf = SurvfuncRight(t, clogged.astype(int))
    return pd.DataFrame({"time": sf.surv_times, "survival": sf.surv_prob,
                         "se": sf.surv_prob_se, "n_risk": sf.n_risk, "n_events": sf.n_events})


def survival_per_cell(metrics: pd.DataFrame) -> dict[tuple[float, float], pd.DataFrame]:
    """:func:`clog_survival` per (slope, S/D) cell of the finished open-barrier cases."""
    o = open_outcomes(metrics)
    return {(s, x): clog_survival(g["t_end"], g["t_clog"], g["clogged"])
            for (s, x), g in o.groupby(["slope", "S_over_D"], sort=True)}
