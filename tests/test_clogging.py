"""The clogging statistics (docs/design.md): logistic fits with a known critical width,
separation, the slope covariate, the design chart band, and Kaplan-Meier on a tiny censored
set against the hand-computed product-limit values."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import statsmodels.api as sm
from scipy import stats

from slitflow.metrics import clogging, likelihood, survival


def _synthetic(b0, b1, seed, reps=40, slope_coef=0.0, slopes=(0.0,)):
    rng = np.random.default_rng(seed)
    x = np.tile(np.repeat(np.linspace(1.5, 4.5, 7), reps), len(slopes))
    s = np.repeat(np.asarray(slopes, float), 7 * reps)
    p = 1 / (1 + np.exp(-(b0 + b1 * x + slope_coef * s)))
    return x, rng.random(len(x)) < p, s


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_logistic_fit_recovers_a_known_critical_width_within_its_interval(seed):
    b0, b1 = 8.0, -3.0   # P = 0.5 at S/D = 8/3, P = 0.9 at (ln 9 - 8) / -3
    x, y, _ = _synthetic(b0, b1, seed)
    f = clogging.logistic_fit(x, y)
    assert f.status == "fitted" and f.n == len(x)
    for lev, true in ((0.5, 8 / 3), (0.9, (math.log(9) - b0) / b1)):
        c = f.critical[lev]
        assert c.low < true < c.high, (lev, c)
        assert c.low < c.estimate < c.high and c.high - c.low < 0.8
    assert f.critical[0.9].estimate < f.critical[0.5].estimate   # narrower slit clogs more
    assert 0 < f.mcfadden_r2 < 1 and f.deviance < f.null_deviance
    assert f.aic == pytest.approx(f.deviance + 4)   # Bernoulli: -2 llf = deviance, k = 2


def test_profile_interval_is_where_the_likelihood_ratio_crosses_chi2():
    x, y, _ = _synthetic(8.0, -3.0, 4)
    f = clogging.logistic_fit(x, y, confidence=0.95)
    c = f.critical[0.5]
    for end in (c.low, c.high):
        d = likelihood.profile_deviance(y.astype(float), x, None, end, 0.5)
        assert d - f.deviance == pytest.approx(3.841, abs=1e-3)


def test_separated_outcomes_give_the_bracket_not_a_fit():
    # complete: always clogs at 2 and 2.5, never at 3 and 3.5
    x = [2, 2, 2.5, 2.5, 3, 3, 3.5, 3.5]
    y = [1, 1, 1, 1, 0, 0, 0, 0]
    f = clogging.logistic_fit(x, y)
    assert f.status == "separated" and f.bracket == (2.5, 3.0) and not f.critical
    # quasi-complete: one mixed width between them; the bracket spans it
    f = clogging.logistic_fit([2, 2, 2.5, 2.5, 3, 3], [1, 1, 1, 0, 0, 0])
    assert f.status == "separated" and f.bracket == (2.0, 3.0)
    # overlapping outcomes are fitted
    assert clogging.logistic_fit([2, 2, 2.5, 2.5, 3, 3], [1, 0, 1, 0, 0, 1]).status == "fitted"
    one = clogging.logistic_fit([2, 3], [1, 1])
    assert one.status == "one outcome" and one.bracket == (3.0, math.inf)
    assert clogging.logistic_fit([2, 3], [0, 0]).bracket == (-math.inf, 2.0)
    assert clogging.logistic_fit([], []).status == "no data"


def test_slope_covariate_model_recovers_the_shift_of_the_critical_width():
    # logit P = 8 - 3 x + 0.05 (theta - 30): S_c(P=0.5) = (8 + 0.05 (theta - 30)) / 3
    x, y, s = _synthetic(8.0, -3.0, 5, reps=30, slope_coef=0.05, slopes=(20.0, 30.0, 40.0))
    y = np.random.default_rng(5).random(len(x)) < 1 / (1 + np.exp(-(8 - 3 * x + 0.05 * (s - 30))))
    for theta in (20.0, 40.0):
        f = clogging.logistic_fit(x, y, s, at=theta)
        c = f.critical[0.5]
        true = (8 + 0.05 * (theta - 30)) / 3
        assert f.status == "fitted" and c.low < true < c.high, (theta, c)
    with pytest.raises(ValueError, match="covariate"):
        clogging.logistic_fit(x, y, s)   # a covariate needs the value to evaluate at


def test_slope_coefficient_interval_and_likelihood_ratio_test():
    x, y, s = _synthetic(8.0, -3.0, 7, reps=30, slope_coef=0.15, slopes=(30.0, 40.0))
    f = clogging.logistic_fit(x, y, s, at=30.0)
    b2 = f.params["covariate"]
    assert f.covariate_low < 0.15 < f.covariate_high and f.covariate_low < b2 < f.covariate_high
    yf = y.astype(float)
    exog = np.column_stack([np.ones_like(x), x])
    for end in (f.covariate_low, f.covariate_high):   # where the deviance rises by chi2_1(0.95)
        d = likelihood.offset_deviance(yf, exog, end * (s - 30.0))
        assert d - f.deviance == pytest.approx(3.841, abs=1e-3)
    # the likelihood-ratio test, by hand from the model without slope
    reduced = sm.GLM(yf, exog, family=sm.families.Binomial()).fit().deviance
    assert f.covariate_p_lr == pytest.approx(stats.chi2.sf(reduced - f.deviance, 1))
    # one likelihood: 0 lies outside the 95 % interval exactly when p < 0.05
    assert (f.covariate_p_lr < 0.05) == (not f.covariate_low < 0 < f.covariate_high)
    row = clogging.fits_table([clogging.SlopeFit(30.0, "slope covariate", f)]).iloc[0]
    assert row["b_covariate_low"] == f.covariate_low and row["b_covariate_p_lr"] < 0.05
    # without slope in the data-generating model the test does not reject (this seed)
    x, y, s = _synthetic(8.0, -3.0, 8, reps=30, slope_coef=0.0, slopes=(30.0, 40.0))
    g = clogging.logistic_fit(x, y, s, at=30.0)
    assert g.covariate_p_lr > 0.05 and g.covariate_low < 0 < g.covariate_high
    assert math.isnan(clogging.logistic_fit(x, y).covariate_p_lr)


def test_prediction_band_contains_the_fit_and_stays_in_0_1():
    x, y, _ = _synthetic(8.0, -3.0, 6, reps=5)
    f = clogging.logistic_fit(x, y)
    grid = np.linspace(0, 6, 50)
    p, lo, hi = clogging.predict_band(f, grid)
    assert ((0 <= lo) & (lo <= p) & (p <= hi) & (hi <= 1)).all()
    assert p[0] > 0.9 > 0.1 > p[-1]


def test_kaplan_meier_matches_the_product_limit_by_hand():
    # clogs at 2, 5, 8; censored (still discharging, or drained) at 3 and 10
    km = survival.clog_survival(t_end=[20, 3, 20, 20, 10], t_clog=[2, np.nan, 5, 8, np.nan],
                                clogged=[True, False, True, True, False])
    assert km["time"].tolist() == [2.0, 5.0, 8.0]
    s1, s2, s3 = 4 / 5, 4 / 5 * 2 / 3, 4 / 5 * 2 / 3 * 1 / 2
    assert km["survival"].to_numpy() == pytest.approx([s1, s2, s3])
    assert km["n_risk"].tolist() == [5, 3, 2]
    # Greenwood: se^2 = S^2 sum d / (n (n - d))
    assert km["se"].iloc[1] == pytest.approx(s2 * math.sqrt(1 / 20 + 1 / 6))


def test_outcomes_and_cells_from_a_metrics_table():
    df = pd.DataFrame({
        "case": list("abcdef"), "state": ["done"] * 5 + ["failed"],
        "closed": [False, False, False, False, True, False], "slope": [30.0] * 6,
        "slit_over_r": [4.0, 4.0, 6.0, 6.0, 0.0, 4.0],
        "jammed": [True, False, True, False, None, True], "t_end": [50.0, 100.0, 40.0, 100.0,
                                                                     10.0, 5.0],
        "t_clog": [5.0, None, 30.0, None, None, 1.0]})
    o = clogging.open_outcomes(df)
    assert o["case"].tolist() == list("abcd") and o["S_over_D"].tolist() == [2, 2, 3, 3]
    cells = survival.survival_per_cell(df)
    assert set(cells) == {(30.0, 2.0), (30.0, 3.0)}
    assert cells[(30.0, 2.0)]["survival"].tolist() == [0.5]
    fits = clogging.fits_per_slope(df)
    assert fits["model"].tolist() == ["per slope"] and fits["n"].iloc[0] == 4


def _metrics(x, y, s):
    n = len(x)
    return pd.DataFrame({"case": [f"c{i}" for i in range(n)], "state": "done", "closed": False,
                         "slope": s, "slit_over_r": 2 * np.asarray(x), "jammed": y,
                         "t_end": 100.0, "t_clog": np.where(y, 10.0, np.nan)})


def test_the_slope_covariate_fit_takes_only_the_chosen_slopes():
    # 30 and 40 deg follow logit P = 9.5 - 3 S/D - 0.05 theta (S_c/D(0.5) = 8/3 and 7.5/3);
    # at 10 deg every width jams, which a model linear in slope cannot follow
    x, y, s = _synthetic(9.5, -3.0, 5, reps=30, slope_coef=-0.05, slopes=(30.0, 40.0))
    x10 = np.repeat(np.linspace(1.5, 4.5, 7), 30)
    m = _metrics(np.concatenate([x, x10]), np.concatenate([y, np.ones(len(x10), bool)]),
                 np.concatenate([s, np.full(len(x10), 10.0)]))
    every = clogging.fits_table(clogging.slope_fits(m))
    chosen = clogging.fits_table(clogging.slope_fits(m, covariate_slopes=(30.0, 40.0)))
    cov = chosen[chosen["model"] == "slope covariate"].set_index("slope")
    assert list(cov.index) == [30.0, 40.0]
    assert (cov["n"] == len(x)).all()
    assert (cov["fit_slope_min"] == 30.0).all() and (cov["fit_slope_max"] == 40.0).all()
    for slope, true in ((30.0, 8 / 3), (40.0, 7.5 / 3)):
        r = cov.loc[slope]
        assert r["Sc_over_D_50_low"] < true < r["Sc_over_D_50_high"], (slope, r)
    all_cov = every[every["model"] == "slope covariate"].set_index("slope")
    assert list(all_cov.index) == [10.0, 30.0, 40.0] and (all_cov["fit_slope_min"] == 10).all()
    assert (all_cov["n"] == len(m)).all()
    # the per-slope fits do not depend on the choice
    per = every["model"] == "per slope"
    pd.testing.assert_frame_equal(every[per].reset_index(drop=True),
                                  chosen[chosen["model"] == "per slope"].reset_index(drop=True))
    # a range holding one slope has no covariate model
    one = clogging.slope_fits(m, covariate_slopes=(25.0, 35.0))
    assert {f.model for f in one} == {"per slope"}
