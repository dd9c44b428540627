"""Start order of a study's cases: longest expected wall time first, measured or modelled."""

from __future__ import annotations

import json
import shutil

import h5py
import pytest

from slitflow.runner.cost import (
    Measured,
    case_minutes,
    longest_first,
    makespan,
    measured_minutes,
    model_minutes,
    relative_work,
    with_work,
)
from slitflow.runner.lock import LOCK
from tests.conftest import prepared_study, slitflow_cli


def _case(cid, slope, sr, closed=False):
    return {"id": cid, "slope": slope, "slit_over_r": sr, "closed": closed}


def test_longest_first_beats_study_order_on_two_lanes():
    # one long case last in study order: the last hour is one case on one core
    minutes = [10, 10, 10, 10, 40]
    assert makespan(minutes, 2) == 60
    assert makespan(sorted(minutes, reverse=True), 2) == 40
    # Graham's bound for list scheduling in LPT order: <= (4/3 - 1/(3m)) of the optimum
    assert makespan(sorted([3, 3, 2, 2, 2], reverse=True), 2) <= (4 / 3 - 1 / 6) * 6 + 1e-9


def test_measured_time_wins_then_neighbours_then_the_model():
    m = Measured({"theta30_Sr6": 40.0, "theta20_Sr9": 31.0},
                 {"theta30_Sr6": (30.0, 6.0, False), "theta20_Sr9": (20.0, 9.0, False)})
    assert case_minutes(_case("theta30_Sr6", 30, 6), m) == 40.0
    # an unmeasured S/r next to a measured one of the same slope takes its neighbour's time
    assert case_minutes(_case("theta20_Sr10", 20, 10), m) == 31.0
    # a replicate id of a measured cell: same slope and S/r
    assert case_minutes(_case("theta30_Sr6_rep4", 30, 6), m) == 40.0
    # nothing measured near: the regime model (closed jams early; S/r 5-9 runs long)
    far = _case("theta40_closed", 40, 0, closed=True)
    assert case_minutes(far, m) == model_minutes(40, 0, True)
    assert model_minutes(20, 7, False) > model_minutes(40, 7, False) > model_minutes(40, 3, False)
    order = longest_first([far, _case("theta20_Sr10", 20, 10), _case("theta30_Sr6", 30, 6)], m)
    assert [c["id"] for c in order] == ["theta30_Sr6", "theta20_Sr10", "theta40_closed"]


def test_a_cell_measured_in_another_archive_prices_its_replicates_scaled_by_work():
    here = Measured({"theta40_Sr4": 5.0}, {"theta40_Sr4": (40.0, 4.0, False)})
    there = Measured({"theta40_Sr6": 60.0, "theta40_Sr6_rep1": 75.0, "theta40_Sr5": 20.0},
                     {"theta40_Sr6": (40.0, 6.0, False), "theta40_Sr6_rep1": (40.0, 6.0, False),
                      "theta40_Sr5": (40.0, 5.0, False)},
                     {"theta40_Sr6": 1.0, "theta40_Sr6_rep1": 1.0, "theta40_Sr5": 1.0})
    graded = Measured({"theta40_Sr6": 300.0}, {"theta40_Sr6": (40.0, 6.0, False)},
                      {"theta40_Sr6": 4.0})
    alone = case_minutes(_case("theta40_Sr6_rep2", 40, 6), here)
    m = here.with_cells_of({"reps": there, "graded": graded})
    # the same cell elsewhere, not the S/r 5 neighbour and not the regime model; the graded
    # run (4 times the work) costs 75 min for a Table-1 block, so the longest is still 75
    assert alone == model_minutes(40, 6, False)
    assert case_minutes(_case("theta40_Sr6_rep2", 40, 6), m) == pytest.approx(75.0)
    # a graded case of that cell: the monodisperse times times its work
    assert case_minutes(dict(_case("g", 40, 6), work=4.0), m) == pytest.approx(300.0)
    # another archive's ids never stand for this archive's case of the same id
    assert case_minutes(_case("theta40_Sr5", 40, 5), m) == pytest.approx(20.0)
    assert "theta40_Sr5" not in m and "reps/theta40_Sr5" in m
    assert case_minutes(_case("theta40_Sr4", 40, 4), m) == 5.0


@pytest.mark.liggghts
def test_dry_run_lists_the_cases_longest_first_and_runs_nothing(has_liggghts, tmp_path):
    study = prepared_study(tmp_path / "a", "smoke")
    res = slitflow_cli("run", str(study), "--jobs", "2", "--plain", "--case", "theta40_Sr4")
    assert res.returncode == 0, res.stderr
    arch = tmp_path / "arch"
    assert slitflow_cli("archive", str(study), "--out", str(arch)).returncode == 0
    # pretend the archived case took an hour, and put its hash out of date
    with h5py.File(arch / "cases" / "theta40_Sr4.h5", "r+") as f:
        st = json.loads(f.attrs["status_json"])
        f.attrs["status_json"] = json.dumps(dict(st, wall_time_s=3600.0))
        f.attrs["input_hash"] = "0" * 64
    assert measured_minutes(arch)["theta40_Sr4"] == pytest.approx(60.0)

    fresh = prepared_study(tmp_path / "b", "smoke")
    def files():  # the study lock is the runner's, not output
        return sorted(p.relative_to(fresh) for p in fresh.rglob("*") if p.name != LOCK)
    before = files()
    res = slitflow_cli("run", str(fresh), "--archive", str(arch), "--dry-run")
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stdout.splitlines() if "would run" in ln]
    assert lines[0].startswith("would run theta40_Sr4 (~60.0 min, measured)"), res.stdout
    assert "theta40_closed" in lines[1]
    assert "2 to run, 0 skipped" in res.stdout
    assert files() == before
    res = slitflow_cli("run", str(fresh), "--archive", str(arch), "--dry-run", "--order",
                       "study")
    ids = [ln.split()[2] for ln in res.stdout.splitlines() if "would run" in ln]
    assert ids == ["theta40_closed", "theta40_Sr4"]
    shutil.rmtree(fresh)


def test_a_graded_case_costs_its_grains_times_its_steps(tmp_path):
    from slitflow.runner.cost import REFERENCE_GRAINS, REFERENCE_TIMESTEP

    table1 = {"parameters": {"particles": {"count": REFERENCE_GRAINS}},
              "derived": {"timestep": REFERENCE_TIMESTEP}}
    graded = {"parameters": {"particles": {"count": REFERENCE_GRAINS}},
              "derived": {"timestep": REFERENCE_TIMESTEP / 2,
                          "grading": {"count": 2 * REFERENCE_GRAINS}}}
    assert relative_work(table1) == pytest.approx(1.0)
    assert relative_work(graded) == pytest.approx(4.0)
    assert relative_work({}) == 1.0
    (tmp_path / "g").mkdir()
    (tmp_path / "g" / "case.json").write_text(json.dumps(graded))
    cases = with_work([_case("g", 40, 6), _case("absent", 40, 6)], tmp_path)
    assert cases[0]["work"] == pytest.approx(4.0) and "work" not in cases[1]
    assert case_minutes(cases[0]) == pytest.approx(4.0 * case_minutes(cases[1]))
