"""``slitflow cancel``'s work: ``scancel`` the study's array tasks that are queued or running.

Only jobs recorded in ``jobs.json`` are touched, never another study's or user's. A cancelled
task gets SIGTERM; its runner stops LIGGGHTS and leaves the case resumable, and the next
submission continues it from its last restart file.
"""

from __future__ import annotations

import fnmatch
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.folders import load_manifest
from slitflow.runner.slurm import client
from slitflow.runner.slurm.job_states import ACTIVE, query
from slitflow.runner.slurm.records import JOBS, read_jobs


def cancel(study_dir: Path, cases: list[str] | None = None) -> list[str]:
    """``scancel`` the study's array tasks that are still queued or running (only those of
    ``cases`` when given). Returns the task ids cancelled (``123_4``)."""
    study_dir = Path(study_dir)
    load_manifest(study_dir)
    jobs = [j for j in read_jobs(study_dir) if j.get("job_id")]
    if not jobs:
        raise SlitflowError(f"{study_dir}: no Slurm job recorded for this study "
                            f"(slurm/{JOBS}); a local `slitflow run` is stopped with Ctrl-C")
    client.tool("scancel")
    q = query(study_dir)
    if cases:
        unknown = [c for c in cases if not any(fnmatch.fnmatchcase(i, c) for i in q)]
        if unknown:
            raise SlitflowError(f"--case {', '.join(unknown)}: not submitted to Slurm")
    targets = [v["job"] for cid, v in q.items() if v["slurm_state"] in ACTIVE
               and (not cases or any(fnmatch.fnmatchcase(cid, c) for c in cases))]
    if not targets:
        return []
    if cases:
        res = client.run("scancel", *targets)
    else:  # whole arrays: also catches tasks squeue has not split out of a pending array yet
        res = client.run("scancel", *sorted({t.split("_")[0] for t in targets}))
    if res.returncode != 0:
        raise SlitflowError(f"scancel failed: {res.stderr.strip()}")
    return targets
