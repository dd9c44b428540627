"""The defaults are the paper's Table 1, and the presets are what their descriptions say."""

from __future__ import annotations

import math

import pytest

from slitflow.prepare.packing import packing_fraction
from slitflow.study.load import load_study, resolve
from slitflow.study.sweep import expand


def test_defaults_reproduce_table_1():
    s = resolve(None)
    g, p, c, sw = s["geometry"], s["particles"], s["contact"], s["sweep"]
    assert (g["length"], g["width"], g["height"]) == (20.0, 2.10, 1.35)
    assert (g["block_length"], g["block_width"], g["block_height"]) == (4.60, 1.90, 1.00)
    assert g["block_front"] == 4.725 and g["barrier_x"] == 8.0 and g["lid"] is True
    assert (p["count"], p["diameter"], p["density"]) == (7640, 0.1, 2500.0)
    assert c["kn"] == 1e6 and math.isclose(c["kt_over_kn"], 2 / 7)
    assert c["restitution"] == 0.2 and c["friction"] == c["friction_wall"] == 0.577
    assert c["rolling_friction"] == 0.0678
    assert math.isclose(c["rolling_friction_wall"], 2 * c["rolling_friction"])
    assert sw["slopes"] == [10.0, 20.0, 30.0, 35.0, 40.0]
    assert min(sw["slit_over_r"]) == 2.0 and max(sw["slit_over_r"]) == 10.0
    assert c["limit_force"] is False


def test_paper_packing_fraction_is_the_papers_mass_in_the_papers_block():
    assert packing_fraction(resolve(None)) == pytest.approx(7640 * math.pi * 0.1**3 / 6 / 8.74)


def test_paper_preset_has_closed_reference_per_slope():
    cases = expand(load_study(preset="paper"))
    closed = [c for c in cases if c["case"]["closed"]]
    assert len(cases) == 5 * 10 and len(closed) == 5
    assert {c["case"]["id"] for c in closed} == {f"theta{t}_closed" for t in (10, 20, 30, 35, 40)}


def test_demo_preset_is_small():
    s = load_study(preset="demo")
    cases = expand(s)
    assert 900 <= s["particles"]["count"] <= 1100
    assert 1 <= len(s["sweep"]["slopes"]) <= 2
    assert len(s["sweep"]["slit_over_r"]) == 3
    assert len(cases) == len(s["sweep"]["slopes"]) * 4


def test_study_file_overrides_a_preset():
    s = resolve('preset = "demo"\n[sweep]\nslopes = [35.0]\n')
    assert s["sweep"]["slopes"] == [35.0]
    assert s["particles"]["count"] == load_study(preset="demo")["particles"]["count"]


def test_slit_width_in_metres_replaces_the_default_s_over_r():
    s = resolve("[sweep]\nslit_width = [0.25, 0.3]\nslopes = [30.0]\n")
    ids = [c["case"]["id"] for c in expand(s)]
    assert ids == ["theta30_closed", "theta30_S0.25m", "theta30_S0.3m"]


def test_sweep_product_with_rolling_models_and_replicates():
    s = resolve('[sweep]\nslopes = [30.0, 40.0]\nslit_over_r = [4.0, 6.0]\n'
                'rolling = ["cdt", "epsd"]\nreplicates = 3\n')
    cases = expand(s)
    assert len(cases) == 2 * 2 * (2 + 1) * 3
    ids = {c["case"]["id"] for c in cases}
    assert len(ids) == len(cases)
    assert "theta30_Sr4_epsd_rep3" in ids and "theta40_closed_cdt_rep1" in ids
    seeds = {c["case"]["seed"] for c in cases if c["case"]["id"].startswith("theta30_Sr4_cdt")}
    assert seeds == {12345, 12346, 12347}


def test_closed_reference_can_be_switched_off():
    s = resolve("[sweep]\nslopes = [30.0]\nslit_over_r = [4.0]\nclosed_reference = false\n")
    assert [c["case"]["id"] for c in expand(s)] == ["theta30_Sr4"]
