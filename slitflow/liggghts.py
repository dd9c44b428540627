"""How slitflow invokes LIGGGHTS, and how it reads what LIGGGHTS says back.

Every LIGGGHTS process slitflow starts goes through this module: the binary lookup
(``$SLITFLOW_LIGGGHTS``), the command line (:func:`command`, with ``mpirun`` for ``np > 1``),
the blocking :func:`run` with its output captured to a file, and the reading of that output
(:func:`first_error`, :func:`halt_line`). The case runner streams the output itself for its
progress display but builds the same :func:`command`.

LIGGGHTS 3.8 can lose the message of an error that aborts a rank when stdout is a pipe or a
file, so it is run under ``stdbuf -o0`` (unbuffered) whenever ``stdbuf`` exists, and its own
log file is kept beside the captured output.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

from slitflow.errors import SlitflowError

BINARY_ENV = "SLITFLOW_LIGGGHTS"
#: Lines of captured output quoted by :class:`LiggghtsError` when no ``ERROR`` line explains it.
TAIL_LINES = 15
_ERROR = re.compile(r"^(ERROR.*|.*\bERROR( on proc \d+)?:.*)$", re.MULTILINE)
_HALT = re.compile(r"SLITFLOW_HALT reason=(\w+) step=(\d+) time=([-+0-9.eE]+)")


class LiggghtsError(SlitflowError, RuntimeError):
    """LIGGGHTS is missing, failed or ran out of time; the message quotes its first ``ERROR``
    line, or else the tail of its output."""


def binary() -> str | None:
    """Path of the LIGGGHTS executable (``$SLITFLOW_LIGGGHTS`` or ``liggghts`` on PATH)."""
    return shutil.which(os.environ.get(BINARY_ENV, "liggghts"))


def available() -> bool:
    """Whether :func:`binary` finds an executable."""
    return binary() is not None


def command(deck: str, log: str, variables: dict[str, str] | None = None,
            ranks: int = 1, mpirun_args: tuple[str, ...] = ()) -> list[str]:
    """The argument vector that runs ``deck`` (relative to the case folder) on ``ranks`` MPI
    ranks (``mpirun -np``; 1 runs LIGGGHTS directly)."""
    exe = binary()
    if exe is None:
        raise FileNotFoundError("liggghts not found: install the Debian package 'liggghts'")
    cmd = [exe, "-in", deck, "-log", log, "-echo", "none"]
    for k, v in (variables or {}).items():
        cmd += ["-var", k, str(v)]
    if ranks > 1:
        mpirun = shutil.which("mpirun")
        if mpirun is None:
            raise FileNotFoundError("mpirun not found: install the Debian package openmpi-bin")
        extra = ["--allow-run-as-root"] if os.geteuid() == 0 else []
        cmd = [mpirun, *extra, "--bind-to", "none", "--oversubscribe", "-np", str(ranks),
               *mpirun_args, *cmd]
    stdbuf = shutil.which("stdbuf")
    return [stdbuf, "-o0", "-e0", *cmd] if stdbuf else cmd


def run(deck: str, cwd: str | os.PathLike, log: str = "log.liggghts",
        variables: dict[str, str] | None = None, ranks: int = 1, timeout: float | None = None,
        output: str = "out.txt") -> str:
    """Run ``deck`` in ``cwd`` to its end and return everything LIGGGHTS printed.

    Standard output and error go to ``cwd/output`` as they are written (a file, not a pipe, so
    a run that hangs or dies still leaves its output behind), LIGGGHTS' own log to
    ``cwd/log``. A non-zero exit, an ``ERROR`` line in either, a missing binary or a run
    longer than ``timeout`` seconds raises :class:`LiggghtsError`.
    """
    cwd = Path(cwd)
    where = f"LIGGGHTS on {deck} in {cwd}"
    try:
        cmd = command(deck, log, variables, ranks=ranks)
    except FileNotFoundError as exc:
        raise LiggghtsError(f"{where}: {exc} (or set ${BINARY_ENV})") from None
    out_path = cwd / output
    try:
        with open(out_path, "w") as out:
            proc = subprocess.run(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise LiggghtsError(f"{where}: no end after {timeout:g} s\n"
                            f"{_tail(read_text(out_path))}") from None
    text = read_text(out_path)
    error = first_error(text) or first_error(read_text(cwd / log))
    if proc.returncode != 0 or error:
        detail = error or f"last lines of {output}:\n{_tail(text)}"
        raise LiggghtsError(f"{where} failed (exit code {proc.returncode}): {detail}")
    return text


def _tail(text: str) -> str:
    return "\n".join(text.strip().splitlines()[-TAIL_LINES:])


@lru_cache(maxsize=1)
def version() -> str:
    """The LIGGGHTS version line its binary prints (``not installed`` if there is none)."""
    exe = binary()
    if exe is None:
        return "not installed"
    try:
        out = subprocess.run([exe, "-h", "-log", "none"], capture_output=True, text=True,
                             timeout=20, stdin=subprocess.DEVNULL, cwd=tempfile.gettempdir())
    except (OSError, subprocess.TimeoutExpired):
        return "not installed"
    for line in (out.stdout + out.stderr).splitlines():
        if "LIGGGHTS" in line and ("Version" in line or "version" in line):
            return line.strip()
    return "unknown"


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
    """The text of ``path`` (undecodable bytes replaced), or ``""`` if it cannot be read."""
    try:
        return path.read_text(errors="replace")
    except OSError:
        return ""
