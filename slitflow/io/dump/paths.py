"""Which files a dump argument means, and in which order.

What kind of file each one is, is told by its first bytes, not its name
(:func:`slitflow.io.formats.sniff`): LIGGGHTS writes whatever name the deck gives
(``dump.liggghts``, ``post/dump*.stl``, ``*.vtk``), copies get renamed, and a ``.gz`` may hold
any of them.
"""

from __future__ import annotations

import glob
import os
import re
from collections.abc import Iterable
from pathlib import Path

__all__ = ["resolve_dump_paths", "step_from_name", "rank_siblings"]

_GLOB_CHARS = re.compile(r"[*?\[]")
_INTS = re.compile(r"\d+")
_LAST_INT = re.compile(r"(\d+)(?!.*\d)")

def _name_key(path: str) -> tuple:
    """Sort key: the integers of the file name in order (step first, then e.g. an MPI rank)."""
    ints = tuple(int(m) for m in _INTS.findall(os.path.basename(path)))
    return (0, ints, path) if ints else (1, (), path)


def step_from_name(path: str | os.PathLike) -> int:
    """The step of a one-frame-per-file output (``dump*.stl``, ``x_*.vtk``): the last integer
    of the name before any MPI rank; 0 if the name has none."""
    m = _LAST_INT.search(os.path.basename(os.fspath(path)).split(".")[0]) or _LAST_INT.search(
        os.path.basename(os.fspath(path)))
    return int(m.group(1)) if m else 0


def rank_siblings(a: str, b: str) -> bool:
    """True if two file names differ only in one integer (``dump_100.0.txt``/``dump_100.1.txt``,
    the ``%`` of a ``dump`` line written by several MPI ranks)."""
    sa, sb = _INTS.split(os.path.basename(a)), _INTS.split(os.path.basename(b))
    ia, ib = _INTS.findall(os.path.basename(a)), _INTS.findall(os.path.basename(b))
    if sa != sb or len(ia) != len(ib) or len(ia) < 2 or os.path.dirname(a) != os.path.dirname(b):
        return False
    return sum(x != y for x, y in zip(ia, ib, strict=True)) == 1 and ia[:-1] == ib[:-1]


def resolve_dump_paths(paths: str | os.PathLike | Iterable[str | os.PathLike],
                       *, sort: bool = True) -> list[Path]:
    """Expand files and glob patterns into an ordered list of dump files.

    Why: ``particles_*.dump`` sorts lexically (``particles_10000`` before ``particles_2000``) in
    both the shell and :func:`glob.glob`, so files are ordered by the integers in their name
    (the timestep LIGGGHTS substitutes for ``*``, then the rank it substitutes for ``%``).
    ``dump custom/vtk`` also writes ``*_boundingBox_*`` files that a naive glob picks up; they
    are dropped.

    Raises :class:`FileNotFoundError` if a plain path does not exist or a pattern matches nothing.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    out: list[str] = []
    for p in paths:
        s = os.fspath(p)
        if _GLOB_CHARS.search(s) and not os.path.exists(s):
            hits = [h for h in glob.glob(s) if os.path.isfile(h)]
            if not hits:
                raise FileNotFoundError(f"no file matches {s!r}")
            out.extend(hits)
        elif os.path.isfile(s):
            out.append(s)
        else:
            raise FileNotFoundError(f"no such dump file: {s!r}")
    out = [p for p in dict.fromkeys(out) if "boundingBox" not in os.path.basename(p)]
    if sort:
        out.sort(key=_name_key)
    return [Path(p) for p in out]
