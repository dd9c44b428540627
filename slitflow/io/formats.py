"""Registry of frame readers and writers by format name (meshio style).

Why a registry: ``slitflow convert --to FORMAT`` and users' scripts pick a format by name, and a
new format (say ``.xyz`` or ``.lammpstrj`` to OVITO) is one module plus one
:func:`register_writer` call, without touching the CLI.

A *writer* is ``fn(dump_paths, out_dir, stem, timestep) -> (main_output_path, n_frames)`` or
``(main_output_path, n_frames, problems, notes)``: ``problems`` are the frames it skipped
(one line each, file and line first), ``notes`` what it changed (e.g. a repeated column dropped);
a *reader* is ``fn(path) -> Iterable[Frame]``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from slitflow.io.dump import Frame, iter_frames
from slitflow.io.errors import UnknownFormatError

Writer = Callable[[Sequence[Path], Path, str, "float | None"], tuple[Path, int]]
Reader = Callable[[str | os.PathLike], Iterable[Frame]]

__all__ = ["WRITERS", "READERS", "register_writer", "register_reader", "get_writer",
           "read_any"]

WRITERS: dict[str, Writer] = {}
READERS: dict[str, Reader] = {}  # by file extension, without the dot


def register_writer(name: str, fn: Writer) -> None:
    """Make ``fn`` available as ``slitflow convert --to name``."""
    WRITERS[name] = fn


def register_reader(ext: str, fn: Reader) -> None:
    """Read files ending in ``.ext`` with ``fn`` in :func:`read_any`."""
    READERS[ext.lstrip(".")] = fn


def get_writer(name: str) -> Writer:
    try:
        return WRITERS[name]
    except KeyError:
        raise UnknownFormatError(f"unknown output format {name!r} "
                                 f"(known: {', '.join(sorted(WRITERS))})") from None


def read_any(path: str | os.PathLike) -> Iterable[Frame]:
    """Frames of a slitflow HDF5 file (``.h5``) or, for any other name, a LIGGGHTS text dump."""
    ext = Path(path).suffix.lstrip(".")
    return READERS.get(ext, iter_frames)(path)


def _problem(e: dict) -> str:
    where = f"{e['path']}:{e['line']}" if e.get("line") is not None else e["path"]
    return f"{where}: {e['reason']}"


def _write_h5(paths: Sequence[Path], out: Path, stem: str, timestep: float | None):
    from slitflow.io.h5 import write_dump_h5

    res = write_dump_h5(paths, out / f"{stem}.h5", timestep=timestep, on_error="ignore")
    return res.path, res.n_frames, [_problem(e) for e in res.errors], res.notes


def _write_pvd(paths: Sequence[Path], out: Path, stem: str, timestep: float | None):
    from slitflow.io.vtk import write_pvd

    reader = iter_frames(paths, on_error="ignore")
    res = write_pvd(reader, out, timestep=timestep, name=stem)
    return res.pvd, res.n_steps, [str(e) for e in reader.errors], reader.notes


def _read_h5(path):
    from slitflow.io.h5 import iter_h5_frames

    return iter_h5_frames(path)


register_writer("h5", _write_h5)
register_writer("pvd", _write_pvd)
register_reader("h5", _read_h5)
register_reader("hdf5", _read_h5)
