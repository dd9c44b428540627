"""The LIGGGHTS/LAMMPS text dump as a registered format (:mod:`slitflow.io.formats`)."""

from __future__ import annotations

import os
from collections.abc import Iterable

from slitflow.io.formats import Format, register_format
from slitflow.io.frame import Frame

__all__ = ["LammpsDump"]


class LammpsDump(Format):
    """``dump custom`` / ``dump atom`` text, one or many frames per file, plain or gzip: a
    file whose first word is ``ITEM:``. Read only (slitflow writes HDF5 and ParaView)."""

    name = "lammps"
    description = "LIGGGHTS/LAMMPS text dump (dump custom, dump atom)"
    suffixes = (".dump", ".txt", ".liggghts", ".gz")

    def can_open_head(self, head: bytes) -> bool:
        return head.lstrip()[:64].startswith(b"ITEM:")

    def open(self, path: str | os.PathLike) -> Iterable[Frame]:
        from slitflow.io.dump.reader import iter_frames

        return iter_frames(path)


register_format(LammpsDump())
