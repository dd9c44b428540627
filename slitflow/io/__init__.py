"""Reading and writing LIGGGHTS output: text dumps, time series, HDF5 and ParaView files.

Public API:

Dumps (:mod:`slitflow.io.dump`)
    :func:`iter_frames` (streaming, bounded memory), :func:`read_frames`, :class:`Frame`
    (``timestep``, ``natoms``, ``box``, ``columns`` as numpy arrays), :class:`DumpReader`
    (``.errors``), :func:`resolve_dump_paths` (globs, numeric order, no ``*_boundingBox_*``).
Series (:mod:`slitflow.io.series`)
    :func:`read_series` (``fix print``), :func:`read_passed` (``fix massflow/mesh file``).
HDF5 (:mod:`slitflow.io.h5`, layout in ``docs/hdf5-layout.md``)
    :func:`write_case_h5` (incremental, atomic), :func:`write_dump_h5`,
    :func:`iter_h5_frames`, :func:`read_h5_table`.
Study metrics (:mod:`slitflow.io.metrics_h5`)
    :func:`~slitflow.io.metrics_h5.write_metrics_h5` (``metrics.h5`` of ``slitflow report``).
ParaView (:mod:`slitflow.io.vtk`, ``docs/paraview.md``)
    :func:`write_case_pvd`, :func:`write_pvd`, :func:`write_vtp`, :func:`stl_to_vtp`.
Formats (:mod:`slitflow.io.formats`)
    :func:`read_any`, :func:`register_writer`, :func:`register_reader`.
Errors (:mod:`slitflow.io.errors`)
    :class:`DumpFormatError` (``path``, ``line``, ``reason``), :class:`SlitflowIOError`.

Example::

    from slitflow.io import iter_frames
    for fr in iter_frames("runs/s/theta30_Sr5/post/particles_*.dump"):
        print(fr.timestep, fr.natoms, fr["vx"].mean())
"""

from __future__ import annotations

from slitflow.io import dump
from slitflow.io.dump import DumpReader, Frame, iter_frames, read_frames, resolve_dump_paths
from slitflow.io.errors import DumpFormatError, SlitflowIOError, UnknownFormatError
from slitflow.io.formats import read_any, register_reader, register_writer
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
    "Frame",
    "H5Summary",
    "PvdSummary",
    "SlitflowIOError",
    "UnknownFormatError",
    "dump",
    "iter_frames",
    "iter_h5_frames",
    "read_any",
    "read_frames",
    "read_h5_table",
    "read_passed",
    "read_series",
    "register_reader",
    "register_writer",
    "resolve_dump_paths",
    "stl_to_vtp",
    "write_case_h5",
    "write_case_pvd",
    "write_dump_h5",
    "write_pvd",
    "write_vtp",
]
