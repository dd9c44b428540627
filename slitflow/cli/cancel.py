"""``slitflow cancel``: cancel a study's Slurm job-array tasks that are queued or running.

Cancelled tasks get SIGTERM from Slurm (then SIGKILL after ``KillWait``); the per-case runner
stops LIGGGHTS and leaves the case resumable, so ``slitflow run --backend slurm`` later
continues it from its last restart file.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from slitflow.runner import slurm


def add_parser(sub) -> None:
    p = sub.add_parser("cancel", help="cancel a study's queued and running Slurm tasks",
                       description="scancel the array tasks that `slitflow run --backend slurm` "
                                   "submitted for this study and that are still queued or "
                                   "running (recorded in STUDY/slurm/jobs.json).")
    p.add_argument("study_dir", type=Path, help="study folder")
    p.add_argument("--case", action="append", metavar="ID",
                   help="cancel only this case's task (repeat; shell-style patterns allowed)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    done = slurm.cancel(args.study_dir, args.case)
    if not done:
        print(f"{args.study_dir}: no queued or running Slurm task to cancel")
        return 0
    print(f"cancelled {len(done)} task(s): {' '.join(done)}")
    print("the cases resume from their last restart file on the next "
          "`slitflow run --backend slurm`")
    return 0
