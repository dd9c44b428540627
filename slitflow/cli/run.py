"""``slitflow run``: run the cases of a prepared study (and the hidden ``run-case``)."""

from __future__ import annotations

import argparse
import threading
from pathlib import Path

from slitflow.runner import case_runner
from slitflow.runner.backend import BACKENDS, RunOptions, run_study
from slitflow.runner.status import read_status


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run", help="run the cases of a prepared study with LIGGGHTS",
        description="Run every selected case of a study folder (resuming interrupted ones from "
                    "their last restart file); cases already done are skipped.")
    p.add_argument("study_dir", type=Path, help="study folder written by `slitflow prepare`")
    p.add_argument("--jobs", "-j", type=int, default=None,
                   help="cases at a time (default: cores / --np)")
    p.add_argument("--np", dest="ranks", type=int, default=1,
                   help="MPI ranks per case (default 1)")
    p.add_argument("--case", action="append", metavar="ID", help="run only this case (repeat)")
    p.add_argument("--filter", action="append", metavar="KEY=VALUE",
                   help="run only cases with this parameter, e.g. theta=30, Sr=6, closed=true")
    p.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    p.add_argument("--force", action="store_true",
                   help="run all selected cases again from the start, discarding their output")
    p.add_argument("--archive", type=Path, default=None, metavar="DIR",
                   help="skip the cases this archive (slitflow archive) holds as done")
    p.add_argument("--update-archive", action="store_true",
                   help="with --archive: archive each case into DIR as soon as it is done "
                        "(DIR is created if needed; local backend)")
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                   help="wall-time limit per case; a case over it is marked failed")
    p.add_argument("--order", choices=("longest", "study"), default="longest",
                   help="start order: expected wall time, longest first (default; measured "
                        "times from --archive, else a regime model), or study order")
    p.add_argument("--dry-run", action="store_true",
                   help="list the cases that would run, in start order, and run nothing "
                        "(Slurm: write the job script and cases file without submitting)")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--plain", action="store_true",
                     help="plain text: one line per event and a summary every --interval s")
    out.add_argument("--quiet", "-q", action="store_true", help="print only the final summary")
    p.add_argument("--interval", type=float, default=30.0, metavar="SECONDS",
                   help="seconds between progress summaries with --plain (default 30)")
    p.add_argument("--backend", choices=BACKENDS.names(), default="local",
                   help="where to run: " + "; ".join(f"{n}: {b.description}"
                                                     for n, b in BACKENDS.items())
                   + " (default local)")
    _add_slurm_arguments(p)
    p.set_defaults(func=run)

    rc = sub.add_parser("run-case", help=argparse.SUPPRESS,
                        description="Run or resume one case folder (used by batch backends).")
    rc.add_argument("case_dir", type=Path, help="case folder (holds case.json)")
    rc.add_argument("--np", dest="ranks", type=int, default=1, help="MPI ranks (default 1)")
    rc.add_argument("--timeout", type=float, default=None, help="wall-time limit [s]")
    rc.add_argument("--fresh", action="store_true", help="discard earlier output")
    rc.add_argument("--skip-done", action="store_true",
                    help="exit 0 at once if the case is already done (batch tasks run again)")
    rc.set_defaults(func=run_case)


def _add_slurm_arguments(p: argparse.ArgumentParser) -> None:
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


def run_case(args: argparse.Namespace) -> int:
    """``slitflow run-case``, what a batch task runs: run or resume one case folder; exit 0
    done, 1 failed, 3 interrupted (resumable), 2 refused (unreadable case.json, or unreadable
    status.json next to existing output). With ``--skip-done`` a case that is already done is
    left alone, so that a job script submitted again redoes nothing."""
    if args.skip_done and not args.fresh:
        st = read_status(args.case_dir)
        if st and st["state"] == "done":
            print(f"slitflow: case {st.get('id') or args.case_dir.name} is already done")
            return 0
    stop = threading.Event()
    case_runner.install_stop_handlers(stop)
    st = case_runner.run_case(args.case_dir, ranks=args.ranks, timeout=args.timeout, stop=stop,
                              fresh=args.fresh)
    print(f"{st['id']}: {st['state']} ({st['reason']})"
          + (f": {st['error']}" if st.get("error") else ""))
    return {"done": 0, "failed": 1}.get(st["state"], 3)


def run(args: argparse.Namespace) -> int:
    backend = BACKENDS[args.backend]()
    return run_study(args.study_dir, backend, RunOptions.from_namespace(args))
