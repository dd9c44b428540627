"""The local backend: run the selected cases of a study on this machine, ``jobs`` at a time.

Each worker is a thread supervising one LIGGGHTS process (its own process group) through
:func:`slitflow.runner.case_runner.run_case`; the computing is done by LIGGGHTS, so threads cost
nothing and a signal reaches one place: SIGTERM/SIGINT set one stop event, every worker kills
its LIGGGHTS group and records its case as ``pending``/``interrupted`` for the next run.

The study is locked and its cases planned by :func:`.backend.run_study`, as for every backend;
:class:`LocalBackend` runs the plan and prints progress and the summary.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from slitflow import liggghts, mpi_grid
from slitflow.errors import SlitflowError
from slitflow.folders import StudyFolder
from slitflow.runner.backend import Backend, RunOptions, register_backend
from slitflow.runner.case_runner import run_case
from slitflow.runner.cost import (
    case_minutes,
    longest_first,
    makespan,
    measured_minutes,
    with_work,
)
from slitflow.runner.plan import Plan
from slitflow.runner.progress import Progress, hms, say
from slitflow.runner.status import read_status


def cores() -> int:
    """The cores this process may use (its CPU affinity, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def run_pool(study_dir: Path, cases: list[dict], jobs: int, ranks: int = 1,
             timeout: float | None = None, force: bool = False, progress=None,
             stop: threading.Event | None = None, on_done=None) -> list[dict]:
    """Run ``cases`` ``jobs`` at a time; returns their final statuses (in ``cases`` order).
    ``on_done(case_entry)`` is called in the case's worker as soon as it is done."""
    stop = stop or threading.Event()

    def one(c):
        if stop.is_set():
            return read_status(StudyFolder(study_dir).folder(c).path) or {
                "id": c["id"], "state": "pending", "reason": "interrupted"}
        if progress:
            progress({"id": c["id"], "state": "running", "step": 0})
        st = run_case(StudyFolder(study_dir).folder(c).path, ranks=ranks, timeout=timeout,
                      progress_cb=progress, stop=stop, fresh=force)
        if on_done is not None and st.get("state") == "done":
            on_done(c)
        return st

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        return list(ex.map(one, cases))


@register_backend
class LocalBackend(Backend):
    """``slitflow run`` on this machine: the pool above, with live progress and a summary.

    Exit codes: 0 all done, 1 a case failed, 130 interrupted (run again to resume), 2 a case
    was refused because its folder may hold finished output (see :func:`.plan.plan`).
    """

    name = "local"
    description = "this machine, --jobs cases at a time"

    def check(self, options: RunOptions) -> None:
        if options.ranks < 1:
            raise SlitflowError("--np must be at least 1")
        if options.jobs is not None and options.jobs < 1:
            raise SlitflowError("--jobs must be at least 1")
        if liggghts.binary() is None:
            raise SlitflowError("liggghts not found: install the Debian package 'liggghts' "
                                f"(or set ${liggghts.BINARY_ENV})")

    def run(self, study_dir: Path, study: dict, planned: Plan, options: RunOptions) -> int:
        todo, skipped = planned
        jobs = options.jobs or max(1, cores() // options.ranks)
        measured = measured_minutes(options.archive)
        todo = with_work(todo, study_dir)
        for c in todo:  # a rank count no grid fits stops the run before any case starts
            mpi_grid.case_grid(StudyFolder(study_dir).folder(c).path, options.ranks)
        if options.order == "longest":
            todo = longest_first(todo, measured)
        if options.dry_run:
            return _dry_run(todo, skipped, jobs, measured)
        mode = "quiet" if options.quiet else "plain" if options.plain or not sys.stdout.isatty() \
            else "live"
        stop = threading.Event()
        signalled = []

        def handler(signum, _frame):
            signalled.append(signum)
            stop.set()
        old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT,
                                                       signal.SIGHUP)}
        try:
            prog = Progress([c["id"] for c in todo], mode=mode, interval=options.interval,
                            already={c["id"]: s for c, s in skipped})
            if mode != "quiet":
                name = study.get("name", study_dir)
                say(f"study {name}: {len(todo)} to run, {len(skipped)} skipped "
                    f"({', '.join(sorted({s for _, s in skipped}))})"
                    if skipped else f"study {name}: {len(todo)} to run")
                say(f"jobs {jobs}, {options.ranks} rank(s) per case")
            on_done = (_archiver(study_dir, options.archive, prog.note)
                       if options.update_archive else None)
            with prog:
                statuses = run_pool(study_dir, todo, jobs, ranks=options.ranks,
                                    timeout=options.timeout, force=options.force,
                                    progress=prog.update, stop=stop, on_done=on_done)
        finally:
            for s, h in old.items():
                signal.signal(s, h)
        return _summary(statuses, skipped, interrupted=bool(signalled))


def _archiver(study_dir: Path, archive: Path, note):
    """``on_done`` that archives the finished case into ``archive`` at once, so a run that is
    stopped later (or a machine that is lost) keeps it. A failed archive update is reported,
    not raised: the run goes on and ``slitflow archive`` can be run again by hand."""
    from slitflow.archive.write import archive_study

    def on_done(case: dict) -> None:
        cid = case["id"]
        try:
            s = archive_study(study_dir, archive, only=[cid])
            note(f"{cid} archived -> {archive} ({s.actions.get(cid, 'not listed')})")
        except (SlitflowError, OSError) as exc:
            note(f"{cid} NOT archived into {archive}: {exc}; run `slitflow archive "
                 f"{study_dir} --out {archive}` by hand")
    return on_done


def _dry_run(todo: list[dict], skipped: list[tuple[dict, str]], jobs: int,
              measured: dict[str, float]) -> int:
    """``run --dry-run``: the cases that would run, in start order, with their expected wall
    time, and the skipped ones by reason; nothing is run or written."""
    minutes = [case_minutes(c, measured) for c in todo]
    for c, m in zip(todo, minutes, strict=True):
        src = "measured" if c["id"] in measured else "estimated"
        say(f"would run {c['id']} (~{m:.1f} min, {src})")
    reasons = {}
    for _, why in skipped:
        reasons[why] = reasons.get(why, 0) + 1
    say(f"dry run: {len(todo)} to run, {len(skipped)} skipped"
        + (f" ({', '.join(f'{n} {w}' for w, n in sorted(reasons.items()))})" if reasons else "")
        + (f"; expected makespan {makespan(minutes, jobs):.0f} min on {jobs} lane(s)"
           if todo else ""))
    return 0


def _summary(statuses: list[dict], skipped: list[tuple[dict, str]], interrupted: bool) -> int:
    """Print the run's summary and failures; the exit code of ``slitflow run``."""
    n = {"done": 0, "failed": 0, "pending": 0}
    for st in statuses:
        n[st["state"]] = n.get(st["state"], 0) + 1
    wall = sum(st.get("wall_time_s", 0.0) or 0.0 for st in statuses)
    say(f"summary: {n['done']} done, {n['failed']} failed, {n['pending']} interrupted, "
        f"{len(skipped)} skipped; case wall time {hms(wall)}")
    for st in statuses:
        if st["state"] == "failed":
            say(f"  FAILED {st['id']} ({st['reason']}): {st.get('error')}")
    if interrupted or n["pending"]:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return 130
    if n["failed"]:
        return 1
    # a case refused because its status is unreadable while its output exists (see plan)
    return 2 if any(state == "unknown" for _, state in skipped) else 0
