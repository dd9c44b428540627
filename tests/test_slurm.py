"""The Slurm backend on a real single-node Slurm cluster started on this machine.

Skipped (with the reason) only where Slurm cannot be installed or started: not root, no
apt-get, no network for the packages. Never mocked: sbatch, squeue, scontrol, the job-completion
file and the array tasks running LIGGGHTS are all real.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from slitflow.errors import SlitflowError
from tests.conftest import slitflow_cli
from tests.slurm_cluster import SlurmUnavailable, slurm_cluster
from tests.test_mpi_grid import LONG as LONG_FLOW

pytestmark = [pytest.mark.slow, pytest.mark.liggghts]

FOUR = 'preset = "smoke"\n[sweep]\nslit_over_r = [3.0, 4.0, 5.0]\n'
# one case that runs long enough to be killed mid-run, with a restart file every simulated second
# Long enough (about a minute of wall time on an idle machine) that the forced time-out always
# lands before the case ends: Slurm enforces time limits on a timer of its own.
LONG = ('preset = "smoke"\n[sweep]\nslit_over_r = [4.0]\n[run]\nend_time = 80.0\n'
        'halt_time = 0.0\n[output]\nrestart_interval = 0.5\ndump_interval = 1.0\n')
FINAL = {"COMPLETED", "FAILED", "TIMEOUT", "CANCELLED", "NODE_FAIL", "OUT_OF_MEMORY",
         "BOOT_FAIL", "DEADLINE", "PREEMPTED"}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory, has_liggghts):
    root = tmp_path_factory.mktemp("slurm")
    t0 = time.monotonic()
    try:
        cm = slurm_cluster(root)
        c = cm.__enter__()
    except SlurmUnavailable as exc:
        print(f"\nSKIP: Slurm unavailable: {exc}", file=sys.stderr)
        pytest.skip(f"Slurm unavailable here: {str(exc).splitlines()[0]}")
    print(f"\nslurm cluster up in {time.monotonic() - t0:.1f} s ({c.cpus} CPUs)")
    try:
        yield c
    finally:
        t1 = time.monotonic()
        cm.__exit__(None, None, None)
        print(f"\nslurm cluster down in {time.monotonic() - t1:.1f} s")
        left = [p for p in c.pidfiles if p.exists() and _alive(p)]
        assert not left, f"daemons still running: {left}"


def _alive(pidfile: Path) -> bool:
    try:
        os.kill(int(pidfile.read_text().split()[0]), 0)
        return True
    except (OSError, ValueError, IndexError):
        return False


def _prepare(tmp_path: Path, toml: str, name: str) -> Path:
    src = tmp_path / f"{name}.toml"
    src.write_text(toml)
    out = tmp_path / name
    res = slitflow_cli("prepare", str(src), "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


def submit(study: Path, *args: str, env: dict) -> subprocess.CompletedProcess:
    """`slitflow run STUDY --backend slurm ...`."""
    return slitflow_cli("run", str(study), "--backend", "slurm", *args, env=env)


def query(study: Path, env: dict) -> dict[str, dict]:
    """What `slitflow status --json` says Slurm knows of each submitted case."""
    res = slitflow_cli("status", str(study), "--json", env=env, timeout=60)
    assert res.returncode == 0, res.stderr
    return {st["id"]: st["slurm"] for st in json.loads(res.stdout) if "slurm" in st}


def wait_final(study: Path, env: dict, ids: list[str], timeout: float, cluster) -> dict:
    end = time.monotonic() + timeout
    q: dict = {}
    while time.monotonic() < end:
        q = query(study, env)
        if all(i in q and q[i]["slurm_state"] in FINAL
               and q[i]["status_state"] != "running" for i in ids):
            return q
        time.sleep(1.0)
    pytest.fail(f"tasks not finished within {timeout:g} s: {q}\n{cluster.logs()}")


def _series(case: Path) -> tuple[str, list[list[float]]]:
    lines = (case / "post" / "series.txt").read_text().splitlines()
    rows = [[float(x) for x in ln.split()] for ln in lines[1:] if ln.strip()]
    return lines[0].split(), rows


def _shape(case: Path) -> dict:
    head, rows = _series(case)
    return {"post": sorted(p.name for p in (case / "post").iterdir()),
            "restart": sorted(p.name for p in (case / "restart").iterdir()),
            "series_header": head, "series_rows": len(rows),
            "passed_lines": len((case / "post" / "passed_particles.txt").read_text()
                                .splitlines()),
            "state": json.loads((case / "status.json").read_text())["state"]}


def test_errors_without_slurm_or_partition(tmp_path, cluster):
    study = _prepare(tmp_path, FOUR, "four")
    res = submit(study, env=dict(cluster.env, PATH="/nonexistent"))
    assert res.returncode == 2
    assert "Slurm is not installed: sbatch not found on PATH" in res.stderr
    res = submit(study, "--partition", "nosuchpart", env=cluster.env)
    assert res.returncode == 2
    assert "partition 'nosuchpart' does not exist" in res.stderr
    assert cluster.partition in res.stderr  # the message lists the real ones
    res = submit(study, "--dry-run", "--np", "2", "--max-parallel", "3", env=cluster.env)
    assert res.returncode == 0, res.stderr
    script = (study / "slurm" / "array_1.sh").read_text()
    assert "#SBATCH --array=0-3%3" in script and "#SBATCH --ntasks=2" in script
    assert f"PYTHON={sys.executable}" in script
    assert not (study / "slurm" / "jobs.json").exists()  # a dry run submits nothing
    assert cluster.run("squeue", "-h").strip() == ""


def test_study_as_job_array_matches_local_run(tmp_path, cluster):
    study = _prepare(tmp_path, FOUR, "four")
    local = tmp_path / "four_local"
    shutil.copytree(study, local)
    ids = [c["id"] for c in json.loads((study / "study.json").read_text())["cases"]]
    assert len(ids) >= 4

    t0 = time.monotonic()
    res = submit(study, "--partition", cluster.partition, "--time", "00:10:00",
                 "--max-parallel", str(cluster.cpus), env=cluster.env)
    assert res.returncode == 0, res.stderr + res.stdout
    jobs = json.loads((study / "slurm" / "jobs.json").read_text())
    assert len(jobs) == 1 and jobs[0]["job_id"].isdigit() and jobs[0]["cases"] == ids
    table = (study / "slurm" / "cases_1.txt").read_text().split("\n")
    assert [ln.split("\t")[1] for ln in table if ln] == ids
    # while it runs, a second submission must not queue the same cases again
    again = submit(study, env=cluster.env)
    assert again.returncode == 0, again.stderr
    assert not (study / "slurm" / "array_2.sh").exists(), again.stdout

    q = wait_final(study, cluster.env, ids, 300, cluster)
    print(f"4 cases on Slurm in {time.monotonic() - t0:.1f} s")
    for i, cid in enumerate(ids):
        assert q[cid]["slurm_state"] == "COMPLETED", q[cid]
        assert q[cid]["state"] == "done", q[cid]
        assert q[cid]["job"] == f"{jobs[0]['job_id']}_{i}"
        out = (study / "slurm" / "logs" / f"{jobs[0]['job_id']}_{i}.out").read_text()
        assert f"case {cid}" in out and f"{cid}: done" in out, out

    res = slitflow_cli("run", str(local), "--plain", "--jobs", "2")
    assert res.returncode == 0, res.stderr + res.stdout
    for cid in ids:
        s, loc = _shape(study / cid), _shape(local / cid)
        assert s == loc, cid
        assert s["state"] == "done"
        # np=1 runs are deterministic: the very same numbers
        assert _series(study / cid)[1] == _series(local / cid)[1], cid

    # everything done: nothing left to submit
    res = submit(study, env=cluster.env)
    assert res.returncode == 0 and "nothing to submit" in res.stdout, res.stdout
    st = slitflow_cli("status", str(study))
    assert st.returncode == 0, st.stderr

    # the job script submitted again by hand redoes nothing: every task finds its case done
    before = {cid: (study / cid / "status.json").read_text() for cid in ids}
    out = cluster.run("sbatch", "--parsable", "--wait", str(study / "slurm" / "array_1.sh"),
                      timeout=120)
    again_id = out.strip().split(";")[0]
    for i, cid in enumerate(ids):
        log = (study / "slurm" / "logs" / f"{again_id}_{i}.out").read_text()
        assert f"slitflow: case {cid} is already done" in log, log
    assert {cid: (study / cid / "status.json").read_text() for cid in ids} == before


def test_a_two_rank_case_runs_on_its_chosen_grid_under_slurm(tmp_path, cluster):
    """One case as a 2-task Slurm job: mpirun inside the allocation, the grid that
    ``run.processor_grid = "auto"`` chose (along x for this long flow) in the log and status."""
    if cluster.cpus < 2:
        pytest.skip(f"the one-node cluster has {cluster.cpus} CPU: a 2-task job never starts")
    study = _prepare(tmp_path, LONG_FLOW.replace("replicates = 4", "replicates = 1"), "long2")
    case = "theta40_Sr4"
    res = submit(study, "--partition", cluster.partition, "--time", "00:10:00", "--np", "2",
                 "--filter", "closed=false", env=cluster.env)
    assert res.returncode == 0, res.stderr + res.stdout
    assert "#SBATCH --ntasks=2" in (study / "slurm" / "array_1.sh").read_text()
    q = wait_final(study, cluster.env, [case], 600, cluster)
    assert q[case]["slurm_state"] == "COMPLETED" and q[case]["state"] == "done", q[case]
    st = json.loads((study / case / "status.json").read_text())
    assert st["np"] == 2 and st["grid"] == [2, 1, 1] and st["reason"] == "end_time", st
    assert "2 by 1 by 1 MPI processor grid" in (study / case / "log.liggghts").read_text()
    rows = _series(study / case)[1]
    assert rows[-1][11] == 150 and rows[-1][9] > 0  # every grain kept, some passed


def _restarts(case: Path) -> list[Path]:
    return sorted((case / "restart").glob("restart_*.bin"))


def test_timeout_is_reported_and_resubmission_resumes(tmp_path, cluster):
    study = _prepare(tmp_path, LONG, "long")
    cid = "theta40_closed"
    case = study / cid
    res = submit(study, "--case", cid, "--time", "00:10:00", env=cluster.env)
    assert res.returncode == 0, res.stderr + res.stdout
    job = json.loads((study / "slurm" / "jobs.json").read_text())[0]["job_id"]

    end = time.monotonic() + 120
    while not _restarts(case) or not (case / "restart" / "book.txt").exists():
        assert time.monotonic() < end, f"no restart file within 120 s\n{cluster.logs()}"
        time.sleep(0.5)
    assert query(study, cluster.env)[cid]["state"] == "running"
    # a time limit below the elapsed time: Slurm times the task out (SIGTERM, then SIGKILL)
    cluster.run("scontrol", "update", f"JobId={job}_0", "TimeLimit=0")
    q = wait_final(study, cluster.env, [cid], 120, cluster)
    assert q[cid]["slurm_state"] == "TIMEOUT", q[cid]
    assert q[cid]["state"] == "timeout", q[cid]
    st = json.loads((case / "status.json").read_text())
    assert st["state"] != "done", st
    stopped_at = st["step"]
    assert 0 < stopped_at < st["target_step"], st
    log = (study / "slurm" / "logs" / f"{job}_0.out").read_text()
    assert "DUE TO TIME LIMIT" in log, log

    res = submit(study, "--case", cid, "--time", "00:10:00", env=cluster.env)
    assert res.returncode == 0, res.stderr + res.stdout
    jobs = json.loads((study / "slurm" / "jobs.json").read_text())
    assert len(jobs) == 2 and jobs[1]["cases"] == [cid]
    q = wait_final(study, cluster.env, [cid], 240, cluster)
    assert q[cid]["slurm_state"] == "COMPLETED", q[cid]
    assert q[cid]["state"] == "done", q[cid]
    st = json.loads((case / "status.json").read_text())
    assert st["state"] == "done" and st["reason"] == "end_time", st
    modes = [a["mode"] for a in st["attempts"]]
    assert modes[0] == "fresh" and modes[-1] == "resume", st["attempts"]
    assert 0 < st["attempts"][-1]["from_step"] <= stopped_at, st["attempts"]
    assert st["restarts"] >= 1
    # continuous output across the kill: one row per series interval, no gap, no duplicate
    _, rows = _series(case)
    steps = [int(r[0]) for r in rows]
    gaps = {b - a for a, b in zip(steps, steps[1:], strict=False)}
    assert len(gaps) == 1 and min(gaps) > 0, sorted(gaps)[:5]
    assert steps[-1] <= st["target_step"] and st["target_step"] - steps[-1] < min(gaps)


def test_cancel_stops_queued_and_running_tasks(tmp_path, cluster):
    study = _prepare(tmp_path, LONG, "cancel")
    ids = [c["id"] for c in json.loads((study / "study.json").read_text())["cases"]]
    res = submit(study, "--max-parallel", "1", env=cluster.env)  # one runs, one waits
    assert res.returncode == 0, res.stderr + res.stdout
    end = time.monotonic() + 120
    while sorted(q["state"] for q in query(study, cluster.env).values()) != ["queued", "running"]:
        assert time.monotonic() < end, query(study, cluster.env)
        time.sleep(0.5)
    res = slitflow_cli("cancel", str(study), env=cluster.env)
    assert res.returncode == 0, res.stderr
    assert "cancelled 2 task(s)" in res.stdout, res.stdout
    q = wait_final(study, cluster.env, ids, 60, cluster)
    assert {v["slurm_state"] for v in q.values()} == {"CANCELLED"}, q
    assert {v["state"] for v in q.values()} == {"cancelled"}, q
    assert cluster.run("squeue", "-h").strip() == ""
    for cid in ids:
        st = json.loads((study / cid / "status.json").read_text()) \
            if (study / cid / "status.json").exists() else {"state": "pending"}
        assert st["state"] != "done" and st["state"] != "running", st
    res = slitflow_cli("cancel", str(study), env=cluster.env)
    assert res.returncode == 0 and "no queued or running" in res.stdout, res.stdout
    res = slitflow_cli("cancel", str(tmp_path / "cancel_nothing"), env=cluster.env)
    assert res.returncode == 2


def test_job_script_is_valid_bash_and_keeps_values_on_their_line(tmp_path):
    """No cluster needed: the rendered script parses (``bash -n``), paths are shell-quoted, and
    a value that would end its #SBATCH or comment line is refused, not written."""
    from slitflow.runner.slurm.job_script import render_script

    study = tmp_path / "study"
    study.mkdir()
    cases = [{"id": "a"}, {"id": "b", "dir": "b"}]
    script = render_script(study, 3, cases, partition="debug", time="10", ranks=2,
                           max_parallel=1, sbatch_args=["--mem=1G"], case_timeout=30,
                           python="/opt/my env/bin/python")
    res = subprocess.run(["bash", "-n"], input=script, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "PYTHON='/opt/my env/bin/python'\n" in script
    assert "#SBATCH --array=0-1%1\n#SBATCH --nodes=1\n" in script
    assert "#SBATCH --mem=1G\n\nset -u\n" in script
    assert script.endswith('\nexec "$PYTHON" -m slitflow.cli run-case "$CASE_DIR" --np 2 '
                           '--skip-done --timeout 30.0\n')
    for bad in ({"partition": "debug\nrm -rf ~"}, {"time": "1#"},
                {"sbatch_args": ["--mem=1G\necho"]}, {"job_name": "x\ny"}):
        with pytest.raises(SlitflowError):
            render_script(study, 3, cases, **bad)
