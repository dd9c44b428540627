"""Known-answer tests of the per-case design numbers (docs/design.md): the design flow at the
approach gauge (peak momentum flux before F_max), deposit height, alpha, kappa and the energy through the slit, on synthetic cases built by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from slitflow.metrics import design
from slitflow.metrics.tables import CaseTables, FinalFrame


def _surge():
    """A dilute front, then a dense body, then (after F_max) a faster, denser row.

    V = 1e-3 m^3, gauge L_g = 0.5 m, w = 2 m, rho_s = 2000: M = rho_s n V / L_g vx^2 = 4 n vx^2
    and phi = n V / (L_g w h) = n 1e-3 / h. Per row: t, n, vx, h, M, phi
      0.05    5  100  0.0   (zero depth: skipped)
      0.10   20    6  0.2   2880   0.10   dilute front
      0.20   40    5  0.2   4000   0.20
      0.30  120    4  0.4   7680   0.30   dense body: the peak flux
      0.40  150    3  0.5   5400   0.30
      0.50  200    2  0.5   3200   0.40   = t0 + t_lag, the time of F_max
      0.60  900    5  0.6  90000          after F_max: outside the window
    """
    t = [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    n = [0, 5, 20, 40, 120, 150, 200, 900]
    vx = [0.0, 100.0, 6.0, 5.0, 4.0, 3.0, 2.0, 5.0]
    h = [0.0, 0.0, 0.2, 0.2, 0.4, 0.5, 0.5, 0.6]
    return t, n, vx, h


_GAUGE = {"density": 2000.0, "grain_volume": 1e-3, "gauge_length": 0.5, "width": 2.0}


def test_design_flow_is_the_row_of_peak_momentum_flux_before_the_peak_load():
    t, n, vx, h = _surge()
    f = design.design_flow(t, n, vx, h, 0.15, 0.35, slope_deg=60.0, **_GAUGE)
    assert f.flag is None
    assert f.time == pytest.approx(0.3)
    assert (f.velocity, f.depth) == pytest.approx((4.0, 0.4))
    assert f.phi == pytest.approx(0.3)          # the body's, not the front's 0.1
    assert f.flux == pytest.approx(7680.0)
    assert f.froude == pytest.approx(4.0 / math.sqrt(9.81 * 0.4 * 0.5))
    # M* is rho_b v*^2 h* w, so alpha = F_max / M*: F_max = 2.5 M* gives alpha 2.5
    rho_b = f.phi * 2000.0
    assert rho_b * 16.0 * 0.4 * 2.0 == pytest.approx(f.flux)
    assert design.hydrodynamic_coefficient(2.5 * 7680.0, rho_b, f.velocity, f.depth,
                                           2.0) == pytest.approx(2.5)


def test_design_flow_window_limits():
    t, n, vx, h = _surge()
    # the row at t0 + t_lag = 0.5 is inside the window; the larger flux at 0.6 is not ...
    f = design.design_flow(t, n, vx, h, 0.15, 0.35, slope_deg=0.0, **_GAUGE)
    assert f.time == pytest.approx(0.3)
    # ... until F_max comes later
    late = design.design_flow(t, n, vx, h, 0.15, 0.45, slope_deg=0.0, **_GAUGE)
    assert late.time == pytest.approx(0.6) and late.flux == pytest.approx(90000.0)
    # a window that ends before the 0.3 s row leaves the front only
    early = design.design_flow(t, n, vx, h, 0.15, 0.1, slope_deg=0.0, **_GAUGE)
    assert early.time == pytest.approx(0.2) and early.phi == pytest.approx(0.2)
    # grains thrown back upstream (vx < 0) are not an approaching flow, however large vx^2
    back = design.design_flow(t, n, [v if i != 5 else -30.0 for i, v in enumerate(vx)], h,
                              0.15, 0.35, slope_deg=0.0, **_GAUGE)
    assert back.time == pytest.approx(0.3)
    # no qualifying row: no grain at the gauge, F_max before the first (non-empty) row, or no
    # t_lag -> NaN and a flag
    for args in ((t, [0] * len(t), vx, h, 0.15, 0.35), (t, n, vx, h, 0.0, 0.07),
                 (t, n, vx, h, 0.15, math.nan)):
        e = design.design_flow(*args, slope_deg=0.0, **_GAUGE)
        assert math.isnan(e.phi) and math.isnan(e.velocity) and math.isnan(e.froude)
        assert math.isnan(e.time) and "no approach flow" in e.flag


def _deposit(barrier_x=5.0, width=1.0, d=0.1):
    """Columns 0-4 four grains high (top 0.4 m), 5-9 two high (top 0.2 m), three grains deep in
    x inside the 3 D band; plus grains the estimator must ignore."""
    xs, ys, zs = [], [], []
    for k in range(10):
        layers = 4 if k < 5 else 2
        for i in range(3):
            for j in range(layers):
                xs.append(barrier_x - 0.05 - d * i)
                ys.append(0.05 + d * k)
                zs.append(0.05 + d * j)
    xs += [barrier_x - 2.0, barrier_x + 0.3]   # far upstream and downstream of the face, high
    ys += [0.5, 0.5]
    zs += [1.0, 1.0]
    return (np.array(xs), np.array(ys), np.array(zs), np.full(len(xs), 0.05))


def test_deposit_height_is_the_mean_column_top_and_phi_fills_the_band():
    x, y, z, r = _deposit()
    h_d, phi_d = design.deposit_height(x, y, z, r, barrier_x=5.0, width=1.0, diameter=0.1)
    assert h_d == pytest.approx(0.3)  # (5 x 0.4 + 5 x 0.2) / 10
    n_band = 3 * (5 * 4 + 5 * 2)
    grain = 4 / 3 * math.pi * 0.05 ** 3
    assert phi_d == pytest.approx(n_band * grain / (0.3 * 1.0 * 0.3))
    # an empty band: no deposit, and no division by zero
    h0, p0 = design.deposit_height(x[-2:], y[-2:], z[-2:], r[-2:], barrier_x=5.0, width=1.0,
                                   diameter=0.1)
    assert h0 == 0.0 and math.isnan(p0)


def test_impact_coefficients_against_their_formulas():
    # rho_b 1250, v 4, h 0.3, w 1: reference 6000 N
    assert design.hydrodynamic_coefficient(12000.0, 1250.0, 4.0, 0.3, 1.0) == pytest.approx(2.0)
    # 0.5 rho_b g cos(60) h_d^2 w = 0.5 1000 9.81 0.5 0.16 2 = 784.8 N
    assert design.hydrostatic_coefficient(784.8, 1000.0, 60.0, 0.4, 2.0) == pytest.approx(1.0)
    assert math.isnan(design.hydrodynamic_coefficient(1.0, math.nan, 4.0, 0.3, 1.0))
    assert math.isnan(design.hydrostatic_coefficient(1.0, 1000.0, 30.0, 0.0, 1.0))


def _tables(passed: pd.DataFrame | None) -> CaseTables:
    cj = {"case": {"id": "x", "slope": 30.0},
          "parameters": {"particles": {"density": 2500.0, "diameter": 0.1, "count": 1000},
                         "geometry": {"width": 1.0}},
          "derived": {"barrier": {"x": 5.0}, "released_mass": 1309.0, "grain_mass": 1.309}}
    v = math.pi * 0.1 ** 3 / 6
    # gauge 0.4 m x 1 m, h = 0.2 m: n = phi 0.08 / V gives phi 0.5; the peak momentum flux
    # (n vx^2: 16 n, 9 n, 3 n) is the 0.1 s row
    n = 0.5 * 0.4 * 1.0 * 0.2 / v
    series = pd.DataFrame({"time": [0.0, 0.1, 0.2, 0.3], "ap_count": [0.0, n, n, 3 * n],
                           "ap_vx": [0.0, 4.0, 3.0, 1.0],
                           "ap_depth": [0.0, 0.2, 0.2, 0.6], "ke": [0.0, 50.0, 100.0, 10.0]})
    x, y, z, r = _deposit()
    final = FinalFrame(10, 1.0, np.zeros(6), {"x": x, "y": y, "z": z, "radius": r,
                                             "type": np.ones(len(x), int)})
    return CaseTables(cj, None, "done", "quiescent", series=series, passed=passed, final=final)


def test_design_numbers_of_a_synthetic_case():
    passed = pd.DataFrame({"diameter": [0.1] * 3, "vx": [3.0, 0.0, 1.0], "vy": [0.0, 4.0, 2.0],
                           "vz": [0.0, 0.0, 2.0]})
    row = {"t0": 0.25, "t_lag": 0.1, "F_max_N": 2 * 1250.0 * 16 * 0.2 * 1.0,
           "F_st_N": 3 * 0.5 * 1250.0 * 9.81 * math.cos(math.radians(30)) * 0.09 * 1.0}
    dn = design.design_numbers(_tables(passed), row)
    assert dn.phi_approach == pytest.approx(0.5) and dn.rho_bulk == pytest.approx(1250.0)
    assert (dn.design_time, dn.design_velocity, dn.design_depth) == pytest.approx((0.1, 4, 0.2))
    assert dn.design_froude == pytest.approx(
        4.0 / math.sqrt(9.81 * 0.2 * math.cos(math.radians(30))))
    assert dn.deposit_height == pytest.approx(0.3)
    assert dn.alpha == pytest.approx(2.0) and dn.kappa == pytest.approx(3.0)
    assert dn.kappa_deposit == pytest.approx(3.0 * 0.5 / dn.phi_deposit)
    m = 2500.0 * math.pi * 0.1 ** 3 / 6
    assert dn.E_pass_J == pytest.approx(0.5 * m * (9 + 16 + 9))
    assert dn.E_app_J == pytest.approx(0.5 * 3 * m * 16)
    assert dn.E_pass_over_E_app == pytest.approx(34 / 48)
    assert dn.KE_peak_J == 100.0 and dn.E_pass_over_KE_peak == pytest.approx(17 * m / 100)
    assert dn.flags == []
    assert set(dn.columns()) == set(design.COLUMNS)


def test_no_approach_flow_no_deposit_no_passed_grains():
    t = _tables(None)
    t.final.columns["x"] = t.final.columns["x"] - 10.0   # the deposit moved out of the band
    row = {"t0": 0.05, "t_lag": 0.0, "F_max_N": 1.0, "F_st_N": 1.0}
    dn = design.design_numbers(t, row)
    assert math.isnan(dn.phi_approach) and math.isnan(dn.alpha) and math.isnan(dn.kappa)
    assert math.isnan(dn.design_froude)
    assert dn.deposit_height == 0.0
    assert dn.E_pass_J == 0.0 and dn.E_pass_over_KE_peak == 0.0
    assert math.isnan(dn.E_pass_over_E_app)   # no mass passed: no reference energy
    assert any("no approach flow" in f for f in dn.flags)
    assert any("no deposit" in f for f in dn.flags)


def test_graded_grains_use_the_mean_grain_volume_and_say_so():
    t = _tables(None)
    t.final.columns["radius"] = np.linspace(0.04, 0.06, len(t.final.columns["x"]))
    v, note = design.mean_grain_volume(t.case_json, t.final.columns["radius"])
    assert v == pytest.approx(1309.0 / (2500.0 * 1000)) and "graded" in note
    v1, note1 = design.mean_grain_volume(t.case_json, np.full(5, 0.05))
    assert v1 == pytest.approx(math.pi * 0.1 ** 3 / 6) and note1 is None


def test_deposit_height_is_measured_from_the_floor():
    x, y, z, r = _deposit()
    h_d, phi_d = design.deposit_height(x, y, z, r, barrier_x=5.0, width=1.0, diameter=0.1)
    h_l, phi_l = design.deposit_height(x, y, z + 0.1, r, barrier_x=5.0, width=1.0,
                                       diameter=0.1, floor=0.1)
    assert (h_l, phi_l) == pytest.approx((h_d, phi_d))
    h_z, _ = design.deposit_height(x, y, z + 0.1, r, barrier_x=5.0, width=1.0, diameter=0.1)
    assert h_z == pytest.approx(h_d + 0.1)   # from z = 0 the lifted deposit reads 1 D higher


def test_every_size_class_counts_in_the_deposit_and_a_rough_bed_is_the_datum():
    t = _tables(None)
    row = {"t0": 0.25, "t_lag": 0.1, "F_max_N": 1.0, "F_st_N": 1.0}
    base = design.design_numbers(t, row)
    c = t.final.columns
    n = len(c["x"])
    # two size classes (types 1, 2), the walls' type 3 for the fixed bed grains
    t.case_json["derived"]["grading"] = {"classes": [{}, {}], "curve": {"d50": 0.1},
                                         "d_max": 0.1}
    types = np.where(np.arange(n) % 2 == 0, 1, 2)
    lift = 0.1
    bed = {"x": np.full(4, 4.95), "y": np.array([0.05, 0.35, 0.65, 0.95]),
           "z": np.full(4, 0.05), "radius": np.full(4, 0.05), "type": np.full(4, 3)}
    for k in ("x", "y", "radius"):
        c[k] = np.concatenate([c[k], bed[k]])
    c["z"] = np.concatenate([c["z"] + lift, bed["z"]])
    c["type"] = np.concatenate([types, bed["type"]])
    t.case_json["derived"]["bed"] = {"lift": lift}
    occupied = t.series["ap_count"] > 0   # the gauge's max z + r now counts from z = 0
    t.series.loc[occupied, "ap_depth"] += lift
    graded = design.design_numbers(t, row)
    assert graded.deposit_height == pytest.approx(base.deposit_height)
    assert graded.phi_deposit == pytest.approx(base.phi_deposit)
    assert graded.design_depth == pytest.approx(base.design_depth)
    assert graded.design_froude == pytest.approx(base.design_froude)
