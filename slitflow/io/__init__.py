"""Reading and writing LIGGGHTS output: text dumps, time series, HDF5 and ParaView files.

One subpackage per file format, each registering itself (:mod:`slitflow.io.formats`):
``dump/`` (LIGGGHTS text dumps: the streaming reader), ``h5/`` (slitflow's HDF5 files),
``vtk/`` (ParaView's ``.pvd`` series; LIGGGHTS' legacy VTK and STL dumps). Shared by all:
:class:`Frame` (:mod:`slitflow.io.frame`) and the errors (:mod:`slitflow.io.errors`).

Public API:

Dumps (:mod:`slitflow.io.dump`)
    :func:`iter_frames` (streaming, bounded memory), :func:`read_frames`, :class:`Frame`
    (``timestep``, ``natoms``, ``box``, ``columns`` as numpy arrays), :class:`DumpReader`
    (``.errors``), :func:`resolve_dump_paths` (globs, numeric order, no ``*_boundingBox_*``).
Series (:mod:`slitflow.io.series`)
    :func:`read_series` (``fix print``), :func:`read_passed` (``fix massflow/mesh file``).
HDF5 (:mod:`slitflow.io.h5`, layout in ``docs/hdf5-layout.md``)
    :func:`write_case_h5` (incremental, atomic), :func:`write_dump_h5`,
    :func:`iter_h5_frames`, :func:`read_h5_table`; a study's ``metrics.h5``:
    :func:`~slitflow.io.h5.metrics.write_metrics_h5`.
ParaView (:mod:`slitflow.io.vtk`, ``docs/paraview.md``)
    :func:`write_case_pvd`, :func:`write_pvd`, :func:`write_vtp`, :func:`stl_to_vtp`.
Formats (:mod:`slitflow.io.formats`)
    :func:`read_any`, :func:`guess_format`, :func:`get_format`, :func:`register_format`,
    :class:`Format`, :class:`WriteResult`.
Errors (:mod:`slitflow.io.errors`)
    :class:`DumpFormatError` (``path``, ``line``, ``reason``), :class:`SlitflowIOError`.

Example::

    from slitflow.io import iter_frames
    for fr in iter_frames("runs/s/theta30_Sr5/post/particles_*.dump"):
        print(fr.timestep, fr.natoms, fr["vx"].mean())
"""

from __future__ import annotations

from slitflow.io import dump
from slitflow.io.dump import DumpReader, iter_frames, read_frames, resolve_dump_paths
from slitflow.io.errors import DumpFormatError, SlitflowIOError, UnknownFormatError
from slitflow.io.formats import (
    Format,
    WriteResult,
    get_format,
    guess_format,
    read_any,
    register_format,
)
from slitflow.io.frame import Frame
from slitflow.io.h5 import (
    H5Summary,
    iter_h5_frames,
    read_h5_table,
    write_case_h5,
    write_dump_h5,
)
from slitflow.io.series import read_passed, read_series
from slitflow.io.vtk import PvdSummary, stl_to_vtp, write_case_pvd, write_pvd, write_vtp

__all__ = [
    "DumpFormatError",
    "DumpReader",
    "Format",
    "Frame",
    "H5Summary",
    "PvdSummary",
    "SlitflowIOError",
    "UnknownFormatError",
    "WriteResult",
    "dump",
    "get_format",
    "guess_format",
    "iter_frames",
    "iter_h5_frames",
    "read_any",
    "read_frames",
    "read_h5_table",
    "read_passed",
    "read_series",
    "register_format",
    "resolve_dump_paths",
    "stl_to_vtp",
    "write_case_h5",
    "write_case_pvd",
    "write_dump_h5",
    "write_pvd",
    "write_vtp",
]
