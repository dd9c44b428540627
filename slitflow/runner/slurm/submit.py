"""Submitting a study's selected, not-done cases to Slurm as one job array.

The job script and the cases file are written into ``slurm/`` first, then ``sbatch`` is asked;
only a submission Slurm accepted is recorded in ``jobs.json``, so a refused or dry-run
submission leaves nothing that ``slitflow status`` or ``slitflow cancel`` would act on.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from slitflow import mpi_grid
from slitflow.atomic import atomic_write_text
from slitflow.errors import SlitflowError
from slitflow.folders import StudyFolder
from slitflow.runner.backend import RunOptions
from slitflow.runner.plan import Plan
from slitflow.runner.slurm import client
from slitflow.runner.slurm.job_script import check_sbatch_arg, render_script
from slitflow.runner.slurm.job_states import ACTIVE, KILLED, query
from slitflow.runner.slurm.records import cases_table, read_jobs, slurm_dir, write_jobs
from slitflow.runner.status import now

_TIME = re.compile(r"^(\d+-)?\d+(:\d{1,2}){0,2}$|^\d+-\d+$")


def check_options(options: RunOptions) -> None:
    """Refuse what sbatch would refuse later, or what this backend cannot do, before any file
    is written: a missing sbatch (unless only a dry run), an unknown partition, a bad option."""
    if options.archive is not None:
        raise SlitflowError("--archive works with the local backend; with Slurm select the "
                            "missing cases with --case")
    if options.ranks < 1:
        raise SlitflowError("--np must be at least 1")
    if options.max_parallel is not None and options.max_parallel < 1:
        raise SlitflowError("--max-parallel must be at least 1")
    if options.time is not None and not _TIME.match(options.time):
        raise SlitflowError(f"--time {options.time}: expected minutes, MM:SS, HH:MM:SS, D-HH "
                            f"or D-HH:MM:SS")
    for a in options.sbatch_arg:
        check_sbatch_arg(a)
    if not options.dry_run:
        client.tool("sbatch")
    if options.partition and shutil.which("sbatch") is not None:
        client.check_partition(options.partition)


def submit(study_dir: Path, study: dict, planned: Plan, options: RunOptions) -> dict:
    """Write the job script and cases file of the planned cases that Slurm is not already
    running and ``sbatch`` it (not with ``--dry-run``). The study lock must be held. Returns
    the submission record (``job_id`` None for a dry run or when nothing is left to submit)."""
    study_dir = Path(study_dir).resolve()
    have_slurm = shutil.which("sbatch") is not None
    queried = query(study_dir) if have_slurm else {}
    busy = {cid for cid, q in queried.items() if q["slurm_state"] in ACTIVE}
    todo, skipped = list(planned.todo), list(planned.skipped)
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
    for c in todo:  # a rank count no grid fits is refused before anything is written
        mpi_grid.case_grid(StudyFolder(study_dir).folder(c).path, options.ranks)
    jobs = read_jobs(study_dir)
    n = max([int(j.get("n", 0)) for j in jobs] + [0]) + 1
    sdir = slurm_dir(study_dir)
    (sdir / "logs").mkdir(parents=True, exist_ok=True)
    script = sdir / f"array_{n}.sh"
    table = sdir / f"cases_{n}.txt"
    atomic_write_text(table, cases_table(todo))
    atomic_write_text(script, render_script(
        study_dir, n, todo, partition=options.partition, time=options.time, ranks=options.ranks,
        max_parallel=options.max_parallel, sbatch_args=options.sbatch_arg, fresh=options.force,
        case_timeout=options.timeout, job_name=f"slitflow-{study.get('name', study_dir.name)}"))
    script.chmod(0o755)
    cmd = ["sbatch", "--parsable", str(script)]
    record.update(n=n, script=str(script), cases_file=str(table), submitted=now(),
                  command=cmd, args={"partition": options.partition, "time": options.time,
                                     "np": options.ranks, "max_parallel": options.max_parallel,
                                     "sbatch_args": list(options.sbatch_arg),
                                     "force": options.force,
                                     "retry_failed": options.retry_failed})
    if options.dry_run:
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
