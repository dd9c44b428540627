"""Continuing a case from its last complete restart file with continuous outputs.

The deck writes ``restart/restart_<S>.bin`` every ``steps.restart`` steps and, at the same steps,
one row of ``restart/book.txt`` (``fix print``): step, time, passed mass and count, kinetic
energy and the halt clock (quiescent steps) at step S. The book is what makes a resume exact:

* ``fix massflow/mesh`` restarts its count at zero after ``read_restart`` (it keeps its mass),
  so the passed mass/count at S come from the book, not from the restart file;
* ``post/series.txt`` (and an inflow's ``post/inflow.txt``) keeps rows with step <= S
  (``fix print`` never prints at a run's first step, so the resumed run starts with the row
  after S), ``post/passed_particles.txt`` keeps
  its first ``passed_count(S)`` grains (rows are written, and flushed, in crossing order),
  dumps after S are deleted (they are recomputed; one file per frame, so S itself is simply
  overwritten);
* the halt clock at S is the one of the last chunk boundary <= S; when S is itself a boundary
  the check of step S is applied here (the deck prints the book row before it checks).

A restart file for which no book row exists (killed between the two writes), or which LIGGGHTS
cannot read (truncated by a kill mid-write), is not used; the previous one is.
"""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from pathlib import Path

from slitflow.folders import CASE_FILES, OUTPUT_DIRS, CaseFolder

BOOK = CASE_FILES["restart_book"]
SERIES = CASE_FILES["series"]
PASSED = CASE_FILES["passed_particles"]
INFLOW = CASE_FILES["inflow"]  # an inflow's insertion log: like the series, rows by step
_RESTART = re.compile(r"^restart_(\d+)\.bin$")
_DUMP = re.compile(r"^particles_(\d+)\.dump$")


@dataclass
class ResumePoint:
    step: int
    path: Path
    passed_mass: float
    passed_count: int
    ke: float
    quiet_steps: int


def _numeric_rows(path: Path) -> list[list[str]]:
    """Rows of a whitespace table whose first field is a number (headers, even repeated, and
    half-written last lines are skipped)."""
    rows = []
    try:
        text = path.read_text(errors="replace")
    except OSError:
        return rows
    lines = text.splitlines(keepends=True)
    for line in lines:
        if not line.endswith("\n"):
            break  # a row being written when the process died
        parts = line.split()
        if parts and re.match(r"^[-+]?\d", parts[0]):
            rows.append(parts)
    return rows


def read_book(case_dir: Path) -> dict[int, list[str]]:
    return {int(r[0]): r for r in _numeric_rows(Path(case_dir) / BOOK) if len(r) >= 6}


def restart_files(case_dir: Path) -> dict[int, Path]:
    out = {}
    for p in CaseFolder(case_dir).restarts():
        m = _RESTART.match(p.name)
        if m and p.stat().st_size > 0:
            out[int(m.group(1))] = p
    return out


def resume_points(case_dir: Path) -> list[ResumePoint]:
    """Usable restart points, newest first."""
    book = read_book(case_dir)
    points = []
    for step, path in sorted(restart_files(case_dir).items(), reverse=True):
        row = book.get(step)
        if row is None:
            continue
        points.append(ResumePoint(step, path, float(row[2]), int(round(float(row[3]))),
                                  float(row[4]), int(round(float(row[5])))))
    return points


def halt_clock(point: ResumePoint, chunk: int, halt_ke: float) -> int:
    """Quiescent steps to start the resumed run with (see the module docstring)."""
    if point.step > 0 and point.step % chunk == 0:
        return point.quiet_steps + chunk if point.ke < halt_ke else 0
    return point.quiet_steps


def _rewrite(path: Path, keep) -> None:
    """Rewrite a table keeping its first header line and the data rows ``keep`` accepts."""
    if not path.exists():
        return
    lines = path.read_text(errors="replace").splitlines(keepends=True)
    out, header = [], None
    for line in lines:
        if not line.endswith("\n"):
            break
        parts = line.split()
        if not parts:
            continue
        if not re.match(r"^[-+]?\d", parts[0]):
            if header is None:
                header = line
                out.append(line)
            continue
        if keep(parts):
            out.append(line)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(out))
    tmp.replace(path)


def truncate_to(case_dir: Path, point: ResumePoint) -> None:
    """Cut every output back to step ``point.step`` (see the module docstring)."""
    case_dir = Path(case_dir)
    s = point.step
    _rewrite(case_dir / SERIES, lambda r: int(r[0]) <= s)
    _rewrite(case_dir / INFLOW, lambda r: int(r[0]) <= s)
    _rewrite(case_dir / BOOK, lambda r: int(r[0]) <= s)
    n = [0]

    def first_n(_r):
        n[0] += 1
        return n[0] <= point.passed_count

    _rewrite(case_dir / PASSED, first_n)
    for p in CaseFolder(case_dir).dumps():
        m = _DUMP.match(p.name)
        if m and int(m.group(1)) > s:
            p.unlink()
    for step, p in restart_files(case_dir).items():
        if step > s:
            p.unlink()
    final = CaseFolder(case_dir).final_restart_path
    if final.exists():
        final.unlink()


def tidy_headers(case_dir: Path) -> None:
    """Drop the header lines ``fix print ... append`` and ``fix massflow/mesh ... append``
    write again at each resume, so a finished case's tables have exactly one header."""
    case_dir = Path(case_dir)
    for name in (SERIES, BOOK, PASSED, INFLOW):
        _rewrite(case_dir / name, lambda r: True)


def clean_outputs(case_dir: Path) -> None:
    """Remove everything a run writes, for a fresh start."""
    case_dir = Path(case_dir)
    folder = CaseFolder(case_dir)
    for sub in OUTPUT_DIRS:
        d = case_dir / sub
        if d.exists():
            shutil.rmtree(d)
        d.mkdir()
    for p in folder.logs():
        p.unlink()
    folder.file("run_log").unlink(missing_ok=True)
