"""How slitflow invokes LIGGGHTS, and how it reads what LIGGGHTS says back.

LIGGGHTS 3.8 can lose the message of an error that aborts a rank when stdout is a pipe or a
file, so it is run under ``stdbuf -o0`` (unbuffered) whenever ``stdbuf`` exists, and its own
log file is kept beside the captured output.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

BINARY_ENV = "SLITFLOW_LIGGGHTS"
_ERROR = re.compile(r"^(ERROR.*|.*\bERROR( on proc \d+)?:.*)$", re.MULTILINE)
_HALT = re.compile(r"SLITFLOW_HALT reason=(\w+) step=(\d+) time=([-+0-9.eE]+)")


def binary() -> str | None:
    """Path of the LIGGGHTS executable (``$SLITFLOW_LIGGGHTS`` or ``liggghts`` on PATH)."""
    return shutil.which(os.environ.get(BINARY_ENV, "liggghts"))


def command(deck: str, log: str, variables: dict[str, str] | None = None,
            np: int = 1, mpirun_args: tuple[str, ...] = ()) -> list[str]:
    """The argument vector that runs ``deck`` (relative to the case folder)."""
    exe = binary()
    if exe is None:
        raise FileNotFoundError("liggghts not found: install the Debian package 'liggghts'")
    cmd = [exe, "-in", deck, "-log", log, "-echo", "none"]
    for k, v in (variables or {}).items():
        cmd += ["-var", k, str(v)]
    if np > 1:
        mpirun = shutil.which("mpirun")
        if mpirun is None:
            raise FileNotFoundError("mpirun not found: install the Debian package openmpi-bin")
        extra = ["--allow-run-as-root"] if os.geteuid() == 0 else []
        cmd = [mpirun, *extra, "--bind-to", "none", "--oversubscribe", "-np", str(np),
               *mpirun_args, *cmd]
    stdbuf = shutil.which("stdbuf")
    return [stdbuf, "-o0", "-e0", *cmd] if stdbuf else cmd


def first_error(text: str) -> str | None:
    """The first ``ERROR`` line LIGGGHTS printed, or None."""
    m = _ERROR.search(text)
    return m.group(0).strip() if m else None


def halt_line(text: str) -> dict | None:
    """The ``SLITFLOW_HALT`` line the deck prints when it stops: reason, step, time."""
    matches = list(_HALT.finditer(text))
    if not matches:
        return None
    m = matches[-1]
    return {"reason": m.group(1), "step": int(m.group(2)), "time": float(m.group(3))}


def read_text(path: Path) -> str:
    try:
        return path.read_text(errors="replace")
    except OSError:
        return ""
