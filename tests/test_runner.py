"""`slitflow run` with the real LIGGGHTS on smoke cases: pool, skip, failure, lock, timeout."""

from __future__ import annotations

import json
import re
import shutil
import threading
from pathlib import Path

import pytest

from slitflow.runner.lock import StudyLock
from slitflow.runner.plan import select_cases
from tests.conftest import slitflow_cli


def status(case_dir: Path) -> dict:
    return json.loads((case_dir / "status.json").read_text())


def series(case_dir: Path) -> list[list[float]]:
    lines = (case_dir / "post/series.txt").read_text().splitlines()
    assert lines[0].startswith("step time fx")
    assert not any(line.startswith("step") for line in lines[1:]), "repeated header"
    return [[float(x) for x in line.split()] for line in lines[1:]]


def case_dirs(study: Path) -> list[Path]:
    return [study / c["dir"] for c in json.loads((study / "study.json").read_text())["cases"]]


def test_run_jobs2_then_rerun_skips_done(smoke_copy, has_liggghts):
    res = slitflow_cli("run", str(smoke_copy), "--jobs", "2", "--plain", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "jobs 2" in res.stdout
    for d in case_dirs(smoke_copy):
        st = status(d)
        assert st["state"] == "done" and st["reason"] in ("end_time", "quiescent"), st
        assert st["exit_code"] == 0 and st["error"] is None
        assert st["step"] == st["target_step"] or st["reason"] == "quiescent"
        assert re.match(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00$", st["finished"])
        assert st["wall_time_s"] > 0 and len(st["attempts"]) == 1
        assert (d / "restart/final.bin").is_file() and (d / "log.liggghts").is_file()
        assert len(list((d / "post").glob("particles_*.dump"))) >= 10
        rows = series(d)
        assert rows and rows[-1][11] == 150  # natoms: nothing lost
    before = {d.name: status(d)["finished"] for d in case_dirs(smoke_copy)}
    res = slitflow_cli("run", str(smoke_copy), "--quiet", timeout=60)
    assert res.returncode == 0, res.stderr
    assert "0 done" in res.stdout and "2 skipped" in res.stdout
    assert {d.name: status(d)["finished"] for d in case_dirs(smoke_copy)} == before
    table = slitflow_cli("status", str(smoke_copy))
    assert table.returncode == 0
    assert all(re.search(rf"^{d.name}\s+done\s+end_time", table.stdout, re.M)
               for d in case_dirs(smoke_copy))


def test_broken_deck_fails_with_liggghts_error_others_finish(smoke_copy, has_liggghts):
    bad, good = case_dirs(smoke_copy)
    deck = bad / "in.slitflow"
    deck.write_text(deck.read_text().replace("fix integrate all nve/sphere",
                                             "fix integrate all nve/no_such_style"))
    res = slitflow_cli("run", str(smoke_copy), "--plain", timeout=300)
    assert res.returncode == 1, res.stdout + res.stderr
    st = status(bad)
    assert st["state"] == "failed" and st["reason"] == "liggghts_error"
    assert "ERROR" in st["error"] and "nve/no_such_style" in st["error"] or \
        "Invalid fix style" in st["error"], st["error"]
    assert st["error"] in res.stdout
    assert status(good)["state"] == "done"
    # a rerun leaves the failed case alone unless asked to retry it
    res = slitflow_cli("run", str(smoke_copy), "--quiet", timeout=60)
    assert res.returncode == 0 and "2 skipped" in res.stdout
    res = slitflow_cli("run", str(smoke_copy), "--quiet", "--retry-failed", timeout=120)
    assert res.returncode == 1 and status(bad)["attempts"][-1]["result"] == "failed"


def test_lock_refuses_second_runner(smoke_copy):
    with StudyLock(smoke_copy):
        res = slitflow_cli("run", str(smoke_copy), "--quiet", timeout=60)
    assert res.returncode == 2
    assert "another `slitflow run`" in res.stderr and "pid" in res.stderr
    assert not (smoke_copy / case_dirs(smoke_copy)[0] / "status.json").exists()


def test_not_a_study_is_a_user_error(tmp_path):
    res = slitflow_cli("run", str(tmp_path), timeout=60)
    assert res.returncode == 2 and "no study.json" in res.stderr
    res = slitflow_cli("status", str(tmp_path), timeout=60)
    assert res.returncode == 2


def test_selection(smoke_study):
    study = json.loads((smoke_study / "study.json").read_text())
    assert [c["id"] for c in select_cases(study, None, ["closed=true"])] == ["theta40_closed"]
    assert [c["id"] for c in select_cases(study, None, ["Sr=4"])] == ["theta40_Sr4"]
    assert len(select_cases(study, None, ["theta=40"])) == 2
    assert select_cases(study, None, ["theta=30"]) == []
    assert [c["id"] for c in select_cases(study, ["theta40_Sr4"], None)] == ["theta40_Sr4"]
    from slitflow.errors import SlitflowError
    with pytest.raises(SlitflowError, match="no such case"):
        select_cases(study, ["nope"], None)
    with pytest.raises(SlitflowError, match="unknown key"):
        select_cases(study, None, ["colour=red"])


def test_timeout_marks_failed(long_smoke_copy, has_liggghts):
    res = slitflow_cli("run", str(long_smoke_copy), "--case", "theta40_Sr4", "--timeout", "0.5",
                       "--quiet", timeout=120)
    assert res.returncode == 1
    st = status(long_smoke_copy / "theta40_Sr4")
    assert st["state"] == "failed" and st["reason"] == "timeout"
    assert "wall-time limit" in st["error"]
    assert not (long_smoke_copy / "theta40_closed" / "status.json").exists()


def dump_ids(path: Path) -> set[int]:
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    return {int(line.split()[0]) for line in lines[start:] if line.strip()}


def test_sink_deletes_grains_and_books_balance(tmp_path, has_liggghts):
    toml = tmp_path / "sink.toml"
    toml.write_text('preset = "smoke"\n[study]\nname = "sink"\n[sweep]\nslit_over_r = [4.0]\n'
                    '[run]\ndelete_distance = 0.2\n')
    out = tmp_path / "sink"
    res = slitflow_cli("prepare", str(toml), "--out", str(out))
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("run", str(out), "--filter", "closed=false", "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    d = out / "theta40_Sr4"
    rows = series(d)
    assert rows[-1][11] < 150, "the sink deleted nothing: the test would prove nothing"
    for r in rows:  # every grain that left the domain passed the gauge first
        assert r[11] + r[9] >= 150, r
    last = max(d.glob("post/particles_*.dump"), key=lambda p: int(p.stem.split("_")[1]))
    passed = [int(line.split()[0]) for line in
              (d / "post/passed_particles.txt").read_text().splitlines()[1:] if line.strip()]
    assert len(passed) == len(set(passed)) == rows[-1][9]
    # no grain lost from the books: each is in the domain or recorded (by id) as passed
    assert dump_ids(last) | set(passed) == set(range(1, 151))


@pytest.mark.serial  # two MPI ranks spin while they wait: no other test beside them
def test_run_case_np2_splits_along_y(smoke_copy, has_liggghts):
    if shutil.which("mpirun") is None:
        pytest.fail("mpirun missing: install openmpi-bin")
    # MPI ranks spin while waiting: keep this short so that a loaded CI machine copes
    from slitflow.prepare.check import shortened_deck
    deck = smoke_copy / "theta40_Sr4" / "in.slitflow"
    deck.write_text(shortened_deck(deck.read_text(), 1000))
    res = slitflow_cli("run-case", str(smoke_copy / "theta40_Sr4"), "--np", "2", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    st = status(smoke_copy / "theta40_Sr4")
    assert st["state"] == "done" and st["np"] == 2
    log = (smoke_copy / "theta40_Sr4" / "log.liggghts").read_text()
    assert "1 by 2 by 1 MPI processor grid" in log
    assert series(smoke_copy / "theta40_Sr4")[-1][11] == 150


def test_run_case_stop_event_leaves_case_pending(long_smoke_copy, has_liggghts):
    from slitflow.runner.case_runner import run_case
    stop = threading.Event()
    seen = []

    def cb(info):
        seen.append(info)
        if info.get("step", 0) > 5000:
            stop.set()
    st = run_case(long_smoke_copy / "theta40_Sr4", stop=stop, progress_cb=cb)
    assert st["state"] == "pending" and st["reason"] == "interrupted"
    assert any(s.get("steps_per_s", 0) > 0 and s.get("eta_s") for s in seen)
    assert seen[-1]["target_step"] == st["target_step"]
