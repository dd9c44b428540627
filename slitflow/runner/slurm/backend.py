"""``slitflow run --backend slurm``: its options, and the backend that submits the plan."""

from __future__ import annotations

import argparse
from pathlib import Path

from slitflow.runner.backend import RunOptions
from slitflow.runner.plan import Plan
from slitflow.runner.slurm.submit import check_options, submit


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The Slurm-only options of ``slitflow run`` (the shared --np, --case, --filter,
    --retry-failed, --force, --timeout and --backend belong to the run parser)."""
    g = p.add_argument_group("Slurm backend (--backend slurm)")
    g.add_argument("--partition", help="Slurm partition (default: the cluster's default)")
    g.add_argument("--time", metavar="HH:MM:SS",
                   help="time limit per case (array task); a task over it resumes on the "
                        "next submission")
    g.add_argument("--max-parallel", type=int, metavar="M",
                   help="at most M array tasks at a time (the %%M throttle)")
    g.add_argument("--sbatch-arg", action="append", default=[], metavar="OPT",
                   help="extra sbatch option written into the script, e.g. "
                        "--sbatch-arg=--account=proj (repeat)")
    g.add_argument("--dry-run", action="store_true",
                   help="write the job script and cases file without submitting")


class SlurmBackend:
    """The planned cases as one job array; returns once Slurm has accepted it (exit 0)."""

    def check(self, options: RunOptions) -> None:
        check_options(options)

    def run(self, study_dir: Path, study: dict, planned: Plan, options: RunOptions) -> int:
        rec = submit(study_dir, study, planned, options)
        for cid, why in rec.get("skipped", {}).items():
            print(f"  skip {cid}: {why}")
        if rec["cases"] and rec.get("cases_file"):
            print(f"{len(rec['cases'])} case(s): {', '.join(rec['cases'])}")
        print(rec["message"])
        return 0
