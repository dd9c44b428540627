"""The profile-likelihood set as computed (slitflow.metrics.profile): every piece, open ends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slitflow.metrics import clogging, likelihood
from slitflow.metrics.profile import ProfileSet, scan_set

CUT = 3.841458820694124   # chi2_1(0.95)


def test_two_bounded_pieces_of_a_quartic():
    # (x^2 - 1)(x^2 - 4) <= 0 on [-2, -1] and [1, 2]; positive at +-inf
    s = scan_set(lambda x: (x * x - 1) * (x * x - 4), centre=0.0, scale=1.0, tail=1.0)
    assert len(s.pieces) == 2 and not s.connected
    for (lo, hi), (a, b) in zip(s.pieces, [(-2, -1), (1, 2)], strict=True):
        assert lo == pytest.approx(a, abs=1e-6) and hi == pytest.approx(b, abs=1e-6)
    assert 0.0 not in s and 1.5 in s and (s.low, s.high) == pytest.approx((-2, 2))


def test_open_pieces_follow_the_tail():
    s = scan_set(lambda x: -(x * x - 1) * (x * x - 4), centre=0.0, scale=1.0, tail=-1.0)
    assert [p[0] for p in s.pieces][0] == -math.inf and s.pieces[-1][1] == math.inf
    assert len(s.pieces) == 3 and s.pieces[1] == pytest.approx((-1, 1), abs=1e-6)
    assert s.text() == "(-inf, -2.00] ∪ [-1.00, 1.00] ∪ [2.00, inf)"


def test_a_piece_narrower_than_the_grid_is_found_at_its_sampled_minimum():
    # a bowl whose sampled minimum stays above 0, with a dip 0.004 wide below it at 0.37
    def g(x):
        return 0.5 + (x - 0.37) ** 2 - 0.6 * math.exp(-((x - 0.37) / 0.002) ** 2)
    s = scan_set(g, centre=0.0, scale=1.0, tail=1.0)
    assert len(s.pieces) == 1
    lo, hi = s.pieces[0]
    assert lo < 0.37 < hi and hi - lo < 0.004
    # each end is a crossing, located to the tolerance (1e-6)
    assert g(lo - 2e-6) > 0 > g(lo + 2e-6) and g(hi - 2e-6) < 0 < g(hi + 2e-6)


def test_a_tail_crossing_beyond_the_grid_is_searched_outward():
    # inside up to x = 5000, far beyond the grid's last point (~640 scale)
    s = scan_set(lambda x: x - 5000.0, centre=0.0, scale=1.0, tail=1.0)
    assert s.pieces[0][0] == -math.inf and s.pieces[0][1] == pytest.approx(5000.0)


def test_text_and_empty_set():
    assert ProfileSet(((3.634, 4.1),)).text() == "[3.63, 4.10]"
    assert ProfileSet(((3.634, 4.1), (5.2, math.inf))).text() == "[3.63, 4.10] ∪ [5.20, inf)"
    assert ProfileSet().text() == "∅" and math.isnan(ProfileSet().low)
    assert scan_set(lambda x: 1.0 + x * x, centre=0.0, scale=1.0, tail=1.0).pieces == ()


# S/D 1-4, four runs each, P(clog) hardly depends on S/D (likelihood ratio of S/D: 0.21)
X = np.repeat([1.0, 2.0, 3.0, 4.0], 4)
Y = np.array([1, 1, 1, 0, 1, 1, 0, 0, 1, 1, 0, 1, 1, 0, 0, 1], float)


def _rise(fit, xc, level):
    return likelihood.profile_deviance(Y, X, None, xc, level) - fit.deviance


def test_a_synthetic_fit_whose_profile_set_is_two_disjoint_pieces():
    f = clogging.logistic_fit(X, Y)
    assert f.status == "fitted" and f.null_deviance - f.deviance < CUT
    s = f.critical[0.9].set
    (a, b), (c, d) = s.pieces   # (-inf, 1.66] and [4.40, inf)
    assert a == -math.inf and d == math.inf and 1.0 < b < 2.0 and 4.0 < c < 5.0
    # proven on the profile itself: the gap is rejected, both pieces are not
    assert _rise(f, 3.0, 0.9) > CUT
    assert _rise(f, 0.0, 0.9) < CUT and _rise(f, 6.0, 0.9) < CUT
    for end in (b, c):
        assert _rise(f, end, 0.9) == pytest.approx(CUT, abs=1e-4)
    assert f.critical[0.9].low == -math.inf and f.critical[0.9].high == math.inf
    row = clogging.fits_table([clogging.SlopeFit(30.0, "per slope", f)]).iloc[0]
    assert row["Sc_over_D_90_set"] == s.text() and " ∪ " in row["Sc_over_D_90_set"]


def test_a_synthetic_fit_whose_profile_set_is_the_whole_line():
    f = clogging.logistic_fit(X, Y)
    s = f.critical[0.5].set
    assert s.pieces == ((-math.inf, math.inf),) and s.text() == "(-inf, inf)"
    # the profile stays below the cut everywhere, and tends to the model without S/D
    for xc in (-1e4, -10.0, 0.0, 2.5, 5.0, 10.0, 1e4):
        assert _rise(f, xc, 0.5) < CUT
    assert _rise(f, 1e6, 0.5) == pytest.approx(f.null_deviance - f.deviance, abs=1e-3)


def test_a_significant_width_effect_gives_one_bounded_interval():
    rng = np.random.default_rng(4)
    x = np.repeat(np.linspace(1.5, 4.5, 7), 40)
    y = rng.random(len(x)) < 1 / (1 + np.exp(-(8 - 3 * x)))
    f = clogging.logistic_fit(x, y)
    for lev in (0.5, 0.9):
        s = f.critical[lev].set
        assert s.connected and all(map(math.isfinite, s.pieces[0]))
