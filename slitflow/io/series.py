"""Readers for the small LIGGGHTS text series: ``fix print`` output and ``fix massflow/mesh file``.

* ``post/series.txt`` (``fix print ... title "step time fx ..."``): first line holds the column
  names (a leading ``#`` is tolerated), then one row per print. After a restart the runner may
  append, so repeated header lines are skipped and a step printed twice keeps its *last* row.
* ``post/passed_particles.txt`` (``fix massflow/mesh ... file F writeTime``): first line
  ``# ID time  diameter x y z u v w  (ex ey ez, color)``, then one row per grain that crossed the
  gauge: ``id time diameter x y z vx vy vz`` (``time`` only with ``writeTime``).

Both are small (kB to a few MB), so they are read whole. A bad or truncated line (a run killed
while writing) raises :class:`~slitflow.io.errors.DumpFormatError` with file and line, or with
``on_error="warn"``/``"ignore"`` is skipped and listed in ``df.attrs["errors"]``.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.io.errors import DumpFormatError

__all__ = ["read_series", "read_passed", "PASSED_COLUMNS"]

#: Columns of ``post/passed_particles.txt`` (``writeTime``); without it ``time`` is absent.
PASSED_COLUMNS = ["id", "time", "diameter", "x", "y", "z", "vx", "vy", "vz"]


def _numeric_rows(path: Path, lines: list[tuple[int, str]], ncols: int | None, on_error: str,
                  errors: list[DumpFormatError]) -> np.ndarray:
    """Parse ``(line_no, text)`` rows of equal width; bad rows raise or are skipped."""
    if not lines:
        return np.empty((0, ncols or 0))
    if ncols is None:
        ncols = len(lines[0][1].split())
    flat = " ".join(t for _, t in lines).split()
    if len(flat) == len(lines) * ncols:
        try:
            return np.array(flat, dtype=float).reshape(len(lines), ncols)
        except ValueError:
            pass
    good = []
    for no, text in lines:
        toks = text.split()
        try:
            if len(toks) != ncols:
                raise ValueError(f"expected {ncols} values, found {len(toks)}")
            good.append([float(t) for t in toks])
        except ValueError as exc:
            err = DumpFormatError(path, no, f"{exc}: {text.strip()[:60]!r}")
            errors.append(err)
            if on_error == "raise":
                raise err from None
            if on_error == "warn":
                warnings.warn(str(err), UserWarning, stacklevel=4)
    return np.array(good, dtype=float).reshape(len(good), ncols)


def read_series(path: str | os.PathLike, *, on_error: str = "raise") -> pd.DataFrame:
    """Read a ``fix print`` series (``post/series.txt``) into a DataFrame sorted by ``step``.

    Parameters
    ----------
    path : path
        The series file.
    on_error : {"raise", "warn", "ignore"}
        A broken row: raise :class:`DumpFormatError` (file and line), or skip it and list it
        in ``df.attrs["errors"]``.

    Returns
    -------
    pandas.DataFrame
        One row per printed step; columns named by the first line (``time`` [s], ``fx`` [N],
        ``my`` [N m], ``passed_mass`` [kg], ...); extra values beyond the header are named
        ``col<k>``. ``step`` is ``int64``; a step printed twice (restart) keeps its last row.

    Examples
    --------
    >>> s = read_series("tests/data/liggghts_case/post/series.txt")
    >>> list(s.columns[:5]), int(s["step"].iloc[-1])
    (['step', 'time', 'fx', 'fy', 'fz'], 7000)
    """
    path = Path(path)
    raw = path.read_text(errors="replace").splitlines()
    if not raw:
        raise DumpFormatError(path, 1, "empty series file (no header line)")
    header = raw[0].lstrip("#").split()
    if not header or _is_number(header[0]):
        raise DumpFormatError(path, 1, f"first line is not a header: {raw[0][:60]!r}")
    rows = [(i + 1, ln) for i, ln in enumerate(raw[1:], start=1)
            if ln.strip() and not ln.lstrip().startswith("#") and ln.split() != header]
    errors: list[DumpFormatError] = []
    ncols = len(rows[0][1].split()) if rows else len(header)
    data = _numeric_rows(path, rows, max(ncols, len(header)) if rows else len(header),
                         on_error, errors)
    names = header + [f"col{k}" for k in range(len(header), data.shape[1])]
    df = pd.DataFrame(data, columns=names[: data.shape[1]])
    if "step" in df:
        df["step"] = df["step"].astype(np.int64)
        df = df.drop_duplicates("step", keep="last").sort_values("step", kind="stable")
        df = df.reset_index(drop=True)
    df.attrs["errors"] = [e.to_dict() for e in errors]
    df.attrs["source"] = str(path)
    return df


def read_passed(path: str | os.PathLike, *, on_error: str = "raise") -> pd.DataFrame:
    """Read the ``fix massflow/mesh ... file`` list of grains that crossed the gauge.

    Parameters
    ----------
    path : path
        The file (``post/passed_particles.txt``).
    on_error : {"raise", "warn", "ignore"}
        As for :func:`read_series`.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`PASSED_COLUMNS` (without ``time`` if the file was written without
        ``writeTime``); ``id`` is ``int64``; rows in crossing order.

    Examples
    --------
    >>> p = read_passed("tests/data/liggghts_case/post/passed_particles.txt")
    >>> len(p) > 0, "diameter" in p.columns
    (True, True)
    """
    path = Path(path)
    raw = path.read_text(errors="replace").splitlines()
    rows = [(i + 1, ln) for i, ln in enumerate(raw) if ln.strip() and not ln.startswith("#")]
    errors: list[DumpFormatError] = []
    ncols = len(rows[0][1].split()) if rows else len(PASSED_COLUMNS)
    if ncols not in (8, 9):
        err = DumpFormatError(path, rows[0][0], f"expected 8 or 9 columns, found {ncols}")
        if on_error == "raise":
            raise err
        errors.append(err)
        rows, ncols = [], 9
    data = _numeric_rows(path, rows, ncols, on_error, errors)
    names = PASSED_COLUMNS if ncols == 9 else [c for c in PASSED_COLUMNS if c != "time"]
    df = pd.DataFrame(data, columns=names)
    df["id"] = df["id"].astype(np.int64)
    df.attrs["errors"] = [e.to_dict() for e in errors]
    df.attrs["source"] = str(path)
    return df


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True
