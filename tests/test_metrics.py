"""Known-answer tests of the metric definitions (paper Section 3, docs/metrics.md)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from slitflow.metrics import core
from slitflow.metrics.case import case_metrics, case_state
from slitflow.metrics.config import MetricsConfig
from slitflow.metrics.study import compute_study, fill_f0, replicate_summary

DT = 0.005


def _force_series():
    """fx: zero until t = 0.3 s, then a plateau of 200 N plus a Gaussian of 1000 N at 0.5 s."""
    t = np.arange(0, 2.0 + DT / 2, DT)
    fx = np.where(t >= 0.3 - 1e-12, 200.0 + 1000.0 * np.exp(-((t - 0.5) / 0.03) ** 2), 0.0)
    z = np.zeros_like(t)
    return t, fx, z


def test_force_peak_lag_static_known():
    t, fx, z = _force_series()
    my = 0.25 * fx  # force acting at 0.25 m above the base line
    mx = np.where(t > 1.0, -40.0, 10.0)
    fm = core.force_metrics(t, fx, z, z, mx, my, MetricsConfig(static_window=0.5))
    assert fm.t0 == pytest.approx(0.3, abs=1e-9)
    assert fm.F_max_N == pytest.approx(1200.0, rel=1e-9)
    assert fm.t_peak == pytest.approx(0.5, abs=1e-9)
    assert fm.t_lag == pytest.approx(0.2, abs=1e-9)
    assert fm.F_st_N == pytest.approx(200.0, rel=1e-6)
    assert fm.F_over_Fst == pytest.approx(6.0, rel=1e-6)
    assert fm.M_max_over == pytest.approx(300.0, rel=1e-9)
    assert fm.M_max_x == pytest.approx(40.0)  # peak magnitude, sign ignored
    # the smoothed peak is lower than the raw one but at the same time
    assert 200 < fm.F_max_N_ma < fm.F_max_N
    assert fm.t_lag_ma == pytest.approx(0.2, abs=DT)


def test_moving_average_of_single_sample_spike():
    """A one-sample spike (a grain impact shorter than the print interval) is divided by the
    number of samples in the window: the raw peak depends on sampling, the smoothed one less."""
    t = np.arange(0, 1.0, DT)
    y = np.full_like(t, 100.0)
    y[100] = 100.0 + 5500.0
    ma = core.moving_average(t, y, 0.05)  # 10 samples -> 11 (odd, centred)
    assert ma.max() == pytest.approx(100.0 + 5500.0 / 11)
    assert np.argmax(ma) == 100 or abs(int(np.argmax(ma)) - 100) <= 5
    assert ma[0] == pytest.approx(100.0)  # no zero padding at the edges


def test_first_arrival_threshold_and_none():
    t = np.arange(5) * 0.1
    f = np.array([[0, 0, 0], [0, 0.5, 0], [2, 0, 0], [0, 0, 0], [9, 0, 0]], float)
    assert core.first_arrival(t, f) == pytest.approx(0.1)  # any component counts
    assert core.first_arrival(t, f, threshold=1.0) == pytest.approx(0.2)
    assert math.isnan(core.first_arrival(t, np.zeros((5, 3))))


GEOM = core.SlitGeometry(barrier_x=2.0, thickness=0.0, height=1.0, slits=[(0.4, 0.6)],
                         diameter=0.1)


def _frame(grains):
    """grains: list of (x, y, z, ke)."""
    a = np.array(grains, float).reshape(-1, 4)
    return a[:, 0], a[:, 1], a[:, 2], a[:, 3]


def test_interval_membership_and_halt():
    cfg = MetricsConfig()
    x, y, z, ke = _frame([
        (1.95, 0.5, 0.05, 1e-7),   # interval 0, halted
        (1.85, 0.45, 0.05, 1e-7),  # interval 0, x at 1.5 D upstream: inside the 2 D window
        (1.95, 0.5, 0.15, 1e-3),   # interval 1, moving
        (1.95, 0.3, 0.25, 0.0),    # interval 2 but outside the slit in y: excluded
        (2.10, 0.5, 0.35, 0.0),    # interval 3 but 1 D downstream: outside the window
        (1.70, 0.5, 0.45, 0.0),    # interval 4 but 3 D upstream: outside the window
        (1.95, 0.5, 1.00, 0.0),    # top edge -> last interval
    ])
    count, kesum, halted = core.interval_state(x, y, z, ke, GEOM, cfg)
    assert count.tolist() == [2, 1, 0, 0, 0, 0, 0, 0, 0, 1]
    assert kesum[0] == pytest.approx(2e-7)
    assert halted.tolist() == [True, False, False, False, False, False, False, False, False, True]
    # threshold is configurable: 1e-2 J makes the moving grain halted
    _, _, h2 = core.interval_state(x, y, z, ke, GEOM, MetricsConfig(ke_threshold=1e-2))
    assert h2[1]


def test_arch_known_halt_times():
    """Six frames 1 s apart, t0 = 0.5 s. Intervals 0-2 are built so their t_stop is known:
    0 halts at t=1 for good; 1 halts at t=2, moves at t=3 (unjams), halts again from t=4;
    2 halts only in the last frame; 4 halts from t=2 but 3 is empty at the end (so the
    contiguous arch is 0-2, height 0.3, the highest halted one is 4, top 0.5); 6 halted at
    t=3 then empties (not halted at the end)."""
    cfg = MetricsConfig()
    slow, fast = 1e-7, 1.0
    times = np.arange(6.0)
    hist = []
    for k, tf in enumerate(times):
        g = []
        g.append((1.95, 0.5, 0.05, slow if tf >= 1 else fast))
        g.append((1.95, 0.5, 0.15, slow if tf in (2,) or tf >= 4 else fast))
        g.append((1.95, 0.5, 0.25, slow if tf == 5 else fast))
        if tf < 4:
            g.append((1.95, 0.5, 0.35, fast))
        g.append((1.95, 0.5, 0.45, slow if tf >= 2 else fast))
        if tf == 3:
            g.append((1.95, 0.5, 0.65, slow))
        hist.append(core.interval_state(*_frame(g), GEOM, cfg)[2])
        assert k == len(hist) - 1
    arch = core.arch_from_history(times, np.array(hist), t0=0.5, cfg=cfg)
    assert arch.halted_end.tolist()[:7] == [True, True, True, False, True, False, False]
    expect = [1.0, 4.0, 5.0, math.nan, 2.0]
    np.testing.assert_allclose(arch.t_stop[:5], expect)
    np.testing.assert_allclose(arch.t_stop_minus_t0[:5], np.array(expect) - 0.5)
    assert np.isnan(arch.t_stop[5:]).all()
    np.testing.assert_allclose(arch.centre_over_H[:3], [0.05, 0.15, 0.25])
    assert arch.arch_height_over_Hbar == pytest.approx(0.3)
    highest = core.arch_from_history(times, np.array(hist), 0.5,
                                     MetricsConfig(arch_contiguous=False))
    assert highest.arch_height_over_Hbar == pytest.approx(0.5)


def test_jammed_definition():
    t = np.arange(0, 2.0, 0.01)
    gm = 1.3
    flowing = np.minimum(t, 1.9) * 10 * gm       # still passing grains near the end
    stopped = np.minimum(t, 1.0) * 10 * gm       # nothing passes in the last second
    assert core.is_jammed(t, stopped, gm, 0.3)
    assert not core.is_jammed(t, flowing, gm, 0.3)
    assert not core.is_jammed(t, stopped, gm, 0.0)  # no arch stands: the slit simply emptied
    assert core.is_jammed(t, stopped, gm, 0.0, MetricsConfig(clog_requires_arch=False))


def test_jammed_with_a_minimum_retained_fraction():
    t = np.arange(0, 2.0, 0.01)
    gm = 1.3
    stopped = np.minimum(t, 1.0) * 10 * gm       # 13 kg passed, then nothing
    half = MetricsConfig(clog_min_retained=0.5)
    # 13 of 20 kg passed: 35 % retained, below one half: the slit drained past its arch
    assert core.is_jammed(t, stopped, gm, 0.1)
    assert not core.is_jammed(t, stopped, gm, 0.1, half, released_mass=20.0)
    # 13 of 100 kg passed: 87 % retained
    assert core.is_jammed(t, stopped, gm, 0.1, half, released_mass=100.0)
    assert not core.is_jammed(t, stopped, gm, 0.1, half)   # no released mass: cannot hold
    flowing = np.minimum(t, 1.9) * 10 * gm
    assert not core.is_jammed(t, flowing, gm, 0.1, half, released_mass=1000.0)


def test_clog_time_is_the_last_growth_of_the_passed_mass():
    t = np.arange(0, 2.0, 0.01)
    gm = 1.3
    # 10 grains/s until 1 s, then nothing: within the 0.5-grain tolerance the outlet last
    # passed material at 1 s - 0.5 grain / (10 grains/s) = 0.95 s
    stopped = np.minimum(t, 1.0) * 10 * gm
    assert core.clog_time(t, stopped, gm) == pytest.approx(0.95, abs=0.011)
    wide = MetricsConfig(clog_tolerance_grains=5.0)
    assert core.clog_time(t, stopped, gm, wide) == pytest.approx(0.5, abs=0.011)
    # a late single grain at 1.5 s moves it there
    late = stopped + np.where(t >= 1.5, gm, 0.0)
    assert core.clog_time(t, late, gm) == pytest.approx(1.5, abs=0.011)
    assert math.isnan(core.clog_time(np.zeros(0), np.zeros(0), gm))


def test_wilson_interval_known_values():
    p, lo, hi = core.wilson_interval(0, 10)
    assert p == 0.0 and lo == pytest.approx(0.0, abs=1e-12) and hi == pytest.approx(0.2775, abs=1e-4)
    p, lo, hi = core.wilson_interval(5, 10)
    assert p == 0.5 and lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634,
                                                                                        abs=1e-4)
    assert math.isnan(core.wilson_interval(0, 0)[0])


def test_approach_froude_known():
    """A 0.2 m deep layer moving at 2 m/s on a 30 deg bed: Fr = 2 / sqrt(g 0.2 cos 30)."""
    xs = np.arange(0.0, 1.95, 0.1)
    zs = np.array([0.05, 0.15])
    x, z = (a.ravel() for a in np.meshgrid(xs, zs))
    vx = np.full_like(x, 2.0)
    r = np.full_like(x, 0.05)
    x = np.append(x, 2.5)  # a grain already past the barrier is ignored
    z, vx, r = np.append(z, 0.05), np.append(vx, 9.0), np.append(r, 0.05)
    af = core.approach_from_frame(x, z, vx, r, barrier_x=2.0, diameter=0.1, slope_deg=30.0)
    assert af.depth == pytest.approx(0.2)
    assert af.front_velocity == pytest.approx(2.0)
    assert af.froude == pytest.approx(2.0 / math.sqrt(9.81 * 0.2 * math.cos(math.radians(30))))


def test_f0_from_closed_case_same_slope():
    df = pd.DataFrame({
        "case": ["a_closed", "a_open", "b_open"], "slope": [30.0, 30.0, 40.0],
        "closed": [True, False, False], "model": ["hooke"] * 3, "rolling": ["cdt"] * 3,
        "replicate": [1, 1, 1], "state": ["done"] * 3, "F_max_N": [1000.0, 400.0, 50.0],
        "F0_N": [math.nan] * 3, "F_over_F0": [math.nan] * 3})
    fill_f0(df)
    assert df["F_over_F0"].tolist()[:2] == [1.0, 0.4]
    assert math.isnan(df.at[2, "F_over_F0"])  # no closed case at 40 deg


def test_replicate_summary_and_clogging():
    df = pd.DataFrame({
        "slope": [30.0] * 4, "slit_over_r": [4.0] * 4, "closed": [False] * 4,
        "model": ["hooke"] * 4, "rolling": ["cdt"] * 4, "state": ["done"] * 3 + ["failed"],
        "jammed": [True, False, True, True], "F_max_N": [1.0, 2.0, 3.0, 99.0]})
    for m in ("t0", "arch_height_over_Hbar"):
        df[m] = 0.0
    s = replicate_summary(df)
    r = s.iloc[0]
    assert r["n"] == 3 and r["n_jammed"] == 2  # the failed replicate is not counted
    assert r["F_max_N_mean"] == pytest.approx(2.0) and r["F_max_N_std"] == pytest.approx(1.0)
    p, lo, hi = core.wilson_interval(2, 3)
    assert (r["clog_probability"], r["clog_ci_low"], r["clog_ci_high"]) == (p, lo, hi)


# --------------------------------------------------------------------------- real LIGGGHTS


def test_real_smoke_closed_case_retains_everything(smoke_ran):
    """Closed barrier, real LIGGGHTS run: nothing passes (%nr = 0) and the mass is conserved,
    retained + passed = released to within one grain; the open case balances too."""
    closed = smoke_ran / "theta40_closed"
    assert case_state(closed)[0] == "done"
    res = case_metrics(closed)
    assert res.ok
    row = res.row
    released = json.loads((closed / "case.json").read_text())["derived"]["released_mass"]
    grain = json.loads((closed / "case.json").read_text())["derived"]["grain_mass"]
    assert row["pct_not_retained"] == 0.0
    assert row["passed_mass"] == 0.0
    assert row["retained_mass"] + row["passed_mass"] == pytest.approx(released, abs=grain)
    assert row["n_frames"] >= 2
    assert math.isnan(row["arch_height_over_Hbar"]) and row["F_over_F0"] == 1.0
    assert row["t0"] > 0 and row["F_max_N"] > 0 and row["t_lag"] >= 0
    assert row["F_max_N_ma"] <= row["F_max_N"]

    df, _ = compute_study(smoke_ran)
    op = df.set_index("case").loc["theta40_Sr4"]
    assert abs(op["mass_balance_error"]) < grain
    assert 0 <= op["pct_not_retained"] <= 100
    assert op["F_over_F0"] == pytest.approx(op["F_max_N"] / row["F_max_N"])


def test_moving_average_window_longer_than_the_series():
    """A window wider than a short series (a run of a few hundred steps) averages over the
    whole series and still gives one value per sample."""
    t = np.arange(20) * 1e-3
    y = np.arange(20, dtype=float)
    out = core.moving_average(t, y, 0.05)  # 51 samples asked, 20 there
    assert out.shape == y.shape
    assert out[9] == pytest.approx(y[:19].mean())  # centred window of 19 samples
    assert out[0] == pytest.approx(y[:10].mean())
