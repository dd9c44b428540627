"""``slitflow run --backend slurm``: its options, and the submission it makes of them."""

from __future__ import annotations

import argparse

from slitflow.runner.slurm.submit import submit


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The Slurm-only options of ``slitflow run`` (the shared --np, --case, --filter,
    --retry-failed, --force, --timeout belong to the run parser)."""
    p.add_argument("--backend", choices=("local", "slurm"), default="local",
                   help="where to run: this machine (default) or a Slurm job array")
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


def run_args(args: argparse.Namespace) -> int:
    """``slitflow run --backend slurm``: submit and print what was done."""
    rec = submit(args.study_dir, cases=getattr(args, "case", None),
                 filters=getattr(args, "filter", None), partition=args.partition,
                 time=args.time, np=args.np, max_parallel=args.max_parallel,
                 sbatch_args=args.sbatch_arg, retry_failed=getattr(args, "retry_failed", False),
                 force=getattr(args, "force", False),
                 case_timeout=getattr(args, "timeout", None), dry_run=args.dry_run)
    for cid, why in rec.get("skipped", {}).items():
        print(f"  skip {cid}: {why}")
    if rec["cases"] and rec.get("cases_file"):
        print(f"{len(rec['cases'])} case(s): {', '.join(rec['cases'])}")
    print(rec["message"])
    return 0
