"""Killing a run: SIGKILL (power loss) resumes from the last restart file with continuous
outputs; SIGTERM stops every LIGGGHTS process and leaves the cases resumable."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.conftest import slitflow_cli

CASE = "theta40_Sr4"


def status(case_dir: Path) -> dict:
    try:
        return json.loads((case_dir / "status.json").read_text())
    except (OSError, ValueError):
        return {}


def book_steps(case_dir: Path) -> list[int]:
    try:
        lines = (case_dir / "restart/book.txt").read_text().splitlines()
    except OSError:
        return []
    return [int(x.split()[0]) for x in lines[1:] if x.strip()]


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def start_runner(study: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "slitflow.cli", "run", str(study), "--plain",
                             *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            stdin=subprocess.DEVNULL, start_new_session=True)


def wait_for(pred, timeout=120.0):
    t0 = time.monotonic()
    while not pred():
        assert time.monotonic() - t0 < timeout, "timed out waiting"
        time.sleep(0.02)


def outputs(case_dir: Path) -> dict:
    lines = (case_dir / "post/series.txt").read_text().splitlines()
    rows = [line.split() for line in lines[1:]]
    passed = [line.split()[0] for line in
              (case_dir / "post/passed_particles.txt").read_text().splitlines()[1:]
              if line.strip()]
    return {"headers": sum(line.startswith("step") for line in lines),
            "steps": [int(r[0]) for r in rows], "natoms": int(rows[-1][11]),
            "passed_count": int(rows[-1][9]), "passed_ids": passed,
            "frames": sorted(p.name for p in (case_dir / "post").glob("particles_*.dump"))}


def test_sigkill_resumes_from_restart_with_continuous_outputs(long_smoke_copy, tmp_path,
                                                              has_liggghts):
    ref_study = tmp_path / "ref"
    import shutil
    shutil.copytree(long_smoke_copy, ref_study)
    ref = subprocess.Popen([sys.executable, "-m", "slitflow.cli", "run-case",
                            str(ref_study / CASE)], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
    case = long_smoke_copy / CASE
    runner = start_runner(long_smoke_copy, "--case", CASE)
    wait_for(lambda: len(book_steps(case)) >= 3 and status(case).get("pid"))
    lig = status(case)["pid"]
    # power loss: the runner and LIGGGHTS die at once, nobody cleans up
    os.kill(runner.pid, signal.SIGKILL)
    os.killpg(lig, signal.SIGKILL)
    runner.wait()
    wait_for(lambda: not alive(lig), 10)
    assert status(case)["state"] == "running"  # stale: nobody could record anything
    killed_at = book_steps(case)[-1]
    steps = json.loads((case / "case.json").read_text())["derived"]["steps"]
    assert killed_at < steps["end"]
    res = slitflow_cli("run", str(long_smoke_copy), "--case", CASE, "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    st = status(case)
    assert st["state"] == "done" and st["restarts"] == 1, st
    assert st["attempts"][-1]["mode"] == "resume"
    assert 0 < st["attempts"][-1]["from_step"] <= killed_at  # from a restart file, not step 0
    assert ref.wait(300) == 0
    got, want = outputs(case), outputs(ref_study / CASE)
    assert got["headers"] == 1
    assert got["steps"] == want["steps"]  # every row once: no gap, no duplicate at the restart
    assert all(b - a == steps["series"]
               for a, b in zip(got["steps"], got["steps"][1:], strict=False))
    assert got["frames"] == want["frames"]
    assert got["natoms"] == want["natoms"]
    assert len(got["passed_ids"]) == len(set(got["passed_ids"])) == got["passed_count"]
    # not compared with the reference: LIGGGHTS' restart is not bitwise (neighbour lists are
    # rebuilt at the restart step), and the chaotic flow then differs in detail
    assert book_steps(case) == book_steps(ref_study / CASE)


def test_sigterm_stops_all_liggghts_and_cases_resume(long_smoke_copy, has_liggghts):
    dirs = [long_smoke_copy / c for c in ("theta40_closed", CASE)]
    runner = start_runner(long_smoke_copy, "--jobs", "2")
    wait_for(lambda: all(status(d).get("pid") and book_steps(d) for d in dirs))
    pids = [status(d)["pid"] for d in dirs]
    runner.send_signal(signal.SIGTERM)
    out, err = runner.communicate(timeout=60)
    assert runner.returncode == 130, out + err
    assert "resume" in err
    for pid in pids:
        assert not alive(pid), f"liggghts {pid} left running"
    ps = subprocess.run(["ps", "-eo", "pid,pgid,args"], capture_output=True, text=True).stdout
    assert not [line for line in ps.splitlines()
                if "liggghts" in line and str(long_smoke_copy) in line]
    for d in dirs:
        st = status(d)
        assert st["state"] == "pending" and st["reason"] == "interrupted", st
    res = slitflow_cli("run", str(long_smoke_copy), "--case", CASE, "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert status(dirs[1])["state"] == "done" and status(dirs[1])["restarts"] == 1
