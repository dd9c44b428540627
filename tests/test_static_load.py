"""The sliding-block balance of the retained mass and the lid flag (slitflow.metrics.static_load),
against numbers worked by hand."""

from __future__ import annotations

import math

import pytest

from slitflow.metrics import design, static_load
from tests.test_design import _tables

G = 9.81


def test_sliding_block_at_45_degrees_by_hand():
    # m = 100 kg at 45 deg, mu_b = 0.5: W = 981 N, sin = cos = 1/sqrt(2)
    # W sin = 693.67 N, W (sin - 0.5 cos) = W / (2 sqrt 2) = 346.83 N
    s = static_load.sliding_block(500.0, 100.0, 45.0, 0.5)
    assert s.W_downslope_N == pytest.approx(981.0 / math.sqrt(2))
    assert s.W_basal_limit_N == pytest.approx(981.0 / (2 * math.sqrt(2)))
    assert s.F_st_over_W_downslope == pytest.approx(500.0 * math.sqrt(2) / 981.0)
    assert s.F_st_over_W_basal_limit == pytest.approx(1000.0 * math.sqrt(2) / 981.0)
    assert s.mu_b == 0.5


def test_without_friction_the_limit_is_the_downslope_weight():
    # 30 deg, no friction: W sin 30 = W / 2 for both
    s = static_load.sliding_block(981.0, 200.0, 30.0, 0.0)
    assert s.W_downslope_N == pytest.approx(981.0) == s.W_basal_limit_N
    assert s.F_st_over_W_downslope == pytest.approx(1.0)


def test_below_the_friction_angle_the_bed_holds_the_block():
    # tan(theta) <= mu_b: the limit is <= 0, and F_st over it is not a ratio
    s = static_load.sliding_block(100.0, 100.0, 20.0, math.tan(math.radians(25.0)))
    assert s.W_basal_limit_N < 0 and math.isnan(s.F_st_over_W_basal_limit)
    assert s.W_downslope_N == pytest.approx(981.0 * math.sin(math.radians(20.0)))
    assert math.isnan(static_load.sliding_block(1.0, math.nan, 40.0, 0.5).W_downslope_N)


def test_deposit_at_lid_within_one_grain_of_the_top():
    # barrier 1.35 m, D = 0.1 m: from 1.25 m on; a rough bed 0.05 m high lowers the room
    assert static_load.deposit_at_lid(1.25, 1.35, 0.0, 0.1) is True
    assert static_load.deposit_at_lid(1.24, 1.35, 0.0, 0.1) is False
    assert static_load.deposit_at_lid(1.20, 1.35, 0.05, 0.1) is True
    assert static_load.deposit_at_lid(math.nan, 1.35, 0.0, 0.1) is None
    assert static_load.deposit_at_lid(1.3, math.nan, 0.0, 0.1) is None


def test_design_numbers_carry_the_static_load_of_the_case():
    t = _tables(None)   # 30 deg, deposit height 0.3 m (tests/test_design.py)
    t.case_json["parameters"]["contact"] = {"friction_wall": 0.2}
    t.case_json["derived"]["barrier"]["height"] = 0.35
    # 1000 kg retained at 30 deg: W sin = 4905 N, W (sin - 0.2 cos) = 9810 (0.5 - 0.17321)
    row = {"t0": 0.25, "t_lag": 0.1, "F_max_N": 1.0, "F_st_N": 2452.5, "retained_mass": 1000.0}
    dn = design.design_numbers(t, row)
    c = dn.columns()
    assert c["W_downslope_N"] == pytest.approx(4905.0)
    assert c["W_basal_limit_N"] == pytest.approx(9810.0 * (0.5 - 0.2 * math.cos(math.pi / 6)))
    assert c["F_st_over_W_downslope"] == pytest.approx(0.5) and c["mu_b"] == 0.2
    assert c["deposit_at_lid"] is True          # 0.3 m >= 0.35 - 0.1
    t.case_json["derived"]["barrier"]["height"] = 1.35
    assert design.design_numbers(t, row).columns()["deposit_at_lid"] is False
    assert list(c) == design.COLUMNS
    assert set(static_load.COLUMNS) <= set(design.COLUMNS)
