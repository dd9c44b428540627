"""The numbers docs/design.md takes from the case files (slitflow/writeup/tables/design_numbers),
checked against the committed archives by a second route."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from slitflow.writeup.sources import Archives, SourceError
from slitflow.writeup.tables import design_numbers as dn

ROOT = Path(__file__).resolve().parent.parent
A = Archives(ROOT / "docs" / "reproduction")
V, LG, W = math.pi * 0.1 ** 3 / 6, 0.4, 2.1   # Table 1: D = 0.1 m, gauge 4 D, width 2.1 m


def test_the_decoded_series_give_the_design_flow_of_metrics_csv():
    # a second route to phi*: the grains in the gauge at t* over the gauge's volume at h*
    for case in ("theta40_closed", "theta30_Sr5", "theta20_Sr8"):
        r = A.paper.metrics[case]
        n = dn.gauge_count(A, case)
        assert n > 50
        assert n * V / (LG * W * r["design_depth"]) == pytest.approx(r["phi_approach"], rel=1e-6)
        s, cj = dn._case(str(A.paper.path), case)
        assert np.all(np.diff(s["time"]) > 0) and cj["id"] == case


def test_the_front_flow_is_the_earlier_definition_by_hand():
    case = "theta40_closed"
    r = A.paper.metrics[case]
    s, _ = dn._case(str(A.paper.path), case)
    rows = (s["ap_count"] >= 1) & (s["time"] < r["t0"]) & (s["ap_depth"] > 0)
    phi = np.mean(s["ap_count"][rows] / s["ap_depth"][rows]) * V / (LG * W)
    alpha = r["F_max_N"] / (phi * 2500.0 * r["approach_velocity"] ** 2 * r["approach_depth"] * W)
    assert dn.front_flow(A, case) == pytest.approx((phi, alpha))
    assert 0.02 < phi < r["phi_approach"] / 2   # a dilute front before the dense body
    cols = dn.front_columns(A, slopes=(40.0,))
    assert len(cols["phi_front"]) == len(A.paper.metrics.where(slope=40.0))
    assert cols["phi_ratio"].min > 1


def test_wall_minutes_are_the_case_files_status():
    rows = A.design.design.where(level="case", source="paper", case="theta30_Sr7")
    with h5py.File(A.paper.path / "cases" / "theta30_Sr7.h5", "r") as f:
        wall = json.loads(f.attrs["status_json"])["wall_time_s"]
    assert dn.wall_minutes(A, rows).values[0] == pytest.approx(wall / 60)


def test_static_load_table_and_lid_listing_follow_design_csv():
    d = A.paper.design.where(level="case")
    table = dn.static_load(A)
    assert table.count("\n") == 1 + len(set(d.slope))
    lid = d.where(deposit_at_lid=True)
    # the flag is h_d within one grain (0.1 m) of the 1.35 m barrier
    assert all(r["deposit_height"] >= 1.25 for r in lid)
    assert all(r["deposit_height"] < 1.25 for r in d.exclude(deposit_at_lid=True))
    listing = dn.lid_listing(lid)
    assert listing.count("closed") == len(lid.where(closed=True))
    assert "limit ≤ 0" in table.splitlines()[2]   # 10 deg: below the friction angle


def test_small_helpers():
    assert dn.friction_angle(math.tan(math.radians(30.0))) == pytest.approx(30.0)
    m = A.paper.metrics.where(slope=40.0)
    lead = dn.difference(m, "design_time", "t0")
    assert np.allclose(lead.values, m.design_time.values - m.t0.values)
    assert dn.coefficients(A).count("\n") == 1 + 5
    with pytest.raises(SourceError, match="no such case file"):
        dn._case(str(A.paper.path), "theta99_Sr1")
