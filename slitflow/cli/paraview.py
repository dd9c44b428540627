"""``slitflow paraview CASE [--screenshot FILE] [--time T] [--no-open]``.

Writes the ParaView state ``<case>/paraview/case_state.py`` next to ``case.pvd`` (writing the
``.pvd`` series first when it is missing or older than the newest dump), then either

* renders it headless with ``--screenshot FILE`` (pvpython under xvfb-run, at ``--time`` or
  at the last time), or
* opens ParaView's GUI on it when there is a display and the ``paraview`` binary, or else
  prints the command that opens it. Not opening is not an error: the state is the product.

A case without frames, a missing pvpython or xvfb-run: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
from pathlib import Path

from slitflow.folders import CASE_FILES
from slitflow.render.paraview.state import ParaViewError, pvd_times, render_tools

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``paraview`` subcommand (sets ``func=run``)."""
    p = subparsers.add_parser(
        "paraview",
        help="a ParaView state of a case; open it or render it",
        description="Write CASE/paraview/case_state.py, a ParaView Python state showing the "
                    "grains as spheres scaled by radius and coloured by speed, the barrier "
                    "and the time in seconds, and open ParaView with it when a display and "
                    "the paraview binary are there. --screenshot renders it headless with "
                    "pvpython under xvfb-run instead.")
    p.add_argument("case", type=Path, metavar="CASE", help="a case folder that has run")
    p.add_argument("--screenshot", type=Path, default=None, metavar="FILE",
                   help="render the state to this PNG (pvpython under xvfb-run) and exit")
    p.add_argument("--time", type=float, default=None, metavar="T",
                   help="time to show [s] (the nearest frame; default: the last frame)")
    p.add_argument("--size", type=int, nargs=2, default=None, metavar=("W", "H"),
                   help="picture size in pixels for --screenshot (default 1200 675)")
    p.add_argument("--no-open", action="store_true",
                   help="only write the state; print the command that opens it")
    p.set_defaults(func=run)
    return p


def _case_pvd(case: Path) -> Path:
    """``case.pvd``, (re)written when missing or older than the newest dump."""
    from slitflow.io import write_case_pvd
    from slitflow.io.errors import SlitflowIOError

    dumps = sorted(case.glob(CASE_FILES["dump"]))
    if not dumps:
        raise ParaViewError(f"{case}: no frames ({CASE_FILES['dump']} is empty): run the "
                            "case first")
    pvd = case / CASE_FILES["paraview"] / "case.pvd"
    newest = max(p.stat().st_mtime for p in dumps)
    if not pvd.is_file() or pvd.stat().st_mtime < newest:
        try:
            summary = write_case_pvd(case)
        except (OSError, ValueError) as exc:
            raise SlitflowIOError(f"{case}: cannot write {pvd.name}: {exc}") from None
        if summary.n_steps == 0:
            raise ParaViewError(f"{case}: no readable frame in {CASE_FILES['dump']}")
    return pvd


def _pick_time(times: list[float], wanted: float | None, pvd: Path) -> float:
    if not times:
        raise ParaViewError(f"{pvd}: no time steps")
    if wanted is None:
        return times[-1]
    span = times[-1] - times[0]
    slack = span / max(len(times) - 1, 1)
    if not times[0] - slack <= wanted <= times[-1] + slack:
        raise ParaViewError(f"--time {wanted:g}: the case has frames from {times[0]:g} to "
                            f"{times[-1]:g} s")
    return min(times, key=lambda t: abs(t - wanted))


def _open_gui(state: Path, no_open: bool) -> None:
    command = f"paraview --script={state}"
    gui = shutil.which("paraview")
    display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if no_open or not gui or not display:
        why = ("" if no_open else " (no display)" if not display
               else " (the paraview GUI is not installed: Debian package paraview)")
        print(f"open it with: {command}{why}")
        return
    from slitflow.render.paraview.state import pvpython_env

    proc = subprocess.Popen([gui, f"--script={state}"], cwd=state.parent, env=pvpython_env(),
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    print(f"opened ParaView (pid {proc.pid}): {command}")


def run(args: argparse.Namespace) -> int:
    """Run ``paraview``; returns the exit code (errors are raised as SlitflowError)."""
    from slitflow.render.paraview.state import SIZE, screenshot, write_state

    case = args.case
    if not (case / CASE_FILES["case_json"]).is_file():
        raise ParaViewError(f"{case}: not a case folder (no {CASE_FILES['case_json']})")
    size = tuple(args.size) if args.size else SIZE
    if args.size and not all(16 <= v <= 8192 for v in size):
        raise ParaViewError(f"--size {size[0]} {size[1]}: each must be 16 .. 8192 pixels")
    if args.screenshot is not None:
        render_tools()  # before any work: a missing tool is named at once
    pvd = _case_pvd(case)
    time = _pick_time(pvd_times(pvd), args.time, pvd)
    state = write_state(case, size)
    print(f"wrote {state}")
    if args.screenshot is None:
        _open_gui(state, args.no_open)
        return 0
    res = screenshot(state, args.screenshot, time, size)
    print(f"wrote {args.screenshot} (t = {res['time']:.4g} s, {size[0]}x{size[1]} px)")
    return 0
