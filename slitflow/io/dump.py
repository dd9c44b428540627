"""Streaming reader for LIGGGHTS/LAMMPS text dumps (``dump custom`` / ``dump atom``).

A dump is a sequence of frames::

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

Columns may come in any order, lines may end with a trailing space (LIGGGHTS writes one), a frame
may hold zero atoms and the count may change from frame to frame (grains deleted by
``fix massflow/mesh ... delete_atoms yes``).

Why it is built this way
------------------------
* **Bounded memory.** The file is memory-mapped and the pages already consumed are handed back
  to the kernel every 32 MB (or, if it cannot be mapped, read in chunks); only the frames being
  parsed are held, so a 10 GB dump needs about as much RAM as a handful of its frames
  (``tests/test_io_dump.py::test_memory_stays_bounded``).
* **Speed.** Header lines are handled in Python (a few per frame), but the numeric block of a frame
  -- nearly all bytes of the file -- is cut out with ``find`` and parsed on a small thread pool
  (big frames in pieces of 4 MB, small frames batched into ~1 MB jobs) by a compiled kernel
  (:mod:`slitflow.io._cparse`: one pass, exact doubles, GIL released; built once with the system C
  compiler) or, without a compiler, by pandas' C tokenizer (which also releases the GIL).
  Measured on the same blocks, one core: kernel ~3x pandas; ``np.loadtxt`` ~0.6x pandas,
  ``np.fromstring(sep=" ")`` ~0.4x, ``np.array(block.split())`` ~0.3x, ``pyarrow.csv`` ~1.0x.
  Whole-file figures against ``pandas.read_csv`` and OVITO: ``benchmarks/bench_dump_parser.py``.
* **Trust but verify.** The fast path is accepted only if the number of rows and the number of
  separators match what the header promises; anything else (garbage, a missing or extra value,
  ``nan``, double spaces) goes to a slow line-by-line parser that either reads it correctly or
  raises :class:`~slitflow.io.errors.DumpFormatError` with the file and line number.
* **Corrupt files.** Frames before a broken one are always yielded first. With
  ``on_error="raise"`` the error is then raised; with ``"warn"``/``"ignore"`` it is recorded in
  :attr:`DumpReader.errors`, the reader skips to the next ``ITEM: TIMESTEP`` and goes on.
"""

from __future__ import annotations

import glob
import io
import mmap
import os
import re
import warnings
from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from slitflow.io import _cparse
from slitflow.io.errors import DumpFormatError

__all__ = [
    "Frame",
    "DumpReader",
    "iter_frames",
    "read_frames",
    "resolve_dump_paths",
    "INT_COLUMNS",
]

OnError = Literal["raise", "warn", "ignore"]

#: Columns that LIGGGHTS writes as integers; they are returned as ``int64``.
INT_COLUMNS = frozenset({"id", "type", "mol", "proc", "procp1", "ix", "iy", "iz"})

_CHUNK = 16 << 20  # bytes read at a time
_PART = 4 << 20  # numeric block piece handed to one worker
_RELEASE = 32 << 20  # give consumed mmap pages back every this many bytes
#: Use the compiled kernel of :mod:`slitflow.io._cparse` when it can be built (else pandas).
USE_C_KERNEL = True
_BATCH = 1 << 20  # small frames are parsed together in jobs of about this size
_MAX_BATCH = 256
_TIMESTEP = b"ITEM: TIMESTEP"
_GLOB_CHARS = re.compile(r"[*?\[]")
_LAST_INT = re.compile(r"(\d+)(?!.*\d)")
_NON_WS = re.compile(rb"\S")


@dataclass(frozen=True, slots=True)
class Frame:
    """One dump frame.

    Attributes
    ----------
    timestep:
        LIGGGHTS step number (``ITEM: TIMESTEP``).
    natoms:
        Number of atoms in the frame (may be 0).
    box:
        ``(3, 2)`` array of ``lo, hi`` per axis (NaN if the frame has no ``BOX BOUNDS``).
    columns:
        Column name -> 1-D numpy array of length ``natoms``; ``float64`` except the names in
        :data:`INT_COLUMNS` (``int64``). Order is the order in the file.
    boundary:
        The boundary flags of ``ITEM: BOX BOUNDS`` (e.g. ``"ff ff ff"``).
    tilt:
        ``(3,)`` array ``xy xz yz`` for triclinic boxes, else ``None``.
    time:
        Value of ``ITEM: TIME`` if the dump has it (LAMMPS ``dump_modify time yes``), else ``None``.
    source, line:
        File and 1-based line of the frame's ``ITEM: TIMESTEP`` (for messages).
    """

    timestep: int
    natoms: int
    box: np.ndarray
    columns: dict[str, np.ndarray]
    boundary: str = ""
    tilt: np.ndarray | None = None
    time: float | None = None
    source: str = ""
    line: int = 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    @property
    def names(self) -> list[str]:
        """Column names in file order."""
        return list(self.columns)

    def stack(self, *names: str) -> np.ndarray:
        """``(natoms, k)`` float array of the named columns, e.g. ``stack("x", "y", "z")``."""
        return np.column_stack([np.asarray(self.columns[n], dtype=float) for n in names]).reshape(
            self.natoms, len(names)
        )


# --------------------------------------------------------------------------- file lists


def _step_key(path: str) -> tuple[int, int, str]:
    """Sort key: the last integer in the file name (the ``*`` of ``dump ... file_*.dump``)."""
    m = _LAST_INT.search(os.path.basename(path))
    return (0, int(m.group(1)), path) if m else (1, 0, path)


def resolve_dump_paths(paths: str | os.PathLike | Iterable[str | os.PathLike],
                       *, sort: bool = True) -> list[Path]:
    """Expand files and glob patterns into an ordered list of dump files.

    Why: ``particles_*.dump`` sorts lexically (``particles_10000`` before ``particles_2000``) in
    both the shell and :func:`glob.glob`, so files are ordered by the last integer in their name
    (the timestep LIGGGHTS substitutes for ``*``). ``dump custom/vtk`` also writes
    ``*_boundingBox_*`` files that a naive glob picks up; they are dropped.

    Raises :class:`FileNotFoundError` if a plain path does not exist or a pattern matches nothing.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    out: list[str] = []
    for p in paths:
        s = os.fspath(p)
        if _GLOB_CHARS.search(s) and not os.path.exists(s):
            hits = [h for h in glob.glob(s) if os.path.isfile(h)]
            if not hits:
                raise FileNotFoundError(f"no file matches {s!r}")
            out.extend(hits)
        elif os.path.isfile(s):
            out.append(s)
        else:
            raise FileNotFoundError(f"no such dump file: {s!r}")
    out = [p for p in dict.fromkeys(out) if "boundingBox" not in os.path.basename(p)]
    if sort:
        out.sort(key=_step_key)
    return [Path(p) for p in out]


# --------------------------------------------------------------------------- block parsing


def _count(block: bytes, byte: int) -> int:
    """Occurrences of one byte; numpy's compare+count runs ~3x faster than ``bytes.count``."""
    if len(block) < 4096:
        return block.count(bytes((byte,)))
    return int(np.count_nonzero(np.frombuffer(block, dtype=np.uint8) == byte))


Cols = list[np.ndarray]  # one 1-D float64 array per dump column


def _parse_fast(block: bytes, nrows: int, ncols: int) -> Cols | None:
    """pandas' C tokenizer on a block of ``nrows`` complete lines; ``None`` if not trustworthy.

    Returns the columns pandas made, without the copy ``DataFrame.to_numpy`` would make to
    consolidate them (measured: ~25 % of the parse time).
    """
    if nrows == 0:
        return [np.empty(0) for _ in range(ncols)]
    fn = _cparse.kernel() if USE_C_KERNEL else None
    if fn is not None:
        return _cparse.parse(fn, block, nrows, ncols)[0]  # None: the slow path names the line
    import pandas as pd

    nsp = _count(block, 32)
    trailing = block[-2:-1] == b" "
    if nsp != nrows * (ncols if trailing else ncols - 1) or b"\t" in block or b"\r" in block:
        return None  # extra/missing values, double spaces, tabs: let the slow path decide
    try:
        df = pd.read_csv(
            io.BytesIO(block), sep=" ", header=None, engine="c", dtype=np.float64,
            na_filter=False, usecols=range(ncols), skip_blank_lines=False,
        )
    except (ValueError, pd.errors.ParserError):
        return None
    if df.shape != (nrows, ncols):
        return None
    cols = []
    for j in range(ncols):
        c = df.iloc[:, j].to_numpy()
        if c.dtype != np.float64:
            return None
        if not c.flags.writeable:  # pandas' copy-on-write view; the frame is discarded here
            try:
                c.flags.writeable = True
            except ValueError:
                c = c.copy()
        cols.append(c)
    return cols


def _parse_slow(block: bytes, ncols: int, path: str, line0: int) -> Cols:
    """Line-by-line reference parser: exact, accepts ``nan``/``inf``, names the bad line."""
    lines = block.split(b"\n")
    if lines and lines[-1] == b"":
        lines.pop()
    out = np.empty((len(lines), ncols))
    for i, ln in enumerate(lines):
        toks = ln.split()
        if len(toks) != ncols:
            raise DumpFormatError(
                path, line0 + i,
                f"expected {ncols} values in an atom line, found {len(toks)}: {_show(ln)}",
            )
        try:
            out[i] = [float(t) for t in toks]
        except ValueError:
            raise DumpFormatError(path, line0 + i, f"not a number in atom line: {_show(ln)}") \
                from None
    return [np.ascontiguousarray(out[:, j]) for j in range(ncols)]


def _parse_part(block: bytes, nrows: int, ncols: int, path: str, line0: int,
                ints: tuple[int, ...] = ()) -> Cols:
    """Parse one block in a worker; the integer columns (``ints``) come back as int64."""
    arr = _parse_fast(block, nrows, ncols)
    if arr is None:
        arr = _parse_slow(block, ncols, path, line0)
    for j in ints:
        arr[j] = arr[j].astype(np.int64)
    return arr


def _parse_batch(blocks: list[bytes], nrows: list[int], ncols: int, paths: list[str],
                 line0s: list[int], ints: tuple[int, ...] = ()) -> list[Cols | DumpFormatError]:
    """Several small frames in one pandas call; per-frame fallback finds the broken one."""
    cols = _parse_fast(b"".join(blocks), sum(nrows), ncols)
    if cols is not None:
        for j in ints:
            cols[j] = cols[j].astype(np.int64)
        cuts = np.cumsum(nrows)[:-1]
        split = [np.split(c, cuts) for c in cols]
        return [[split[j][k] for j in range(ncols)] for k in range(len(blocks))]
    out: list[Cols | DumpFormatError] = []
    for block, n, path, line0 in zip(blocks, nrows, paths, line0s, strict=True):
        try:
            out.append(_parse_part(block, n, ncols, path, line0, ints))
        except DumpFormatError as err:
            out.append(err)
    return out


def _ints(names: list[str]) -> tuple[int, ...]:
    return tuple(j for j, n in enumerate(names) if n in INT_COLUMNS)


def _show(line: bytes, n: int = 60) -> str:
    s = line.decode("utf-8", "replace").rstrip()
    return repr(s if len(s) <= n else s[:n] + "...")


# --------------------------------------------------------------------------- framing


@dataclass
class _Pending:
    """A frame cut out of the file whose numeric block is being parsed by the pool."""

    meta: dict
    names: list[str]
    parts: list[Future] = field(default_factory=list)
    batch: tuple[Future, int] | None = None  # (job, index) when parsed with other frames
    error: DumpFormatError | None = None
    weight: int = 0  # parse jobs this frame accounts for in the in-flight limit


class _FileScanner:
    """Cuts one dump file into frames.

    Regular files are memory-mapped (read-only, ``MADV_SEQUENTIAL``): no copy of the text except
    the numeric block handed to a worker, and the pages are file-backed page cache the kernel
    can drop, so a 10 GB dump does not need 10 GB of RAM. Anything that cannot be mapped is read
    in chunks instead (then at most the current frame plus one chunk is held).
    """

    def __init__(self, path: Path, chunk: int, use_mmap: bool = True) -> None:
        self.path = str(path)
        self.f = open(path, "rb")  # noqa: SIM115 - closed in close()
        self.chunk = chunk
        self.buf: bytes | mmap.mmap = b""
        self.map: mmap.mmap | None = None
        self.pos = 0
        self.line = 1  # line number of buf[pos]
        self.eof = False
        self.dropped = 0  # mapped bytes before this offset were released (MADV_DONTNEED)
        if use_mmap:
            try:
                self.map = mmap.mmap(self.f.fileno(), 0, access=mmap.ACCESS_READ)
            except (OSError, ValueError):  # empty file, pipe, special file system
                self.map = None
        if self.map is not None:
            if hasattr(self.map, "madvise") and hasattr(mmap, "MADV_SEQUENTIAL"):
                self.map.madvise(mmap.MADV_SEQUENTIAL)
            self.buf = self.map
            self.eof = True

    def close(self) -> None:
        self.buf = b""
        if self.map is not None:
            self.map.close()
        self.f.close()

    def release(self) -> None:
        """Drop the mapped pages already consumed (they count in RSS until the kernel evicts)."""
        if self.map is None or not hasattr(mmap, "MADV_DONTNEED"):
            return
        upto = (self.pos // mmap.PAGESIZE) * mmap.PAGESIZE
        if upto - self.dropped >= _RELEASE:
            self.map.madvise(mmap.MADV_DONTNEED, self.dropped, upto - self.dropped)
            self.dropped = upto

    def count_nl(self, a: int, b: int) -> int:
        """Newlines in ``buf[a:b]`` without copying."""
        if b - a < 4096:
            return self.buf[a:b].count(b"\n")
        view = np.frombuffer(self.buf, dtype=np.uint8, count=b - a, offset=a)
        n = int(np.count_nonzero(view == 10))
        del view  # an exported buffer would keep the mmap from closing
        return n

    def _fill(self) -> bool:
        if self.eof:
            return False
        rest = self.buf[self.pos:]
        data = self.f.read(max(self.chunk, len(rest)))  # geometric growth: linear for big frames
        if not data:
            self.eof = True
            return False
        self.buf = rest + data
        self.pos = 0
        return True

    def readline(self) -> tuple[bytes, int] | None:
        """Next line without its newline and its line number; ``None`` at end of file."""
        while True:
            i = self.buf.find(b"\n", self.pos)
            if i >= 0:
                ln, no = self.buf[self.pos:i], self.line
                self.pos, self.line = i + 1, self.line + 1
                return ln, no
            if not self._fill():
                if self.pos < len(self.buf):
                    raise DumpFormatError(self.path, self.line,
                                          "file ends in the middle of a header line")
                return None

    def at_eof(self) -> bool:
        """True if nothing but whitespace is left in the file."""
        while True:
            if _NON_WS.search(self.buf, self.pos):  # no copy of the rest (mmap)
                return False
            self.pos = len(self.buf)
            if not self._fill():
                return True

    def take_block(self, nrows: int) -> tuple[bytes, int]:
        """Cut ``nrows`` atom lines; returns the bytes and the line number of the first one.

        ``self.pos`` stays at the block start until the block is complete, so a refill (which
        rebases the buffer to ``self.pos``) never invalidates what was found so far.
        """
        line0 = self.line
        if nrows == 0:
            return b"", line0
        searched = 0  # bytes after pos already searched for the next frame
        while True:  # fast: the block ends where the next frame begins
            end = self.buf.find(_TIMESTEP, self.pos + searched)
            if end >= 0 or self.eof:
                break
            searched = max(0, len(self.buf) - self.pos - len(_TIMESTEP))
            if not self._fill():
                break
        if end < 0:
            end = len(self.buf)
        if self.buf[end - 1:end] == b"\n" and self.count_nl(self.pos, end) == nrows:
            block = self.buf[self.pos:end]
            self.pos, self.line = end, line0 + nrows
            return block, line0
        # slow: walk exactly nrows lines (a short or long frame, or a truncated file)
        rel = 0
        for k in range(nrows):
            i = self.buf.find(b"\n", self.pos + rel)
            while i < 0:
                if not self._fill():
                    raise DumpFormatError(
                        self.path, line0 + k,
                        f"file ends inside a frame: {nrows} atom lines declared, {k} complete",
                    )
                i = self.buf.find(b"\n", self.pos + rel)
            rel = i + 1 - self.pos
        block = self.buf[self.pos:self.pos + rel]
        item = block.find(b"ITEM:")
        while item > 0 and block[item - 1:item] != b"\n":
            item = block.find(b"ITEM:", item + 1)
        if item >= 0:  # fewer atom lines than declared: the next frame starts inside
            k = block.count(b"\n", 0, item)
            self.pos, self.line = self.pos + item, line0 + k
            raise DumpFormatError(
                self.path, line0 + k,
                f"frame declares {nrows} atoms but the next 'ITEM:' line follows {k} atom lines",
            )
        self.pos, self.line = self.pos + rel, line0 + nrows
        return block, line0

    def resync(self) -> None:
        """Skip to the next line starting with ``ITEM: TIMESTEP`` after a broken frame."""
        while True:
            i = self.buf.find(_TIMESTEP, self.pos)
            while i > 0 and self.buf[i - 1:i] != b"\n":
                i = self.buf.find(_TIMESTEP, i + 1)
            if i >= 0:
                self.line += self.count_nl(self.pos, i)
                self.pos = i
                return
            keep = max(self.pos, len(self.buf) - len(_TIMESTEP) - 1)
            self.line += self.count_nl(self.pos, keep)
            self.pos = keep
            if not self._fill():
                self.pos = len(self.buf)
                return


def _header(sc: _FileScanner) -> dict | None:
    """Parse the ``ITEM:`` lines of one frame; ``None`` at a clean end of file."""
    first = sc.readline()
    if first is None:
        return None
    ln, no = first
    if ln.strip() == b"" and sc.at_eof():
        return None
    if ln.rstrip() != _TIMESTEP:
        raise DumpFormatError(sc.path, no, f"expected 'ITEM: TIMESTEP', found {_show(ln)}")
    meta: dict = {"line": no, "box": np.full((3, 2), np.nan), "boundary": "", "tilt": None,
                  "time": None}
    meta["timestep"] = _int_line(sc, "timestep")
    while True:
        got = sc.readline()
        if got is None:
            raise DumpFormatError(sc.path, sc.line, "file ends inside a frame header")
        ln, no = got
        s = ln.decode("ascii", "replace").strip()
        if not s.startswith("ITEM:"):
            raise DumpFormatError(sc.path, no, f"expected an 'ITEM:' line, found {_show(ln)}")
        item = s[5:].strip()
        if item == "NUMBER OF ATOMS":
            meta["natoms"] = _int_line(sc, "number of atoms")
            if meta["natoms"] < 0:
                raise DumpFormatError(sc.path, sc.line - 1, "negative number of atoms")
        elif item.startswith("BOX BOUNDS"):
            flags = item[len("BOX BOUNDS"):].split()
            triclinic = flags[:3] == ["xy", "xz", "yz"]
            meta["boundary"] = " ".join(flags[3:] if triclinic else flags)
            rows = []
            for _ in range(3):
                got = sc.readline()
                if got is None:
                    raise DumpFormatError(sc.path, sc.line, "file ends inside BOX BOUNDS")
                try:
                    rows.append([float(t) for t in got[0].split()])
                except ValueError:
                    raise DumpFormatError(sc.path, got[1],
                                          f"bad box bounds line {_show(got[0])}") from None
                if len(rows[-1]) != (3 if triclinic else 2):
                    raise DumpFormatError(sc.path, got[1],
                                          f"bad box bounds line {_show(got[0])}")
            b = np.array(rows)
            meta["box"] = b[:, :2].copy()
            if triclinic:
                meta["tilt"] = b[:, 2].copy()
        elif item == "TIME":
            got = sc.readline()
            try:
                meta["time"] = float(got[0]) if got else None
            except ValueError:
                raise DumpFormatError(sc.path, got[1], f"bad time {_show(got[0])}") from None
        elif item == "UNITS":
            sc.readline()
        elif item.startswith("ATOMS"):
            names = item[len("ATOMS"):].split()
            if not names:
                raise DumpFormatError(sc.path, no, "'ITEM: ATOMS' line names no columns")
            if len(set(names)) != len(names):
                raise DumpFormatError(sc.path, no, "duplicate column names in 'ITEM: ATOMS'")
            if "natoms" not in meta:
                raise DumpFormatError(sc.path, no, "frame has no 'ITEM: NUMBER OF ATOMS'")
            meta["names"] = names
            return meta
        else:
            raise DumpFormatError(sc.path, no, f"unknown header item {_show(ln)}")


def _int_line(sc: _FileScanner, what: str) -> int:
    got = sc.readline()
    if got is None:
        raise DumpFormatError(sc.path, sc.line, f"file ends before the {what}")
    try:
        return int(got[0].strip())
    except ValueError:
        raise DumpFormatError(sc.path, got[1], f"bad {what} {_show(got[0])}") from None


def _split_block(block: bytes, nrows: int) -> list[tuple[bytes, int, int]]:
    """Cut a numeric block at line ends into pieces of about ``_PART`` bytes.

    Returns ``(piece, nrows_in_piece, first_line_offset)`` tuples.
    """
    if len(block) <= _PART:
        return [(block, nrows, 0)]
    out = []
    start, row = 0, 0
    while start < len(block):
        end = block.find(b"\n", min(start + _PART, len(block) - 1))
        end = len(block) if end < 0 else end + 1
        piece = block[start:end]
        n = piece.count(b"\n")
        out.append((piece, n, row))
        start, row = end, row + n
    return out


# --------------------------------------------------------------------------- reader


class DumpReader:
    """Iterable over the frames of one or more LIGGGHTS text dumps.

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
        self._inflight = 0

    def __iter__(self) -> Iterator[Frame]:
        self.errors = []
        limit = 4 * self.threads  # parse jobs in flight: bounds memory
        with ThreadPoolExecutor(self.threads, thread_name_prefix="slitflow-dump") as pool:
            pending: deque[_Pending] = deque()
            batch: list[tuple[_Pending, bytes, int]] = []
            size = 0
            try:
                for path in self.paths:
                    for item, block, line0 in self._cut(path):
                        small = item.error is None and len(block) < _BATCH
                        if batch and (not small or batch[0][0].names != item.names):
                            self._submit_batch(pool, batch, pending)
                            batch, size = [], 0
                        if small:
                            batch.append((item, block, line0))
                            size += len(block)
                            if size >= _BATCH or len(batch) >= _MAX_BATCH:
                                self._submit_batch(pool, batch, pending)
                                batch, size = [], 0
                        else:
                            if item.error is None:
                                for piece, n, off in _split_block(block, item.meta["natoms"]):
                                    item.parts.append(pool.submit(
                                        _parse_part, piece, n, len(item.names),
                                        item.meta["source"], line0 + off, _ints(item.names)))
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
            item.parts = [pool.submit(_parse_part, block, item.meta["natoms"], ncols,
                                      item.meta["source"], line0, _ints(item.names))]
        else:
            fut = pool.submit(_parse_batch, [b for _, b, _ in batch],
                              [it.meta["natoms"] for it, _, _ in batch], ncols,
                              [it.meta["source"] for it, _, _ in batch],
                              [ln for _, _, ln in batch], _ints(batch[0][0].names))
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

    def _finish(self, p: _Pending) -> Frame | None:
        self._inflight -= p.weight
        if p.error is not None:
            self._handle(p.error)
            return None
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
        keep = self.columns if self.columns is not None else p.names
        cols: dict[str, np.ndarray] = {}
        for name in keep:
            try:
                j = p.names.index(name)
            except ValueError:
                raise KeyError(f"{m['source']}:{m['line']}: no column {name!r} in dump "
                               f"(has {' '.join(p.names)})") from None
            c = data[j]
            if name in INT_COLUMNS and c.dtype != np.int64:
                c = c.astype(np.int64)
            cols[name] = c
        return Frame(timestep=m["timestep"], natoms=m["natoms"], box=m["box"], columns=cols,
                     boundary=m["boundary"], tilt=m["tilt"], time=m["time"],
                     source=m["source"], line=m["line"])

    def _cut(self, path: Path) -> Iterator[tuple[_Pending, bytes, int]]:
        """Frames of one file as (frame, numeric block, line of its first atom)."""
        sc = _FileScanner(path, self.chunk_size, self.use_mmap)
        try:
            while True:
                try:
                    meta = _header(sc)
                    if meta is None:
                        return
                    meta["source"] = sc.path
                    names = meta["names"]
                    block, line0 = sc.take_block(meta["natoms"])
                except DumpFormatError as err:
                    yield _Pending(meta={}, names=[], error=err), b"", 0
                    sc.resync()
                    continue
                sc.release()
                yield _Pending(meta=meta, names=names), block, line0
        finally:
            sc.close()


def iter_frames(paths, *, on_error: OnError = "raise", columns: Sequence[str] | None = None,
                threads: int | None = None, sort: bool = True) -> DumpReader:
    """Iterate over the frames of LIGGGHTS text dumps, streaming (bounded memory).

    ``paths`` is a file, a glob or a list of them; see :class:`DumpReader` for the options.

    >>> for fr in iter_frames("post/particles_*.dump"):          # doctest: +SKIP
    ...     print(fr.timestep, fr.natoms, fr["x"].mean())

    Returns the :class:`DumpReader` (iterable; its ``errors`` list is filled with
    ``on_error="warn"``).
    """
    return DumpReader(paths, on_error=on_error, columns=columns, threads=threads, sort=sort)


def read_frames(paths, **kwargs) -> list[Frame]:
    """All frames as a list (convenience for small dumps; use :func:`iter_frames` for big ones)."""
    return list(iter_frames(paths, **kwargs))
