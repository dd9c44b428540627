"""Reading and writing LIGGGHTS output: text dumps, time series, HDF5 and ParaView files.

Public API (all typed and documented in their modules):

* :func:`iter_frames`, :func:`read_frames`, :class:`Frame`, :class:`DumpReader`,
  :func:`resolve_dump_paths` -- streaming reader for LIGGGHTS text dumps (:mod:`.dump`).
* :class:`DumpFormatError` -- a broken dump, with file and line (:mod:`.errors`).
"""

from __future__ import annotations

from slitflow.io import dump
from slitflow.io.dump import DumpReader, Frame, iter_frames, read_frames, resolve_dump_paths
from slitflow.io.errors import DumpFormatError, SlitflowIOError, UnknownFormatError

__all__ = [
    "DumpFormatError",
    "DumpReader",
    "Frame",
    "SlitflowIOError",
    "UnknownFormatError",
    "dump",
    "iter_frames",
    "read_frames",
    "resolve_dump_paths",
]
