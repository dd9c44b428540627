"""One HDF5 file per case (``<case>/case.h5``): parsed frames, series and parameters.

The layout is documented in ``docs/hdf5-layout.md``; in short::

    /                 attrs: format, version, timestep, time_source, flagged, errors (JSON),
                             case_json (JSON), and every case.json value flattened ("a.b.c")
    /frames/step      int64   (F)      LIGGGHTS step of each frame, increasing, unique
    /frames/time      float64 (F)      physical time = step * timestep (NaN if unknown)
    /frames/offset    int64   (F)      first row of the frame in /particles/*
    /frames/count     int64   (F)      number of particles in the frame (may be 0)
    /frames/box       float64 (F,3,2)  box lo/hi per axis
    /particles/id, type, radius, mass, ...      (N,)    one row per particle per frame
    /particles/position, velocity, omega, ...   (N, 3)
    /series/<column>  (S,)  post/series.txt  (fix print), step as int64
    /passed/<column>  (P,)  post/passed_particles.txt (fix massflow/mesh)
    /frames/source    int32   (F)      index into /sources of the file the frame came from
    /sources/path, size, mtime_ns, errors   one row per dump file (for incremental updates)

The code: :mod:`~slitflow.io.h5.write` (the writer, incremental and atomic),
:mod:`~slitflow.io.h5.groups` (the tables, ``/sources`` and the flat ``case.json`` it writes),
:mod:`~slitflow.io.h5.sources` (what changed since the last file),
:mod:`~slitflow.io.h5.particles` (the ``/particles`` datasets), :mod:`~slitflow.io.h5.read`
(the readers), :mod:`~slitflow.io.h5.layout` (names shared by all of them),
:mod:`~slitflow.io.h5.format` (the registered format ``h5``) and
:mod:`~slitflow.io.h5.metrics` (a study's ``metrics.h5``, a file of another layout).
"""

from __future__ import annotations

from slitflow.io.h5.groups import flatten_params
from slitflow.io.h5.layout import FORMAT, VERSION
from slitflow.io.h5.read import iter_h5_frames, read_h5_table
from slitflow.io.h5.write import H5Summary, write_case_h5, write_dump_h5

__all__ = [
    "FORMAT",
    "VERSION",
    "H5Summary",
    "write_case_h5",
    "write_dump_h5",
    "iter_h5_frames",
    "read_h5_table",
    "flatten_params",
]
