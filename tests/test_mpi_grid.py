"""The MPI processor grid (``run.processor_grid = "auto"``): the choice from the grains' regions,
its record in case.json and status.json, and a real 2-rank LIGGGHTS run on the chosen grid
beside 1-rank runs of the same case and of its seed replicates."""

from __future__ import annotations

import json
import shutil
import statistics
from pathlib import Path

import numpy as np
import pytest

from slitflow.mpi_grid import GridError, GridModel, choose, grid_cost, model_for, record
from slitflow.study.load import resolve
from slitflow.study.typed import Study
from tests.conftest import prepared_study, slitflow_cli

#: A long flow that fills its channel: a 2 m block in a 3.2 m x 0.4 m channel; jitter so that
#: the replicates' seeds give different packings; a coarse timestep (15 steps per contact) and
#: 0.8 s keep a 2-rank run seconds long while 12 grains pass the slit.
LONG = """preset = "smoke"
[study]
name = "longflow"
[geometry]
length = 3.2
width = 0.4
height = 0.5
block_length = 2.0
block_width = 0.3
block_height = 0.3
block_front = 2.1
barrier_x = 2.4
gauge_offset = 0.3
[particles]
count = 150
jitter = 0.05
[sweep]
slopes = [40.0]
slit_over_r = [4.0]
replicates = 4
[run]
processor_grid = "auto"
end_time = 0.8
timestep_factor = 15.0
halt_time = 0.0
"""
CASE = "theta40_Sr4_rep1"
REPLICATES = [f"theta40_Sr4_rep{k}" for k in (1, 2, 3, 4)]


def _paper_model() -> GridModel:
    g = Study.from_dict(resolve('preset = "paper"\n')).geometry
    y0 = 0.5 * (g.width - g.block_width)
    block = (g.block_front - g.block_length, g.block_front, y0, y0 + g.block_width,
             0.0, g.block_height)
    return model_for(g.length, g.width, g.height, block, g.barrier_x + g.gauge_offset + 1.0,
                     0.1 * 1.2)


def test_a_long_flow_is_cut_along_the_channel():
    m = model_for(3.2, 0.4, 0.5, (0.1, 2.1, 0.05, 0.35, 0.0, 0.3), 3.2, 0.12)
    assert choose(m, 2).dims == (2, 1, 1)
    assert choose(m, 4).dims == (4, 1, 1)
    assert choose(m, 1).dims == (1, 1, 1) and choose(m, 1).cost == pytest.approx(1.0)


def test_the_cost_is_the_busiest_ranks_share_owned_and_ghost():
    # one region [0, 2] x [0, 1] in a 4 x 1 box: a cut at x = 2 leaves it to rank 0 plus
    # nothing, so the 2 x 1 grid costs 1 (no gain); across the width each half holds 1/2 of
    # the region and c / 1 more as ghosts
    c = 0.1
    m = GridModel((0.0, 4.0, 0.0, 1.0, 0.0, 1.0), c, {"r": (0.0, 2.0, 0.0, 1.0, 0.0, 1.0)})
    assert grid_cost(m, 2, 1) == pytest.approx(1.0)
    assert grid_cost(m, 1, 2) == pytest.approx(0.5 + c)
    assert choose(m, 2).dims == (1, 2, 1)
    # a region filling the box: two slabs along x hold (2 + c) / 4 each
    full = GridModel(m.box, c, {"r": m.box})
    assert grid_cost(full, 2, 1) == pytest.approx((2.0 + c) / 4.0)


def test_the_paper_geometry_keeps_the_width_cut_at_two_ranks():
    # its grains stay in x < 9.5 m of a 20 m box: an even cut along x at 10 m gives them all
    # to one rank, and LIGGGHTS 3.8 cannot move the cut
    m = _paper_model()
    assert grid_cost(m, 2, 1) == pytest.approx(1.0)
    assert choose(m, 2).dims == (1, 2, 1)
    assert choose(m, 32).px > 1  # 32 slabs of 6.6 cm would be thinner than the cutoff


def test_no_grid_thinner_than_the_cutoff():
    m = model_for(1.0, 0.3, 0.3, (0.0, 1.0, 0.0, 0.3, 0.0, 0.3), 1.0, 0.12)
    assert choose(m, 4).dims == (4, 1, 1)  # slabs of 0.25 m
    with pytest.raises(GridError, match="thinner than the neighbour cutoff 0.12 m"):
        choose(m, 11)  # 11 x 1 (9 cm) and 1 x 11 (2.7 cm): both too thin


def test_record_lists_the_choices_and_reads_back():
    m = _paper_model()
    rec = json.loads(json.dumps(record(m)))
    assert GridModel.from_dict(rec) == m
    for k, v in rec["by_ranks"].items():
        assert v["grid"] == list(choose(m, int(k)).dims)


@pytest.fixture(scope="module")
def longflow(tmp_path_factory, has_liggghts) -> Path:
    return prepared_study(tmp_path_factory.mktemp("longflow"), "longflow", LONG)


def test_prepare_records_the_model_and_the_deck_takes_the_grid(longflow):
    case = json.loads((longflow / CASE / "case.json").read_text())
    rec = case["derived"]["processor_grid"]
    assert rec["policy"] == "auto" and rec["by_ranks"]["2"]["grid"] == [2, 1, 1]
    assert rec["regions"]["release"][:2] == pytest.approx([0.1, 2.1])
    assert rec["cutoff"] == pytest.approx(0.1 * 1.2)  # D + 0.2 D skin
    deck = (longflow / CASE / "in.slitflow").read_text()
    assert "processors    ${px} ${py} ${pz}" in deck and "variable px index 1" in deck
    assert "processors    ${px} ${py} ${pz}" in (longflow / CASE / "in.resume").read_text()


def test_prepare_refuses_an_unknown_grid_policy(tmp_path):
    (tmp_path / "s.toml").write_text('preset = "smoke"\n[run]\nprocessor_grid = "diagonal"\n')
    res = slitflow_cli("prepare", str(tmp_path / "s.toml"), "--out", str(tmp_path / "s"))
    assert res.returncode == 2 and "run.processor_grid" in res.stderr, res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "s").exists()


def test_run_refuses_a_rank_count_no_grid_fits(longflow, tmp_path):
    study = tmp_path / "longflow"
    shutil.copytree(longflow, study)
    res = slitflow_cli("run", str(study), "--np", "64", "--quiet", timeout=120)
    assert res.returncode == 2, res.stdout + res.stderr
    assert "--np 64" in res.stderr and "neighbour cutoff" in res.stderr
    assert "Traceback" not in res.stderr
    assert not list(study.glob("*/status.json"))  # nothing ran, nothing written


def _series(case: Path) -> np.ndarray:
    return np.loadtxt(case / "post" / "series.txt", skiprows=1)


def _impulse(s: np.ndarray) -> float:
    """The barrier's normal impulse [N s]: the force series fx integrated over time."""
    return float(np.trapezoid(s[:, 2], s[:, 1]))


@pytest.mark.liggghts
@pytest.mark.serial  # two MPI ranks spin while they wait: no other test beside them
def test_two_ranks_run_on_the_x_grid_and_agree_with_one_within_the_seed_spread(
        longflow, tmp_path):
    if shutil.which("mpirun") is None:
        pytest.fail("mpirun missing: install openmpi-bin")
    one, two = tmp_path / "np1", tmp_path / "np2"
    shutil.copytree(longflow, one)
    shutil.copytree(longflow, two)
    res = slitflow_cli("run", str(one), "--filter", "closed=false", "--jobs", "1", "--quiet",
                       timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    res = slitflow_cli("run-case", str(two / CASE), "--np", "2", timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr

    st = json.loads((two / CASE / "status.json").read_text())
    assert st["state"] == "done" and st["reason"] == "end_time" and st["np"] == 2
    assert st["grid"] == [2, 1, 1] and st["attempts"][-1]["grid"] == [2, 1, 1]
    assert "2 by 1 by 1 MPI processor grid" in (two / CASE / "log.liggghts").read_text()
    st1 = json.loads((one / CASE / "status.json").read_text())
    assert st1["grid"] == [1, 1, 1]

    s1, s2 = _series(one / CASE), _series(two / CASE)
    assert s1.shape == s2.shape and np.array_equal(s1[:, 1], s2[:, 1])
    assert s2[-1, 11] == 150  # no grain lost across the cut
    grain = float(json.loads((one / CASE / "case.json").read_text())["derived"]["grain_mass"])
    reps = [_series(one / r) for r in REPLICATES]
    passed = [s[-1, 8] for s in reps]
    impulse = [_impulse(s) for s in reps]
    assert s2[-1, 8] >= 5 * grain, "too few grains passed: the comparison would prove nothing"
    # the same inputs summed in another order drift apart like another replicate: allow three
    # standard deviations of the seed replicates (and one grain of mass)
    assert abs(s2[-1, 8] - s1[-1, 8]) <= 3 * statistics.stdev(passed) + grain
    assert abs(_impulse(s2) - _impulse(s1)) <= 3 * statistics.stdev(impulse)
