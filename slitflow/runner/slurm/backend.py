"""``slitflow run --backend slurm``: the backend that submits the plan as one job array."""

from __future__ import annotations

from pathlib import Path

from slitflow.runner.backend import Backend, RunOptions, register_backend
from slitflow.runner.plan import Plan
from slitflow.runner.slurm.submit import check_options, submit


@register_backend
class SlurmBackend(Backend):
    """The planned cases as one job array; returns once Slurm has accepted it (exit 0)."""

    name = "slurm"
    description = "a Slurm job array, one task per case"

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
