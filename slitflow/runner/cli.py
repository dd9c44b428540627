"""``slitflow run``: run the cases of a prepared study (and the hidden ``run-case``)."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from pathlib import Path

from slitflow import liggghts
from slitflow.errors import SlitflowError
from slitflow.runner import case_runner
from slitflow.runner.local import run_pool
from slitflow.runner.lock import StudyLock
from slitflow.runner.plan import archived_cases, plan, select_cases
from slitflow.runner.progress import Progress, hms, say
from slitflow.runner.slurm import backend as slurm
from slitflow.runner.status import read_status
from slitflow.study.manifest import load_manifest


def cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def add_parser(sub) -> None:
    p = sub.add_parser(
        "run", help="run the cases of a prepared study with LIGGGHTS",
        description="Run every selected case of a study folder (resuming interrupted ones from "
                    "their last restart file); cases already done are skipped.")
    p.add_argument("study_dir", type=Path, help="study folder written by `slitflow prepare`")
    p.add_argument("--jobs", "-j", type=int, default=None,
                   help="cases at a time (default: cores / --np)")
    p.add_argument("--np", type=int, default=1, help="MPI ranks per case (default 1)")
    p.add_argument("--case", action="append", metavar="ID", help="run only this case (repeat)")
    p.add_argument("--filter", action="append", metavar="KEY=VALUE",
                   help="run only cases with this parameter, e.g. theta=30, Sr=6, closed=true")
    p.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    p.add_argument("--force", action="store_true",
                   help="run all selected cases again from the start, discarding their output")
    p.add_argument("--archive", type=Path, default=None, metavar="DIR",
                   help="skip the cases this archive (slitflow archive) holds as done")
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                   help="wall-time limit per case; a case over it is marked failed")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--plain", action="store_true",
                     help="plain text: one line per event and a summary every --interval s")
    out.add_argument("--quiet", "-q", action="store_true", help="print only the final summary")
    p.add_argument("--interval", type=float, default=30.0, metavar="SECONDS",
                   help="seconds between progress summaries with --plain (default 30)")
    slurm.add_arguments(p)  # --backend --partition --time --max-parallel --sbatch-arg --dry-run
    p.set_defaults(func=run)

    rc = sub.add_parser("run-case", help=argparse.SUPPRESS,
                        description="Run or resume one case folder (used by batch backends).")
    case_runner.add_arguments(rc)
    rc.add_argument("--skip-done", action="store_true",
                    help="exit 0 at once if the case is already done (batch tasks run again)")
    rc.set_defaults(func=run_case)


def run_case(args: argparse.Namespace) -> int:
    """``slitflow run-case``, what a batch task runs. With ``--skip-done`` a case that is
    already done is left alone, so that a job script submitted again redoes nothing."""
    if args.skip_done and not args.fresh:
        st = read_status(args.case_dir)
        if st and st["state"] == "done":
            print(f"slitflow: case {st.get('id') or args.case_dir.name} is already done")
            return 0
    return case_runner.main_args(args)


def run(args: argparse.Namespace) -> int:
    if args.backend == "slurm":
        if args.archive is not None:
            raise SlitflowError("--archive works with the local backend; with Slurm select the "
                            "missing cases with --case")
        return slurm.run_args(args)  # takes the study lock itself
    study_dir = args.study_dir
    study = load_manifest(study_dir)
    if args.np < 1:
        raise SlitflowError("--np must be at least 1")
    if args.jobs is not None and args.jobs < 1:
        raise SlitflowError("--jobs must be at least 1")
    if liggghts.binary() is None:
        raise SlitflowError("liggghts not found: install the Debian package 'liggghts' "
                        f"(or set ${liggghts.BINARY_ENV})")
    jobs = args.jobs or max(1, cores() // args.np)
    cases = select_cases(study, args.case, args.filter)
    if not cases:
        raise SlitflowError("no case matches the selection")
    archived = archived_cases(args.archive)
    with StudyLock(study_dir):
        todo, skipped = plan(study_dir, cases, args.retry_failed, args.force, archived)
        mode = "quiet" if args.quiet else "plain" if args.plain or not sys.stdout.isatty() \
            else "live"
        stop = threading.Event()
        signalled = []

        def handler(signum, _frame):
            signalled.append(signum)
            stop.set()
        old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT,
                                                       signal.SIGHUP)}
        try:
            prog = Progress([c["id"] for c in todo], mode=mode, interval=args.interval,
                            already={c["id"]: s for c, s in skipped})
            if mode != "quiet":
                say(f"study {study.get('name', study_dir)}: {len(todo)} to run, "
                      f"{len(skipped)} skipped ({', '.join(sorted({s for _, s in skipped}))})"
                      if skipped else f"study {study.get('name', study_dir)}: "
                                      f"{len(todo)} to run")
                say(f"jobs {jobs}, {args.np} rank(s) per case")
            with prog:
                statuses = run_pool(study_dir, todo, jobs, np=args.np, timeout=args.timeout,
                                    force=args.force, progress=prog.update, stop=stop)
        finally:
            for s, h in old.items():
                signal.signal(s, h)
    n = {"done": 0, "failed": 0, "pending": 0}
    for st in statuses:
        n[st["state"]] = n.get(st["state"], 0) + 1
    wall = sum(st.get("wall_time_s", 0.0) or 0.0 for st in statuses)
    say(f"summary: {n['done']} done, {n['failed']} failed, {n['pending']} interrupted, "
          f"{len(skipped)} skipped; case wall time {hms(wall)}")
    for st in statuses:
        if st["state"] == "failed":
            say(f"  FAILED {st['id']} ({st['reason']}): {st.get('error')}")
    if signalled or n["pending"]:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return 130
    if n["failed"]:
        return 1
    # a case refused because its status is unreadable while its output exists (see plan)
    return 2 if any(state == "unknown" for _, state in skipped) else 0
