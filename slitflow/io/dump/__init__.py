"""LIGGGHTS/LAMMPS dumps: the streaming reader and what it is made of.

``reader`` (:class:`DumpReader`, :func:`iter_frames`; text dumps, and the one-frame-per-file
formats, legacy VTK and STL, by content), ``paths`` (which files a dump argument means, in
which order), ``scanner`` (header lines and the numeric block of a text frame), ``blocks`` (the
numeric block on a thread pool), ``numkernel`` (the compiled parser ``_numkernel.c``, pandas as
the fallback), ``columns`` (scaled and unwrapped coordinates, repeated columns), ``format``
(the registered format ``lammps``).
"""

from slitflow.io.dump.paths import resolve_dump_paths
from slitflow.io.dump.reader import INT_COLUMNS, DumpReader, Frame, iter_frames, read_frames

__all__ = ["INT_COLUMNS", "DumpReader", "Frame", "iter_frames", "read_frames",
           "resolve_dump_paths"]
