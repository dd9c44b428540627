"""Reading a slitflow HDF5 file back: frames and the series/passed tables."""

from __future__ import annotations

import os
from collections.abc import Iterator

import h5py
import pandas as pd

from slitflow.io.frame import Frame
from slitflow.io.h5.particles import RowCache

__all__ = ["iter_h5_frames", "read_h5_table"]


def iter_h5_frames(path: str | os.PathLike) -> Iterator[Frame]:
    """Frames of a slitflow HDF5 file as :class:`~slitflow.io.dump.Frame` objects, step order.

    ``Frame.time`` is the physical time (NaN if unknown); vectors are split back into columns.
    """
    with h5py.File(path, "r") as h5:
        fr = h5["frames"]
        step, time = fr["step"][...], fr["time"][...]
        off, cnt, box = fr["offset"][...], fr["count"][...], fr["box"][...]
        cache = RowCache(h5)
        for k in range(len(step)):
            o, c = int(off[k]), int(cnt[k])
            cols = cache.columns(o, c)
            yield Frame(timestep=int(step[k]), natoms=c, box=box[k], columns=cols,
                        time=float(time[k]), source=str(path), line=0)


def read_h5_table(path: str | os.PathLike, name: str = "series") -> pd.DataFrame:
    """``/series`` or ``/passed`` of a slitflow HDF5 file as a DataFrame (file column order)."""
    with h5py.File(path, "r") as h5:
        g = h5[name]
        cols = g.attrs.get("columns", "").split()
        return pd.DataFrame({c: g[c][...] for c in cols})
