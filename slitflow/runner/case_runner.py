"""Run one case folder with LIGGGHTS and leave it ``done``, ``failed`` or resumable ``pending``.

This is the per-case logic shared by every backend: the local pool (:mod:`.local`) calls
:func:`run_case` from worker threads, a Slurm array task will call it as
``slitflow run-case CASE_DIR``. Everything it knows is on disk in the case
folder (``case.json``, restart files, ``restart/book.txt``, ``status.json``), so any process on
any host can pick a case up where the last one stopped.

LIGGGHTS runs in its own session (process group): stopping a case kills the whole group, so
``mpirun`` and its ranks go too, and no orphan is left behind.
"""

from __future__ import annotations

import os
import queue
import re
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from slitflow import liggghts, mpi_grid
from slitflow.folders import CASE_FILES, CaseFolder, Derived, FolderError, rerun_refusal
from slitflow.folders.derived import StepCounts
from slitflow.runner import resume
from slitflow.runner.status import new_status, now, read_status, write_status
from slitflow.runner.thermo import Thermo

DECK = CASE_FILES["deck"]
RESUME_DECK = CASE_FILES["resume_deck"]
LOG = CASE_FILES["liggghts_log"]
RUN_LOG = CASE_FILES["run_log"]
TERM_GRACE = 5.0  # s between SIGTERM and SIGKILL of the LIGGGHTS process group
PROGRESS_EVERY = 2.0  # s of wall time between progress writes to status.json

ProgressCb = Callable[[dict], None]
_RESTART_READ = re.compile(r"restart file|read_restart|Invalid flag", re.IGNORECASE)


def _classify(error: str | None, text: str) -> str:
    blob = (error or "") + "\n" + text[-20000:]
    if re.search(r"lost atoms", blob, re.IGNORECASE):
        return "lost_atoms"
    if re.search(r"\bnan\b|non-numeric|inf\b", error or "", re.IGNORECASE) or re.search(
            r"^\s*\d+\s.*\b-?nan\b", text[-20000:], re.IGNORECASE | re.MULTILINE):
        return "nan"
    return "liggghts_error"


def kill_group(proc: subprocess.Popen, grace: float = TERM_GRACE) -> None:
    """SIGTERM the child's process group, then SIGKILL it if it has not gone after ``grace``."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def _reader(stream, q: queue.Queue) -> None:
    for line in iter(stream.readline, ""):
        q.put(line)
    q.put(None)


def _attempt(case_dir: Path, variables: dict, deck: str, ranks: int, thermo: Thermo,
             deadline: float | None, stop: threading.Event, progress_cb: ProgressCb | None,
             status: dict, log) -> tuple[int | None, str, str | None]:
    """One LIGGGHTS process. Returns (exit code or None, captured output, interruption)."""
    cmd = liggghts.command(deck, LOG, variables, ranks=ranks)
    log.write(f"# {now()} slitflow: {' '.join(cmd)}\n")
    log.flush()
    proc = subprocess.Popen(cmd, cwd=case_dir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, text=True, errors="replace",
                            start_new_session=True, bufsize=1)
    status["pid"] = proc.pid
    write_status(case_dir, status)
    q: queue.Queue = queue.Queue()
    threading.Thread(target=_reader, args=(proc.stdout, q), daemon=True).start()
    out: list[str] = []
    why = None
    last_cb = 0.0
    last_disk = time.monotonic()
    written_step = thermo.step
    try:
        while True:
            try:
                line = q.get(timeout=0.2)
            except queue.Empty:
                line = ""
            if line is None:
                break
            if line:
                out.append(line)
                log.write(line)
                if thermo.feed(line) and progress_cb and time.monotonic() - last_cb > 0.5:
                    last_cb = time.monotonic()
                    progress_cb(dict(thermo.snapshot(), id=status["id"], state="running"))
            if thermo.step != written_step and time.monotonic() - last_disk >= PROGRESS_EVERY:
                last_disk, written_step = time.monotonic(), thermo.step
                _write_progress(case_dir, status, thermo)
            if stop.is_set():
                why = "interrupted"
            elif deadline is not None and time.monotonic() > deadline:
                why = "timeout"
            if why:
                kill_group(proc)
                break
    finally:
        if proc.poll() is None and why is None:
            kill_group(proc)  # an exception in the supervisor: never leave LIGGGHTS running
        proc.wait()
        log.flush()
    if why is None and proc.returncode != 0 and (
            stop.is_set() or proc.returncode == -signal.SIGTERM):
        # a signal sent to the whole job (Slurm's time limit, scancel) may kill LIGGGHTS
        # before our own handler sets ``stop``: that is an interruption, resumable
        why = "interrupted"
    return proc.returncode, "".join(out), why


def _write_progress(case_dir: Path, status: dict, thermo: Thermo) -> None:
    """Where the running case stands, into ``status.json`` (atomically), so that
    ``slitflow status`` from any shell or host, and the Slurm backend, see it move."""
    snap = thermo.snapshot()
    status.update(step=snap["step"], sim_time=snap["sim_time"], target_step=snap["target_step"],
                  progress={"step": snap["step"], "sim_time": snap["sim_time"],
                            "target_time": snap["target_time"], "atoms": snap["atoms"],
                            "steps_per_s": round(snap["steps_per_s"], 3),
                            "eta_s": None if snap["eta_s"] is None else round(snap["eta_s"], 1),
                            "run_wall_s": round(time.monotonic() - thermo.t0, 1),
                            "updated": now()})
    try:
        write_status(case_dir, status)
    except OSError:
        pass  # a full or flaky disk must not stop the run; the final status is retried


@dataclass(frozen=True)
class _CaseInfo:
    """What the runner needs of ``case.json``."""

    id: str
    dt: float  # timestep [s]
    steps: StepCounts
    halt_ke: float  # [J]
    processor_grid: Mapping | None = None  # derived.processor_grid (run.processor_grid auto)


def _case_info(case_dir: Path) -> _CaseInfo:
    """What the runner needs of ``case.json``; :class:`FolderError` (one line) if unreadable."""
    folder = CaseFolder(case_dir)
    manifest = folder.case_json()
    derived = Derived.of(manifest)
    try:
        halt_ke = float(manifest["parameters"]["run"]["halt_ke"])
    except (KeyError, TypeError, ValueError):
        raise FolderError(folder.case_json_path,
                          "case.json: parameters.run.halt_ke is missing or not a number") from None
    return _CaseInfo(manifest["id"], float(derived.timestep), derived.steps, halt_ke,
                     derived.processor_grid)


@dataclass
class _Watch:
    """How one call of :func:`run_case` supervises its attempts: until ``deadline``
    (monotonic clock) or ``stop``, reporting to ``progress_cb`` and into ``status``, logging
    into ``log`` (``run.log``)."""

    ranks: int
    grid: tuple[dict[str, str], list[int]]  # the -var values and [Px, Py, Pz] of the grid
    deadline: float | None
    stop: threading.Event
    progress_cb: ProgressCb | None
    status: dict
    log: TextIO


@dataclass
class _Outcome:
    """How one LIGGGHTS attempt ended."""

    rc: int | None  # exit code (None if it never ran)
    out: str  # its captured output
    why: str | None  # "interrupted" or "timeout" when slitflow stopped it
    error: str | None  # LIGGGHTS' first ERROR line
    halt: dict | None  # the deck's SLITFLOW_HALT line
    thermo: Thermo
    attempt: dict  # its record in status["attempts"]


def run_case(case_dir: Path | str, ranks: int = 1, timeout: float | None = None,
             progress_cb: ProgressCb | None = None, stop: threading.Event | None = None,
             fresh: bool = False) -> dict:
    """Run (or resume) one case to its halt, and return its final status.

    Parameters
    ----------
    case_dir : path
        The case folder (``docs/case-folder.md``).
    ranks : int
        MPI ranks of LIGGGHTS (``mpirun -np``); 1 runs it directly.
    timeout : float, optional
        This call's wall-time limit [s]; the case is then ``failed``/``timeout``, resumable
        with ``--retry-failed``.
    progress_cb : callable, optional
        Called with a progress dict (step, atoms, rate, ...) as LIGGGHTS prints thermo lines.
    stop : threading.Event, optional
        Set from a signal handler: kills LIGGGHTS and leaves the case ``pending`` with reason
        ``interrupted``; the next call resumes it.
    fresh : bool
        Discard any earlier output and start from the packing.

    Returns
    -------
    dict
        The final ``status.json`` (``state`` done, failed or pending, ``reason``, ...).

    Notes
    -----
    The steps: read what the runner needs of ``case.json``, refuse a folder whose output may be
    finished, mark the case running, run attempts from the newest readable restart file
    (falling back past unreadable ones), and record how the last one ended.
    """
    case_dir = Path(case_dir).resolve()
    info = _case_info(case_dir)
    refusal = rerun_refusal(case_dir, force=fresh)
    if refusal:
        raise FolderError(CaseFolder(case_dir).status_path, refusal.split(": ", 1)[1])
    grid = mpi_grid.run_variables(info.processor_grid, ranks)
    status = _mark_running(case_dir, info, ranks, grid[1], fresh)
    t_start = time.monotonic()
    points = [] if fresh else resume.resume_points(case_dir)
    if not points:
        resume.clean_outputs(case_dir)
    with open(case_dir / RUN_LOG, "a") as log:
        watch = _Watch(ranks, grid, t_start + timeout if timeout else None,
                       stop or threading.Event(), progress_cb, status, log)
        outcome = _run_attempts(case_dir, info, points, watch)
    _record_end(case_dir, status, outcome, timeout, t_start, info.dt)
    write_status(case_dir, status)
    if progress_cb:
        progress_cb(dict(outcome.thermo.snapshot(), id=status["id"], state=status["state"],
                         reason=status["reason"]))
    return status


def _mark_running(case_dir: Path, info: _CaseInfo, ranks: int, grid: list[int],
                  fresh: bool) -> dict:
    """The case's status (afresh with ``fresh``), marked ``running`` on disk."""
    status = read_status(case_dir) or new_status(info.id)
    if fresh:
        status = new_status(info.id)
    status.update(state="running", reason=None, error=None, exit_code=None, started=now(),
                  finished=None, target_step=info.steps.end, np=ranks, grid=grid,
                  host=socket.gethostname())
    write_status(case_dir, status)
    return status


def _run_attempts(case_dir: Path, info: _CaseInfo, points: list, watch: _Watch) -> _Outcome:
    """Attempts from the newest resume point in ``points`` (or from the packing when there is
    none) until one ends otherwise than on a restart file LIGGGHTS cannot read (truncated by a
    kill): that file is set aside and the previous one tried, then a fresh start."""
    while True:
        point = points[0] if points else None
        outcome = _run_once(case_dir, info, point, watch)
        if point is None or not _unreadable_restart(outcome, point):
            return outcome
        outcome.attempt.update(result="bad_restart", error=outcome.error)
        watch.status["attempts"].append(outcome.attempt)
        watch.log.write(f"# slitflow: cannot read {point.path.name}, using an earlier one\n")
        point.path.rename(point.path.with_suffix(".bin.bad"))
        points = points[1:]
        if not points:
            resume.clean_outputs(case_dir)


def _deck_from(case_dir: Path, info: _CaseInfo, point,
               grid_vars: dict[str, str]) -> tuple[str, dict, int]:
    """(deck, LIGGGHTS variables, start step) of an attempt from the resume ``point``, or from
    the packing when it is None, on the processor grid of ``grid_vars``; resuming truncates
    the outputs to the point first."""
    if point is None:
        deck, variables, start = DECK, {}, 0
    else:
        resume.truncate_to(case_dir, point)
        quiet = resume.halt_clock(point, info.steps.chunk, info.halt_ke)
        deck, start = RESUME_DECK, point.step
        variables = {"restart_file": point.path.relative_to(case_dir).as_posix(),
                     "passed_mass0": repr(point.passed_mass),
                     "passed_count0": str(point.passed_count),
                     "quiet0": repr(quiet * info.dt)}
    variables.update(grid_vars)
    return deck, variables, start


def _keep_old_log(case_dir: Path) -> None:
    """``log.liggghts`` of the last attempt becomes ``log.liggghts.<n>``."""
    old_log = case_dir / LOG
    if old_log.exists():
        n = len(list(case_dir.glob(LOG + ".*"))) + 1
        old_log.rename(case_dir / f"{LOG}.{n}")


def _run_once(case_dir: Path, info: _CaseInfo, point, watch: _Watch) -> _Outcome:
    """One attempt, from ``point`` (None: from the packing), recorded in ``watch.status``."""
    deck, variables, start = _deck_from(case_dir, info, point, watch.grid[0])
    _keep_old_log(case_dir)
    thermo = Thermo(start, info.steps.end, info.dt)
    attempt = {"started": now(), "mode": "resume" if point else "fresh",
               "from_step": start, "np": watch.ranks, "grid": watch.grid[1],
               "host": socket.gethostname()}
    t0 = time.monotonic()
    rc, out, why = _attempt(case_dir, variables, deck, watch.ranks, thermo, watch.deadline,
                            watch.stop, watch.progress_cb, watch.status, watch.log)
    text = out + "\n" + liggghts.read_text(case_dir / LOG)
    attempt.update(finished=now(), wall_time_s=round(time.monotonic() - t0, 3),
                   exit_code=rc, to_step=thermo.step)
    watch.status.pop("pid", None)
    if point is not None:
        watch.status["restarts"] = watch.status.get("restarts", 0) + 1
    return _Outcome(rc, out, why, liggghts.first_error(out) or liggghts.first_error(text),
                    liggghts.halt_line(out), thermo, attempt)


def _unreadable_restart(o: _Outcome, point) -> bool:
    """The attempt from ``point`` failed at once because LIGGGHTS could not read its restart
    file (not stopped by slitflow, no halt, no step made)."""
    return (o.why is None and o.halt is None and o.thermo.step <= point.step
            and bool(o.error) and bool(_RESTART_READ.search(o.error)))


def _record_end(case_dir: Path, status: dict, o: _Outcome, timeout: float | None,
                t_start: float, dt: float) -> None:
    """Put how the last attempt ended into ``status``: ``pending`` (interrupted), ``done``
    (halted cleanly) or ``failed`` with the reason."""
    status.pop("progress", None)
    status["wall_time_s"] = round(status.get("wall_time_s", 0.0) + time.monotonic() - t_start, 3)
    status.update(finished=now(), exit_code=o.rc, step=o.thermo.step,
                  sim_time=o.thermo.step * dt)
    if o.why == "interrupted":
        status.update(state="pending", reason="interrupted")
    elif o.why == "timeout":
        status.update(state="failed", reason="timeout",
                      error=f"wall-time limit of {timeout:g} s reached")
    elif o.rc == 0 and o.halt is not None and o.error is None:
        resume.tidy_headers(case_dir)
        status.update(state="done", reason=o.halt["reason"], step=o.halt["step"],
                      sim_time=o.halt["time"])
    else:
        status["state"] = "failed"
        if o.error:
            status.update(reason=_classify(o.error, o.out), error=o.error)
        elif o.rc is not None and o.rc < 0:
            status.update(reason="killed", error=f"liggghts killed by signal {-o.rc}")
        else:
            status.update(reason="liggghts_error",
                          error=f"liggghts exited with code {o.rc} without SLITFLOW_HALT")
    o.attempt.update(result=status["state"], reason=status["reason"])
    status["attempts"].append(o.attempt)


def install_stop_handlers(stop: threading.Event) -> None:
    """SIGTERM/SIGINT/SIGHUP set ``stop`` instead of killing the supervisor outright, so that
    it can stop LIGGGHTS and record the case as interrupted."""
    def handler(signum, _frame):
        stop.set()
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, handler)
