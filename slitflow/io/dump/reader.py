"""Streaming reader for LIGGGHTS/LAMMPS dumps: :class:`DumpReader`, :func:`iter_frames`.

A text dump is a sequence of frames::

    ITEM: TIMESTEP
    2000
    ITEM: NUMBER OF ATOMS
    380
    ITEM: BOX BOUNDS ff ff ff
    0 3
    0 2.1
    0 1.35
    ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius mass
    1 1 0.181568 0.149999 ...

What it reads (``docs/dump-formats.md`` has the table of LIGGGHTS' own example decks):

* ``dump custom`` and ``dump atom``, columns in any order, a trailing space on every line, a
  column listed twice (the first is kept; the reader says so once, in :attr:`DumpReader.notes`),
  ``f_name[1]``/``c_name`` columns, scaled and unwrapped coordinates (``xs``, ``xu``, ``xsu``:
  ``x y z`` are added, see :mod:`slitflow.io.dump.columns`), zero-atom frames and counts that
  change;
* one file per frame or all frames in one file, gzip-compressed (``.gz``) or not;
* one file per MPI rank and step (the ``%`` of a dump line): frames of the same step in files
  whose names differ only in the rank are merged into one;
* ``dump custom/vtk``, ``mesh/vtk``, ``mesh/gran/VTK`` and ``mesh/stl`` files, and any other
  format registered as one frame per file (:mod:`slitflow.io.formats`; the file's first bytes
  say which, :func:`slitflow.io.formats.sniff`).

Why it is built this way
------------------------
* **Bounded memory.** Text files are memory-mapped and consumed pages handed back to the kernel
  (:mod:`slitflow.io.dump.scanner`); only the frames being parsed are held
  (``tests/test_io_dump.py::test_memory_stays_bounded``).
* **Speed.** Header lines are handled in Python (a few per frame); the numeric block of a frame
  -- nearly all bytes of the file -- is parsed on a small thread pool (big frames in pieces of
  4 MB, small frames batched into ~1 MB jobs) by a compiled kernel or pandas
  (:mod:`slitflow.io.dump.blocks`). Whole-file figures: ``benchmarks/bench_dump_parser.py``.
* **Corrupt files.** Frames before a broken one are always yielded first. With
  ``on_error="raise"`` the error is then raised; with ``"warn"``/``"ignore"`` it is recorded in
  :attr:`DumpReader.errors` (file, line, reason), the reader skips to the next
  ``ITEM: TIMESTEP`` (or the next file) and goes on, so the frames after it are kept too.
"""

from __future__ import annotations

import os
import warnings
from collections import deque
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from slitflow.io.dump.blocks import int_indices, parse_batch, parse_part, split_block
from slitflow.io.dump.columns import dedupe, positions
from slitflow.io.dump.paths import resolve_dump_paths
from slitflow.io.dump.ranks import merge_ranks
from slitflow.io.dump.scanner import FileScanner, open_raw, read_header
from slitflow.io.errors import DumpFormatError
from slitflow.io.formats import Format, sniff
from slitflow.io.frame import INT_COLUMNS, Frame

__all__ = [
    "Frame",
    "DumpReader",
    "iter_frames",
    "read_frames",
    "resolve_dump_paths",
    "INT_COLUMNS",
]

OnError = Literal["raise", "warn", "ignore"]

_CHUNK = 16 << 20  # bytes read at a time
_PART = 4 << 20  # numeric block piece handed to one worker
_RELEASE = 32 << 20  # give consumed mmap pages back every this many bytes
#: Use the compiled kernel of :mod:`slitflow.io.dump.numkernel` when it is installed (else pandas).
USE_C_KERNEL = True
_BATCH = 1 << 20  # small frames are parsed together in jobs of about this size
_MAX_BATCH = 256
_MAX_WHOLE = 1 << 30  # VTK/STL files are read whole; refuse anything bigger


@dataclass
class _Pending:
    """A frame cut out of the file whose numeric block is being parsed by the pool."""

    meta: dict
    names: list[str]
    parts: list[Future] = field(default_factory=list)
    batch: tuple[Future, int] | None = None  # (job, index) when parsed with other frames
    error: DumpFormatError | None = None
    weight: int = 0  # parse jobs this frame accounts for in the in-flight limit
    frame: Frame | None = None  # already complete (VTK/STL files)


class DumpReader:
    """Iterable over the frames of one or more LIGGGHTS dumps (text, gzip, VTK or STL).

    Parameters
    ----------
    paths:
        A file, a glob pattern (``"post/particles_*.dump"``) or a sequence of them. Files are
        read one after the other, ordered by the timestep in their name (see
        :func:`resolve_dump_paths`); each file may hold any number of frames.
    on_error:
        ``"raise"`` (default): yield every good frame, then raise the first
        :class:`DumpFormatError`. ``"warn"``: emit a :class:`UserWarning`, record the error in
        :attr:`errors`, skip to the next frame and go on. ``"ignore"``: like ``"warn"`` silently.
    columns:
        Only keep these columns (all by default). Missing names raise ``KeyError``.
    threads:
        Worker threads for the numeric blocks (default: up to 2, the CPU count).
    sort:
        Order files by the timestep in their names (default ``True``).
    chunk_size, mmap:
        Files are memory-mapped; with ``mmap=False`` (or if mapping fails) they are read in
        chunks of ``chunk_size`` bytes instead.

    Iterating twice re-reads the files. :attr:`errors` is reset at the start of each pass.
    """

    def __init__(self, paths, *, on_error: OnError = "raise",
                 columns: Sequence[str] | None = None, threads: int | None = None,
                 sort: bool = True, chunk_size: int = _CHUNK, mmap: bool = True) -> None:
        if on_error not in ("raise", "warn", "ignore"):
            raise ValueError(f"on_error must be 'raise', 'warn' or 'ignore', not {on_error!r}")
        self.paths: list[Path] = resolve_dump_paths(paths, sort=sort)
        self.on_error = on_error
        self.columns = list(columns) if columns is not None else None
        self.threads = threads or max(1, min(2, os.cpu_count() or 1))
        self.chunk_size = chunk_size
        self.use_mmap = mmap
        #: Errors met in the last pass (``on_error="warn"``/``"ignore"``; or the raised one).
        self.errors: list[DumpFormatError] = []
        #: Things the reader changed and says once per pass (e.g. a column listed twice).
        self.notes: list[str] = []
        self._inflight = 0

    def __iter__(self) -> Iterator[Frame]:
        return merge_ranks(self._frames())

    def _frames(self) -> Iterator[Frame]:
        self.errors = []
        self.notes = []
        limit = 4 * self.threads  # parse jobs in flight: bounds memory
        with ThreadPoolExecutor(self.threads, thread_name_prefix="slitflow-dump") as pool:
            pending: deque[_Pending] = deque()
            batch: list[tuple[_Pending, bytes, int]] = []
            size = 0
            try:
                for path in self.paths:
                    for item, block, line0 in self._cut(path):
                        small = (item.error is None and item.frame is None
                                 and len(block) < _BATCH)
                        if batch and (not small or batch[0][0].names != item.names):
                            self._submit_batch(pool, batch, pending)
                            batch, size = [], 0
                        if item.frame is not None:  # read whole already (VTK, STL)
                            item.weight = 1
                            pending.append(item)
                            self._inflight += 1
                        elif small:
                            batch.append((item, block, line0))
                            size += len(block)
                            if size >= _BATCH or len(batch) >= _MAX_BATCH:
                                self._submit_batch(pool, batch, pending)
                                batch, size = [], 0
                        else:
                            if item.error is None:
                                for piece, n, off in split_block(block, item.meta["natoms"],
                                                                 _PART):
                                    item.parts.append(pool.submit(
                                        parse_part, piece, n, len(item.names),
                                        item.meta["source"], line0 + off,
                                        int_indices(item.names, INT_COLUMNS), USE_C_KERNEL))
                            item.weight = len(item.parts)
                            pending.append(item)
                            self._inflight += item.weight
                        while pending and self._inflight > limit:
                            frame = self._finish(pending.popleft())
                            if frame is not None:
                                yield frame
                if batch:
                    self._submit_batch(pool, batch, pending)
                while pending:
                    frame = self._finish(pending.popleft())
                    if frame is not None:
                        yield frame
            finally:
                for p in pending:
                    for fut in p.parts:
                        fut.cancel()
                    if p.batch is not None:
                        p.batch[0].cancel()
                self._inflight = 0

    def _submit_batch(self, pool: ThreadPoolExecutor, batch: list[tuple[_Pending, bytes, int]],
                      pending: deque[_Pending]) -> None:
        """One parse job for several small frames: pandas' per-call cost (~1 ms) is paid once."""
        ncols = len(batch[0][0].names)
        if len(batch) == 1:
            item, block, line0 = batch[0]
            item.parts = [pool.submit(parse_part, block, item.meta["natoms"], ncols,
                                      item.meta["source"], line0,
                                      int_indices(item.names, INT_COLUMNS), USE_C_KERNEL)]
        else:
            fut = pool.submit(parse_batch, [b for _, b, _ in batch],
                              [it.meta["natoms"] for it, _, _ in batch], ncols,
                              [it.meta["source"] for it, _, _ in batch],
                              [ln for _, _, ln in batch],
                              int_indices(batch[0][0].names, INT_COLUMNS), USE_C_KERNEL)
            for k, (item, _, _) in enumerate(batch):
                item.batch = (fut, k)
        batch[-1][0].weight = 1
        self._inflight += 1
        pending.extend(it for it, _, _ in batch)

    def _handle(self, err: DumpFormatError) -> None:
        self.errors.append(err)
        if self.on_error == "raise":
            raise err
        if self.on_error == "warn":
            warnings.warn(str(err), UserWarning, stacklevel=3)

    def _note(self, text: str) -> None:
        if text not in self.notes:
            self.notes.append(text)
            if self.on_error != "ignore":
                warnings.warn(text, UserWarning, stacklevel=4)

    def _finish(self, p: _Pending) -> Frame | None:
        self._inflight -= p.weight
        if p.error is not None:
            self._handle(p.error)
            return None
        if p.frame is not None:
            return self._select(p.frame.columns, p.frame, p.frame.source, p.frame.line)
        try:
            if p.batch is not None:
                res = p.batch[0].result()[p.batch[1]]
                if isinstance(res, DumpFormatError):
                    raise res
                arrs = [res]
            else:
                arrs = [f.result() for f in p.parts]
        except DumpFormatError as err:
            self._handle(err)
            return None
        data = arrs[0] if len(arrs) == 1 else [np.concatenate(cs) for cs in zip(*arrs,
                                                                                 strict=True)]
        m = p.meta
        keep, repeated = dedupe(p.names)
        if repeated:
            self._note(f"{m['source']}: column{'s' if len(repeated) > 1 else ''} "
                       f"{' '.join(repeated)} listed more than once in 'ITEM: ATOMS'; "
                       "the first of each is kept")
        cols: dict[str, np.ndarray] = {}
        for j in keep:
            c, name = data[j], p.names[j]
            if name in INT_COLUMNS and c.dtype != np.int64:
                c = c.astype(np.int64)
            cols[name] = c
        cols = positions(cols, m["box"], m["tilt"])
        fr = Frame(timestep=m["timestep"], natoms=m["natoms"], box=m["box"], columns=cols,
                   boundary=m["boundary"], tilt=m["tilt"], time=m["time"], source=m["source"],
                   line=m["line"])
        return self._select(cols, fr, m["source"], m["line"])

    def _select(self, cols: dict[str, np.ndarray], fr: Frame, source: str, line: int
                ) -> Frame:
        """Only the requested columns (all by default); a missing one is a ``KeyError``."""
        if self.columns is None:
            return fr
        missing = [c for c in self.columns if c not in cols]
        if missing:
            raise KeyError(f"{source}:{line}: no column {missing[0]!r} in dump "
                           f"(has {' '.join(cols)})")
        return Frame(timestep=fr.timestep, natoms=fr.natoms, box=fr.box,
                     columns={c: cols[c] for c in self.columns}, boundary=fr.boundary,
                     tilt=fr.tilt, time=fr.time, source=fr.source, line=fr.line,
                     mesh_points=fr.mesh_points, mesh_cells=fr.mesh_cells)

    def _cut(self, path: Path) -> Iterator[tuple[_Pending, bytes, int]]:
        """Frames of one file as (frame, numeric block, line of its first atom)."""
        try:
            f, _gz = open_raw(path)
            try:
                head = f.read(4096)
            finally:
                f.close()
        except OSError as exc:
            yield _Pending(meta={}, names=[], error=DumpFormatError(
                path, None, f"cannot read: {exc.strerror or exc}")), b"", 0
            return
        fmt = sniff(head)
        if fmt is not None and fmt.one_frame_per_file:
            yield self._whole(path, fmt), b"", 0
            return
        sc = FileScanner(path, self.chunk_size, self.use_mmap, _RELEASE)
        try:
            while True:
                try:
                    meta = read_header(sc)
                    if meta is None:
                        break
                    meta["source"] = sc.path
                    names = meta["names"]
                    block, line0 = sc.take_block(meta["natoms"])
                except DumpFormatError as err:
                    yield _Pending(meta={}, names=[], error=err), b"", 0
                    sc.resync()
                    continue
                sc.release()
                yield _Pending(meta=meta, names=names), block, line0
            why = sc.stream_error()
            if why:
                yield _Pending(meta={}, names=[], error=DumpFormatError(path, sc.line, why)), \
                    b"", 0
        finally:
            sc.close()

    def _whole(self, path: Path, fmt: Format) -> _Pending:
        """A VTK or STL file: one frame, read whole (they are small: one frame each)."""
        try:
            if path.stat().st_size > _MAX_WHOLE:
                raise DumpFormatError(path, None, f"{fmt.name} file larger than "
                                      f"{_MAX_WHOLE >> 20} MB; not read")
            f, _gz = open_raw(path)
            try:
                text = f.read(_MAX_WHOLE)
            finally:
                f.close()
            why = getattr(f, "error", None)
            if why:
                raise DumpFormatError(path, None, why)
            fr = fmt.read_frame(path, text)
        except DumpFormatError as err:
            return _Pending(meta={}, names=[], error=err)
        except OSError as exc:
            return _Pending(meta={}, names=[], error=DumpFormatError(
                path, None, f"cannot read: {exc.strerror or exc}"))
        return _Pending(meta={}, names=list(fr.columns), frame=fr)


def iter_frames(paths, *, on_error: OnError = "raise", columns: Sequence[str] | None = None,
                threads: int | None = None, sort: bool = True) -> DumpReader:
    """Iterate over the frames of LIGGGHTS dumps, streaming (bounded memory).

    Parameters
    ----------
    paths : path, glob or sequence of them
        Dump files, ordered by the step in their names (:func:`resolve_dump_paths`); text
        dumps (plain or gzip), legacy VTK or STL, told apart by content.
    on_error : {"raise", "warn", "ignore"}
        A broken frame: raise after the good frames before it, or record it in
        ``reader.errors`` (and warn) and go on with the next frame.
    columns : sequence of str, optional
        Only these columns (a missing one is a ``KeyError``).
    threads : int, optional
        Parser threads (default: up to 2).
    sort : bool
        Order the files by the integers in their names.

    Returns
    -------
    DumpReader
        Iterable of :class:`Frame`; its ``errors`` and ``notes`` fill as it reads.

    Examples
    --------
    >>> for fr in iter_frames("tests/data/liggghts_case/post/particles_*.dump"):
    ...     print(fr.timestep, fr.natoms, round(float(fr["x"].mean()), 3))
    ...     break
    0 108 1.0
    """
    return DumpReader(paths, on_error=on_error, columns=columns, threads=threads, sort=sort)


def read_frames(paths, **kwargs) -> list[Frame]:
    """All frames as a list (convenience for small dumps; use :func:`iter_frames` for big ones)."""
    return list(iter_frames(paths, **kwargs))
