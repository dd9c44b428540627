"""A steady inflow seen by its free-field companion: while the stream passes the barrier's
position, the gauge there reads a steady depth, and its depth, velocity and solid fraction
carry the inflow's discharge (continuity: rho_s phi v h W = Q in a steady stream)."""

from __future__ import annotations

import json

import pytest

from slitflow.io.series import read_series
from tests.conftest import prepared_study, slitflow_cli

#: 0.05 m grains (about 1500) so that the 0.2 m gauge window holds some fifty at a time; the
#: inlet's solid fraction Q / (rho_s v h W) = 0.21, below the 0.3 random insertion reaches
#: (docs/inflow.md), so the stream carries the discharge asked for.
STEADY = """preset = "smoke"
[study]
name = "steady"
[geometry]
length = 4.0
barrier_x = 2.6
[barrier]
kind = "none"
[particles]
diameter = 0.05
count = 1200
[release]
mode = "inflow"
depth = 0.15
inlet_x = 0.6
velocity = 2.5
discharge = 120.0
duration = 2.0
[run]
end_time = 2.6
delete_distance = 0.3
"""


@pytest.fixture(scope="module")
def steady(has_liggghts, tmp_path_factory):
    study = prepared_study(tmp_path_factory.mktemp("steady"), "steady", STEADY)
    res = slitflow_cli("run", str(study), timeout=900)
    assert res.returncode == 0, res.stderr
    return study / "theta40_free"


def test_the_companion_gauge_reads_a_steady_stream_that_carries_the_discharge(steady):
    cj = json.loads((steady / "case.json").read_text())
    ff, inflow = cj["derived"]["free_field"], cj["derived"]["inflow"]
    s = read_series(steady / "post" / "series.txt")
    arrival = float(s.loc[s["ff_count"] > 0, "time"].min())
    end = float(inflow["end_time"])
    plateau = s[(s["time"] > arrival + 0.4) & (s["time"] < end)]
    assert len(plateau) > 100, (arrival, end)
    half = len(plateau) // 2
    first, second = plateau.iloc[:half], plateau.iloc[half:]
    depth = plateau["ff_depth"].mean()
    assert 0.1 < depth < 0.3  # about the inlet's 0.15 m, thinner or thicker as it speeds up
    assert second["ff_depth"].mean() == pytest.approx(first["ff_depth"].mean(), rel=0.1)
    flux = 2500.0 * plateau["ff_phi"] * plateau["ff_vx"] * plateau["ff_depth"] * ff["width"]
    assert flux.mean() == pytest.approx(inflow["discharge"], rel=0.1)
