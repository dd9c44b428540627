"""The inflow release with the real LIGGGHTS: mass and velocity delivered at the inlet, a
hydrograph's pieces and the halt that waits for them, a distribution's sizes, a resume that
continues the insertion."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from slitflow.io import read_frames
from tests.conftest import prepared_study, slitflow_cli

BASE = """
preset = "smoke"
[study]
name = "{name}"
[geometry]
length = 4.0
barrier_x = 3.0
[sweep]
slopes = [{slope}]
slit_over_r = [4.0]
closed_reference = false
[run]
end_time = {end}
halt_time = 0.2
check_interval = 0.05
halt_ke = {halt_ke}
[output]
dump_interval = {dump}
restart_interval = 0.25
"""

CONSTANT = BASE.format(name="inflow_constant", slope=25.0, end=2.0, halt_ke=1e-3, dump=0.02) + """
[release]
mode = "inflow"
depth = 0.3
velocity = 3.0
discharge = 200.0
mass = 300.0
"""

# two pulses of 100 kg with a long pause between them, in which the first pulse comes nearly
# to rest: a halt criterion that ignored the inflow would stop the case in the pause
PULSES = BASE.format(name="inflow_pulses", slope=10.0, end=5.0, halt_ke=10.0, dump=0.5) + """
[release]
mode = "inflow"
depth = 0.3
velocity = 3.0
hydrograph = [[0.0, 200.0], [0.5, 0.0], [2.0, 200.0], [2.5, 0.0]]
"""

GRADED = BASE.format(name="inflow_graded", slope=30.0, end=1.5, halt_ke=1e-3, dump=0.5) + """
[particles]
distribution = "uniform"
d_min = 0.06
d_max = 0.12
size_classes = 3
[release]
mode = "inflow"
depth = 0.3
froude = 1.8
discharge = 200.0
mass = 150.0
"""


def _run(base: Path, name: str, toml: str) -> Path:
    study = prepared_study(base, name, toml)
    res = slitflow_cli("run", str(study), "--quiet", timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    return next(p for p in study.iterdir() if (p / "case.json").exists())


@pytest.fixture(scope="module")
def constant_case(tmp_path_factory, has_liggghts) -> Path:
    return _run(tmp_path_factory.mktemp("inflow"), "constant", CONSTANT)


@pytest.fixture(scope="module")
def pulses_case(tmp_path_factory, has_liggghts) -> Path:
    return _run(tmp_path_factory.mktemp("inflow"), "pulses", PULSES)


def derived(case: Path) -> dict:
    return json.loads((case / "case.json").read_text())["derived"]


def table(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(), np.array([[float(v) for v in ln.split()] for ln in lines[1:]])


def frame(path: Path) -> dict[str, np.ndarray]:
    """The columns of one dump frame."""
    return dict(read_frames(path)[0].columns)


def last_frame(case: Path) -> dict[str, np.ndarray]:
    dumps = sorted(case.glob("post/particles_*.dump"),
                   key=lambda p: int(p.stem.split("_")[-1]))
    return frame(dumps[-1])


def unique_ids(f: dict[str, np.ndarray]) -> bool:
    return len(np.unique(f["id"])) == len(f["id"])


def test_constant_inflow_delivers_the_mass_at_the_velocity(constant_case):
    inflow = derived(constant_case)["inflow"]
    # what is in the channel at the end, weighed grain by grain (no sink, a lid: none lost)
    end = last_frame(constant_case)
    delivered = float(end["mass"].sum())
    assert abs(delivered - 300.0) <= 0.01 * 300.0
    assert len(end["id"]) == inflow["expected_count"] and unique_ids(end)
    # the grains just past the inlet face (one D), in every frame of the insertion
    x0, d = inflow["x"], 0.1
    vx = []
    for p in constant_case.glob("post/particles_*.dump"):
        f = frame(p)
        vx += list(f["vx"][(f["x"] >= x0) & (f["x"] < x0 + d)])
    assert len(vx) > 50
    assert abs(np.mean(vx) - 3.0) <= 0.05 * 3.0
    cols, log = table(constant_case / "post/inflow.txt")
    assert log[-1, cols.index("count")] == inflow["expected_count"]


def test_inflow_numbers_in_case_json(constant_case):
    inflow = derived(constant_case)["inflow"]
    assert inflow["discharge"] == 200.0 and inflow["velocity"] == 3.0
    assert inflow["depth"] == 0.3
    assert inflow["froude"] == pytest.approx(3.0 / np.sqrt(9.81 * 0.3 * np.cos(np.radians(25))))
    assert inflow["solid_fraction"] == pytest.approx(200.0 / (2500.0 * 3.0 * 0.3 * 0.6))
    assert inflow["target_mass"] == 300.0 and inflow["end_time"] == pytest.approx(1.5)
    assert derived(constant_case)["released_mass"] == pytest.approx(300.0, rel=0.01)


def test_hydrograph_delivers_each_piece_and_the_halt_waits_for_it(pulses_case):
    inflow = derived(pulses_case)["inflow"]
    cols, log = table(pulses_case / "post/inflow.txt")
    for k, piece in enumerate(inflow["inserts"], start=1):
        assert abs(log[-1, cols.index(f"mass_{k}")] - 100.0) <= 0.01 * 100.0
        started = log[log[:, cols.index(f"mass_{k}")] > 0, 1]
        assert started[0] >= piece["start_time"]  # not before its start
    end = last_frame(pulses_case)
    assert len(end["id"]) == inflow["expected_count"]
    assert abs(float(end["mass"].sum()) - 200.0) <= 0.01 * 200.0
    # in the pause the retained grains' energy stayed below halt_ke, without a pass, for longer
    # than halt_time: the criterion without the inflow's gate would have stopped there
    scol, series = table(pulses_case / "post/series.txt")
    t, ke = series[:, 1], series[:, scol.index("ke_ret")]
    passed = series[:, scol.index("passed_count")]
    pause = (t > 0.5) & (t < 2.0)
    quiet = pause & (ke < 10.0)
    assert quiet.any()
    first = np.flatnonzero(quiet)[0]
    window = pause & (t >= t[first]) & (t <= t[first] + 0.2 + 0.1)
    assert np.all(ke[window] < 10.0) and np.ptp(passed[window]) == 0
    log_text = (pulses_case / "log.liggghts").read_text()
    halt = next(ln for ln in log_text.splitlines() if ln.startswith("SLITFLOW_HALT"))
    assert "reason=quiescent" in halt
    halt_time = float(halt.split("time=")[1])
    assert halt_time > inflow["end_time"]


def test_graded_inflow_follows_the_distribution(tmp_path, has_liggghts):
    case = _run(tmp_path, "graded", GRADED)
    d = derived(case)
    end = last_frame(case)
    total = float(end["mass"].sum())
    assert abs(total - 150.0) <= 0.01 * 150.0
    for c in d["grading"]["classes"]:
        mine = end["type"] == c["type"]
        assert mine.any()
        assert np.allclose(2.0 * end["radius"][mine], c["diameter"], rtol=1e-5)
        assert abs(float(end["mass"][mine].sum()) / total - c["mass_fraction_curve"]) < 0.03
    v = d["inflow"]["velocity"]
    assert v == pytest.approx(1.8 * np.sqrt(9.81 * 0.3 * np.cos(np.radians(30.0))))


def test_resume_continues_the_insertion_without_inserting_twice(constant_case, tmp_path):
    """A run killed mid-insertion (the folder as a SIGKILL leaves it: restart files up to S,
    outputs beyond, no final restart, status running) resumes from S and delivers the event's
    grains once."""
    study = tmp_path / constant_case.parent.name
    shutil.copytree(constant_case.parent, study)
    case = study / constant_case.name
    inflow = derived(case)["inflow"]
    cols, log = table(case / "post/inflow.txt")
    steps, counts = log[:, 0], log[:, cols.index("count")]

    def count_at(step: int) -> float:  # the log's last row at or before the step
        return counts[steps <= step][-1] if (steps <= step).any() else 0.0

    restarts = sorted(int(p.stem.split("_")[1]) for p in case.glob("restart/restart_*.bin"))
    mid = [s for s in restarts if 0 < count_at(s) < inflow["expected_count"]]
    assert mid, "no restart file was written during the insertion"
    s = mid[-1]
    for p in case.glob("restart/restart_*.bin"):
        if int(p.stem.split("_")[1]) > s:
            p.unlink()
    (case / "restart/final.bin").unlink()
    dead = subprocess.Popen(["true"])
    dead.wait()
    status = json.loads((case / "status.json").read_text())
    status.update(state="running", reason=None, pid=dead.pid, finished=None)
    (case / "status.json").write_text(json.dumps(status))
    res = slitflow_cli("run", str(study), "--case", case.name, "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    st = json.loads((case / "status.json").read_text())
    assert st["state"] == "done" and st["attempts"][-1]["mode"] == "resume"
    assert st["attempts"][-1]["from_step"] == s
    cols, log = table(case / "post/inflow.txt")
    steps = log[:, 0].astype(int)
    assert np.all(np.diff(steps) > 0)  # one row per step, none twice
    assert log[-1, cols.index("count")] == inflow["expected_count"]
    end = last_frame(case)
    assert len(end["id"]) == inflow["expected_count"] and unique_ids(end)
    assert abs(float(end["mass"].sum()) - 300.0) <= 0.01 * 300.0
    scol, series = table(case / "post/series.txt")
    assert series[-1, scol.index("natoms")] == inflow["expected_count"]
