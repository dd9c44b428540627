"""Submitting a study's selected, not-done cases to Slurm as one job array.

The job script and the cases file are written into ``slurm/`` first, then ``sbatch`` is asked;
only a submission Slurm accepted is recorded in ``jobs.json``, so a refused or dry-run
submission leaves nothing that ``slitflow status`` or ``slitflow cancel`` would act on.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from slitflow.atomic import atomic_write_text
from slitflow.errors import SlitflowError
from slitflow.runner.lock import StudyLock
from slitflow.runner.plan import plan, select_cases
from slitflow.runner.slurm import client
from slitflow.runner.slurm.job_script import check_sbatch_arg, render_script
from slitflow.runner.slurm.job_states import ACTIVE, KILLED, query
from slitflow.runner.slurm.records import cases_table, read_jobs, slurm_dir, write_jobs
from slitflow.runner.status import now
from slitflow.study.manifest import load_manifest

_TIME = re.compile(r"^(\d+-)?\d+(:\d{1,2}){0,2}$|^\d+-\d+$")


def submit(study_dir: Path, *, cases: list[str] | None = None,
           filters: list[str] | None = None, partition: str | None = None,
           time: str | None = None, np: int = 1, max_parallel: int | None = None,
           sbatch_args: list[str] | tuple[str, ...] = (), retry_failed: bool = False,
           force: bool = False, case_timeout: float | None = None,
           dry_run: bool = False) -> dict:
    """Write the job script and cases file of the selected, not-done cases and ``sbatch`` it
    (not with ``dry_run``). Returns the submission record (``job_id`` None for a dry run)."""
    study_dir = Path(study_dir).resolve()
    study = load_manifest(study_dir)
    if np < 1:
        raise SlitflowError("--np must be at least 1")
    if max_parallel is not None and max_parallel < 1:
        raise SlitflowError("--max-parallel must be at least 1")
    if time is not None and not _TIME.match(time):
        raise SlitflowError(f"--time {time}: expected minutes, MM:SS, HH:MM:SS, D-HH or "
                        f"D-HH:MM:SS")
    for a in sbatch_args:
        check_sbatch_arg(a)
    have_slurm = shutil.which("sbatch") is not None
    if not dry_run:
        client.tool("sbatch")
    if partition and have_slurm:
        client.check_partition(partition)
    selected = select_cases(study, cases, filters)
    if not selected:
        raise SlitflowError("no case matches the selection")
    with StudyLock(study_dir):  # not while a local `slitflow run` works on the study
        return _submit(study_dir, study, selected, partition=partition, time=time, np=np,
                       max_parallel=max_parallel, sbatch_args=sbatch_args,
                       retry_failed=retry_failed, force=force, case_timeout=case_timeout,
                       dry_run=dry_run, have_slurm=have_slurm)


def _submit(study_dir: Path, study: dict, selected: list[dict], *, partition, time, np,
            max_parallel, sbatch_args, retry_failed, force, case_timeout, dry_run,
            have_slurm) -> dict:
    queried = query(study_dir) if have_slurm else {}
    busy = {cid for cid, q in queried.items() if q["slurm_state"] in ACTIVE}
    todo, skipped = plan(study_dir, selected, retry_failed, force)
    # a case Slurm killed (time limit, scancel, node failure) is resumable, whatever the
    # runner managed to write before the SIGKILL
    for c, state in list(skipped):
        q = queried.get(c["id"])
        if state == "failed" and q and q["slurm_state"] in KILLED:
            todo.append(c)
            skipped.remove((c, state))
    order = {c["id"]: k for k, c in enumerate(study.get("cases", []))}
    todo.sort(key=lambda c: order.get(c["id"], 0))
    queued = [c for c in todo if c["id"] in busy]
    todo = [c for c in todo if c["id"] not in busy]
    record = {"n": None, "job_id": None, "cases": [c["id"] for c in todo],
              "skipped": {c["id"]: s for c, s in skipped} | {c["id"]: "queued/running in Slurm"
                                                             for c in queued}}
    if not todo:
        record["message"] = "nothing to submit: every selected case is done or in Slurm"
        return record
    jobs = read_jobs(study_dir)
    n = max([int(j.get("n", 0)) for j in jobs] + [0]) + 1
    sdir = slurm_dir(study_dir)
    (sdir / "logs").mkdir(parents=True, exist_ok=True)
    script = sdir / f"array_{n}.sh"
    table = sdir / f"cases_{n}.txt"
    atomic_write_text(table, cases_table(todo))
    atomic_write_text(script, render_script(
        study_dir, n, todo, partition=partition, time=time, np=np, max_parallel=max_parallel,
        sbatch_args=sbatch_args, fresh=force, case_timeout=case_timeout,
        job_name=f"slitflow-{study.get('name', study_dir.name)}"))
    script.chmod(0o755)
    cmd = ["sbatch", "--parsable", str(script)]
    record.update(n=n, script=str(script), cases_file=str(table), submitted=now(),
                  command=cmd, args={"partition": partition, "time": time, "np": np,
                                     "max_parallel": max_parallel,
                                     "sbatch_args": list(sbatch_args), "force": force,
                                     "retry_failed": retry_failed})
    if dry_run:
        record["message"] = f"dry run: wrote {script} (submit it with: sbatch {script})"
        return record
    res = client.run(*cmd)
    if res.returncode != 0:
        raise SlitflowError(f"sbatch refused {script}: "
                        f"{(res.stderr or res.stdout).strip().splitlines()[-1:] or '?'}")
    job_id = res.stdout.strip().split(";")[0]
    if not job_id.isdigit():
        raise SlitflowError(f"sbatch printed no job id: {res.stdout.strip()!r}")
    record["job_id"] = job_id
    write_jobs(study_dir, jobs + [{k: v for k, v in record.items() if k != "skipped"}])
    record["message"] = (f"submitted job array {job_id} ({len(todo)} task(s)): {script}")
    return record
