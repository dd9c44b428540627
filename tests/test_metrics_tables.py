"""Stage (b) on synthetic tables with known answers, and the archive size of a full-scale case."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from slitflow.archive.layout import read_case_file, write_case_file
from slitflow.metrics import core
from slitflow.metrics.case import metrics_from_tables
from slitflow.metrics.config import MetricsConfig
from slitflow.metrics.tables import CaseTables, FinalFrame, FrameTable

D, SLOPE = 0.1, 30.0


def test_approach_from_series_known_answer():
    t = np.arange(1, 101) * 0.01  # 0.01 .. 1.00 s
    n = np.where((t >= 0.30) & (t <= 0.80), 12, 0)  # occupied from 0.30 s
    vx = np.where(n > 0, 2.0 + (t - 0.3), 0.0)
    depth = np.where(n > 0, 0.25, 0.0)
    t0 = 0.505  # rows 0.30 .. 0.50 qualify (21 rows)
    cfg = MetricsConfig(gauge_upstream_D=10.0)
    a = core.approach_from_series(t, n, vx, depth, t0, diameter=D, slope_deg=SLOPE, cfg=cfg)
    assert a.depth == pytest.approx(0.25)
    assert a.gauge_velocity == pytest.approx(2.0 + 0.1)  # mean of 2.0 .. 2.2
    assert a.front_velocity == pytest.approx(10 * D / (t0 - 0.30))
    assert a.froude == pytest.approx(a.front_velocity / math.sqrt(
        9.81 * 0.25 * math.cos(math.radians(SLOPE))))
    empty = core.approach_from_series(t, n, vx, depth, 0.2, diameter=D, slope_deg=SLOPE)
    assert math.isnan(empty.depth) and math.isnan(empty.froude)
    assert math.isnan(core.approach_from_series(t, n, vx, depth, math.nan, diameter=D,
                                                slope_deg=SLOPE).front_velocity)


def _case_json() -> dict:
    return {"id": "c", "parameters": {"particles": {"diameter": D}},
            "case": {"id": "c", "slope": SLOPE, "slit_width": 0.2, "slit_over_r": 4.0,
                     "closed": False, "replicate": 1},
            "derived": {"released_mass": 10.0, "grain_mass": 1.0, "timestep": 1e-4,
                        "gauge_x": 2.5, "contact": {"radius": D / 2},
                        "barrier": {"x": 2.0, "thickness": 0.0, "height": 0.5,
                                    "slits": [[0.2, 0.4]]}}}


def _tables(new_columns: bool) -> CaseTables:
    t = np.arange(1, 201) * 0.005
    fx = np.where(t > 0.5, 100.0, 0.0)
    fx[150] = 400.0  # a one-sample spike: raw peak 400, averaged peak 250
    s = {"step": np.arange(1, 201) * 50, "time": t, "fx": fx, "fy": 0 * t, "fz": 0 * t,
         "mx": 0 * t, "my": -2 * fx, "mz": 0 * t, "passed_mass": 0 * t}
    if new_columns:
        avg = fx.copy()
        avg[150] = 250.0
        s.update(fx_avg=avg, fy_avg=0 * t, fz_avg=0 * t, mx_avg=0 * t, my_avg=-2 * avg,
                 mz_avg=0 * t, ap_count=np.where(t > 0.3, 5.0, 0.0), ap_vx=0 * t + 3.0,
                 ap_depth=0 * t + 0.2)
    k = 10
    frames = FrameTable(step=np.arange(k) * 1000, time=np.arange(k) * 0.1,
                        retained_mass=np.full(k, 10.0), count=np.ones((k, 10), np.int64),
                        ke=np.zeros((k, 10)), ke_rot=np.zeros((k, 10)),
                        ap_depth=np.full(k, 0.3), ap_vx=np.full(k, 1.0),
                        front_vx=np.full(k, 1.5))
    return CaseTables(_case_json(), {"state": "done"}, "done", "quiescent",
                      series=pd.DataFrame(s), frames=frames)


def test_averaged_columns_give_new_metrics_and_old_series_give_nan():
    new = metrics_from_tables(_tables(True)).row
    assert new["F_max_N"] == 400.0 and new["F_max_N_avg"] == 250.0
    assert new["M_max_over"] == 800.0 and new["M_max_over_avg"] == 500.0
    assert new["approach_source"] == "series" and new["approach_depth"] == pytest.approx(0.2)
    assert new["front_velocity"] == pytest.approx(10 * D / (new["t0"] - 0.305))
    old = metrics_from_tables(_tables(False)).row
    assert old["F_max_N"] == 400.0 and math.isnan(old["F_max_N_avg"])
    assert math.isnan(old["M_max_over_avg"])
    assert old["approach_source"] == "frames" and old["approach_depth"] == 0.3
    assert old["front_velocity"] == 1.5
    assert old["arch_height_over_Hbar"] == 1.0  # every interval occupied at KE 0


def test_ke_threshold_is_applied_to_the_stored_sums():
    tb = _tables(False)
    tb.frames.ke[:, 3] = 1e-3  # interval 3 moving: arch stops at 0.3
    assert metrics_from_tables(tb).row["arch_height_over_Hbar"] == pytest.approx(0.3)
    loose = MetricsConfig(ke_threshold=1e-2)
    assert metrics_from_tables(tb, loose).row["arch_height_over_Hbar"] == 1.0
    tb.frames.ke_rot[:, 5] = 1e-3
    rot = MetricsConfig(ke_threshold=1e-2 * 0.05, ke_rotational=True)
    assert metrics_from_tables(tb, rot).row["arch_height_over_Hbar"] == pytest.approx(0.3)


def full_scale_tables(rows=20000, grains=7640, frames=201, seed=1) -> CaseTables:
    """A 100 s series every 5 ms (22 columns as the current deck prints them), 201 dump
    frames (0.5 s), 30 % of the grains passed, and a 7640-grain last frame. Forces: impact at
    2 s, 5 % white noise to 12 s, then at rest with a slow mean-reverting drift (step-to-step
    change 1e-4, as in a real smoke run at rest)."""
    rng = np.random.default_rng(seed)
    step = np.arange(1, rows + 1) * 88
    t = step * 5.7e-5
    s = {"step": step, "time": t}

    def force(scale):
        white = 1 + 0.05 * rng.standard_normal(rows)
        drift = np.zeros(rows)
        for i in range(1, rows):
            drift[i] = 0.995 * drift[i - 1] + 1e-4 * rng.standard_normal()
        return np.where(t > 2, scale * (0.6 * np.exp(-(t - 2) / 3) + 0.4)
                        * np.where(t < 12, white, 1 + drift), 0.0)
    for k, sc in zip(("fx", "fy", "fz", "mx", "my", "mz"), (5e4, 2e3, 3e4, 1e3, 2e4, 5e2),
                     strict=True):
        s[k], s[k + "_avg"] = force(sc), force(sc)
    cross = np.sort(rng.uniform(2, 10, int(grains * 0.3)))
    s["passed_count"] = np.searchsorted(cross, t).astype(float)
    s["passed_mass"] = s["passed_count"] * 1.3089969389957474
    s["ke"] = 1e4 * np.exp(-t / 2) * (1 + 0.05 * rng.standard_normal(rows))
    s["ke_ret"] = s["ke"] * 0.9
    s["natoms"] = np.full(rows, float(grains))
    app = t < 2.5
    s["ap_count"] = np.where(app, rng.integers(0, 300, rows), 0).astype(float)
    s["ap_vx"] = np.where(app, 3 + 0.1 * rng.standard_normal(rows), 0.0)
    s["ap_depth"] = np.where(app, 0.4 + 0.01 * rng.standard_normal(rows), 0.0)
    n = cross.size
    passed = pd.DataFrame({"id": rng.permutation(grains)[:n], "time": np.round(cross, 4),
                           "diameter": 0.1, "x": 1.9, "y": rng.uniform(0, 2, n),
                           "z": rng.uniform(0, 0.5, n), "vx": rng.normal(3, 1, n),
                           "vy": rng.normal(0, .1, n), "vz": rng.normal(0, .1, n)})
    ft = FrameTable(step=np.arange(frames) * 8755, time=np.arange(frames) * 0.5,
                    retained_mass=np.linspace(1e4, 7e3, frames),
                    count=rng.integers(0, 30, (frames, 10)),
                    ke=rng.exponential(1e-3, (frames, 10)),
                    ke_rot=rng.exponential(1e-4, (frames, 10)),
                    ap_depth=rng.uniform(0, .5, frames), ap_vx=rng.normal(3, 1, frames),
                    front_vx=rng.normal(3, 1, frames))
    cols = {"id": np.arange(1, grains + 1), "type": np.ones(grains, np.int64)}
    for k in ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        cols[k] = rng.standard_normal(grains)
    cols["radius"], cols["mass"] = np.full(grains, 0.05), np.full(grains, 1.3089969389957474)
    final = FinalFrame(int(step[-1]), float(t[-1]), np.zeros((3, 2)), cols)
    return CaseTables(_case_json(), {"state": "done"}, "done", "quiescent",
                      series=pd.DataFrame(s), passed=passed, frames=ft, final=final)


def test_full_scale_case_archives_below_one_megabyte(tmp_path, capsys):
    tb = full_scale_tables()
    path = tmp_path / "case.h5"
    write_case_file(path, tb, precision="compact", fingerprint={}, input_hash="h")
    size = path.stat().st_size
    with capsys.disabled():
        print(f"\nfull-scale synthetic case: {size / 1e6:.3f} MB")
    assert size < 1_000_000
    back = read_case_file(path, "case.h5")
    for c in ("step", "time", "passed_mass", "passed_count", "natoms", "ap_count"):
        np.testing.assert_array_equal(back.series[c], tb.series[c])  # stored exactly
    # compact: absolute error at most half a quantum, 2**-21 of the column's largest magnitude
    fx = tb.series["fx"].to_numpy(float)
    bound = 2.0 ** -21 * np.max(np.abs(fx))
    assert np.max(np.abs(back.series["fx"].to_numpy(float) - fx)) <= bound
    for k in FrameTable.NAMES:
        np.testing.assert_array_equal(getattr(back.frames, k), getattr(tb.frames, k))
    np.testing.assert_array_equal(back.final.columns["id"], tb.final.columns["id"])
    assert json.loads(json.dumps(back.case_json)) == tb.case_json
