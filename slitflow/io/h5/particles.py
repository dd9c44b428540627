"""The ``/particles`` datasets of ``case.h5``: appending frames, and reading them back.

Why this layout: frames have varying counts (grains are deleted), so the particle arrays of all
frames are concatenated and ``/frames/offset``/``count`` index them (CSR style) -- one big
chunked, compressed dataset per quantity instead of thousands of small ones, and frame ``k`` is
one slice. :class:`ParticleSink` appends in blocks of ~1 M rows; :class:`RowCache` reads them
back in the same blocks, for :func:`copy_frames` (the incremental update) and the readers.
"""

from __future__ import annotations

from collections.abc import Iterator

import h5py
import numpy as np

from slitflow.io.errors import DumpFormatError
from slitflow.io.h5.layout import CHUNK_ROWS, FLUSH_ROWS, dataset_plan

__all__ = ["ParticleSink", "RowCache", "copy_frames", "column_order"]


class ParticleSink:
    """Appends frames to the resizable ``/particles`` datasets, in blocks of ~1 M rows."""

    def __init__(self, h5: h5py.File, compression: str | None) -> None:
        self.g = h5.require_group("particles")
        self.compression = compression
        self.plan: dict[str, tuple[str, ...]] | None = None
        self.names: list[str] | None = None
        self.buf: dict[str, list[np.ndarray]] = {}
        self.rows = 0  # rows written to disk
        self.pending = 0  # rows in buf

    def _setup(self, names: list[str], dtypes: dict[str, np.dtype]) -> None:
        self.names = names
        self.plan = dataset_plan(names)
        self.g.attrs["columns"] = " ".join(names)
        for ds, cols in self.plan.items():
            dt = dtypes.get(cols[0], np.dtype(float))
            shape = (0, 3) if len(cols) == 3 else (0,)
            self.g.create_dataset(ds, shape=shape, maxshape=(None,) + shape[1:], dtype=dt,
                                  chunks=(CHUNK_ROWS,) + shape[1:],
                                  compression=self.compression,
                                  shuffle=self.compression is not None)
            self.g[ds].attrs["columns"] = " ".join(cols)
            self.buf[ds] = []

    def add_columns(self, cols: dict[str, np.ndarray], n: int, where: str) -> int:
        """Queue one frame's columns; returns its offset (row index)."""
        names = list(cols)
        if n == 0:  # an empty frame (a VTK file of 0 points carries no arrays at all)
            return self.rows + self.pending
        if self.plan is None:
            self._setup(names, {k: v.dtype for k, v in cols.items()})
        elif set(names) != set(self.names or []):
            raise DumpFormatError(where, None, f"columns {names} differ from the first frame's "
                                  f"{self.names}; one HDF5 file holds one column set")
        offset = self.rows + self.pending
        if n:
            for ds, src in self.plan.items():
                a = (np.column_stack([cols[c] for c in src]) if len(src) == 3 else cols[src[0]])
                self.buf[ds].append(a)
            self.pending += n
            if self.pending >= FLUSH_ROWS:
                self.flush()
        return offset

    def flush(self) -> None:
        if not self.pending or self.plan is None:
            return
        new = self.rows + self.pending
        for ds in self.plan:
            d = self.g[ds]
            d.resize(new, axis=0)
            parts = self.buf[ds]  # one frame of a million grains is a block by itself
            d[self.rows:new] = parts[0] if len(parts) == 1 else np.concatenate(parts)
            self.buf[ds] = []
        self.rows, self.pending = new, 0


class RowCache:
    """Reads ``/particles`` of a file in aligned blocks of ~1 M rows.

    Why: frames are read back in file order, a few hundred rows at a time; slicing a chunked,
    compressed dataset per frame decompresses the same chunk again and again (measured: slower
    than re-parsing the text). One block per dataset kept in memory makes it sequential.
    """

    def __init__(self, h5: h5py.File) -> None:
        self.parts = h5["particles"]
        self.order = column_order(h5)
        self.cols_of = {ds: self.parts[ds].attrs["columns"].split() for ds in self.parts}
        self.block: dict[str, tuple[int, np.ndarray]] = {}

    def rows(self, ds: str, o: int, c: int) -> np.ndarray:
        start, a = self.block.get(ds, (-1, None))
        if a is None or o < start or o + c > start + len(a):
            start = o
            a = self.parts[ds][o:max(o + c, o + FLUSH_ROWS)]
            self.block[ds] = (start, a)
        return a[o - start:o - start + c]

    def columns(self, o: int, c: int) -> dict[str, np.ndarray]:
        cols: dict[str, np.ndarray] = {}
        for ds, names in self.cols_of.items():
            a = self.rows(ds, o, c)
            if len(names) == 3:
                for j, nm in enumerate(names):
                    cols[nm] = np.ascontiguousarray(a[:, j])
            else:
                cols[names[0]] = a
        return {k: cols[k] for k in self.order if k in cols} | cols


def column_order(h5: h5py.File) -> list[str]:
    return str(h5["particles"].attrs.get("columns", "")).split()


def copy_frames(old: h5py.File, cache: RowCache, source: int
                ) -> Iterator[tuple[int, np.ndarray, dict[str, np.ndarray], int]]:
    """Frames that came from source ``source`` of a previous file: (step, box, columns, n)."""
    fr = old["frames"]
    src, off, cnt = fr["source"][...], fr["offset"][...], fr["count"][...]
    for k in np.flatnonzero(src == source):
        o, c = int(off[k]), int(cnt[k])
        yield int(fr["step"][k]), fr["box"][k], cache.columns(o, c), c
