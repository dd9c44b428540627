"""slitflow's HDF5 file (``case.h5``, ``slitflow convert --to h5``) as a registered format
(:mod:`slitflow.io.formats`)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from slitflow.io.formats import Format, WriteResult, register_format
from slitflow.io.frame import Frame

__all__ = ["H5"]

#: The first eight bytes of every HDF5 file (HDF5 File Format Specification, "Format
#: Signature"; slitflow writes no user block, so it is at offset 0).
SIGNATURE = b"\x89HDF\r\n\x1a\n"


def _problem(e: dict) -> str:
    where = f"{e['path']}:{e['line']}" if e.get("line") is not None else e["path"]
    return f"{where}: {e['reason']}"


class H5(Format):
    """The frames, series and parameters of a case in one HDF5 file
    (``docs/hdf5-layout.md``)."""

    name = "h5"
    description = "slitflow HDF5 (case.h5)"
    suffixes = (".h5", ".hdf5")

    def can_open_head(self, head: bytes) -> bool:
        return head.startswith(SIGNATURE)

    def open(self, path: str | os.PathLike) -> Iterable[Frame]:
        from slitflow.io.h5.read import iter_h5_frames

        return iter_h5_frames(path)

    compressions = ("lzf", "gzip")

    def write(self, dumps: Sequence[Path], out_dir: Path, stem: str,
              timestep: float | None, compression: str | None = None) -> WriteResult:
        from slitflow.io.h5.write import write_dump_h5

        res = write_dump_h5(dumps, out_dir / f"{stem}.h5", timestep=timestep, on_error="ignore",
                            compression=compression)
        return WriteResult(res.path, res.n_frames, tuple(_problem(e) for e in res.errors),
                           tuple(res.notes))


register_format(H5())
