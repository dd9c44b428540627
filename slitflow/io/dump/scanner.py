"""Cutting a LIGGGHTS/LAMMPS text dump into frames: header lines, and the numeric block.

The scanner finds where each frame's atom lines start and end (with ``find`` on a memory map, no
copy) and parses the few ``ITEM:`` lines in Python; :mod:`slitflow.io.dump.blocks` parses the
numbers.

Regular files are memory-mapped (read-only, ``MADV_SEQUENTIAL``): no copy of the text except
the numeric block handed to a worker, and the pages are file-backed page cache the kernel can
drop, so a 10 GB dump does not need 10 GB of RAM. Anything that cannot be mapped (a pipe, an
empty file) is read in chunks, and a gzip file (``.gz``, recognised by its magic bytes) is
decompressed in chunks; then at most the current frame plus one chunk is held.
"""

from __future__ import annotations

import mmap
import re
import zlib
from pathlib import Path

import numpy as np

from slitflow.io.dump.blocks import show as _show
from slitflow.io.errors import DumpFormatError

__all__ = ["FileScanner", "read_header", "GzipStream", "open_raw"]

TIMESTEP = b"ITEM: TIMESTEP"
_TIMESTEP = TIMESTEP
_NON_WS = re.compile(rb"\S")
_RELEASE = 32 << 20  # default: give consumed mmap pages back every this many bytes


class GzipStream:
    """Chunked gzip decompression that keeps what it could decode of a truncated file.

    :mod:`gzip` raises ``EOFError`` on a cut-off file and the data decoded so far is lost; a
    half-copied ``.gz`` should instead give its whole frames, so the decompressor is driven
    by hand and :attr:`error` records why the stream ended early.
    """

    def __init__(self, f) -> None:
        self.f = f
        self.d = zlib.decompressobj(31)
        self.error: str | None = None
        self.done = False

    def read(self, n: int) -> bytes:
        out = []
        size = 0
        while size < n and not self.done:
            raw = self.f.read(1 << 20)
            try:
                if not raw:
                    self.done = True
                    if not self.d.eof:
                        self.error = "gzip data ends early (file truncated)"
                    out.append(self.d.flush())
                    break
                data = self.d.decompress(raw)
                while self.d.eof and self.d.unused_data:  # concatenated gzip members
                    rest = self.d.unused_data
                    self.d = zlib.decompressobj(31)
                    data += self.d.decompress(rest)
            except zlib.error as exc:
                self.done = True
                self.error = f"corrupt gzip data ({exc})"
                break
            out.append(data)
            size += len(data)
        return b"".join(out)

    def close(self) -> None:
        self.f.close()


def open_raw(path: Path):
    """The file, or a :class:`GzipStream` over it if it starts with gzip's magic bytes."""
    f = open(path, "rb")  # noqa: SIM115 - closed by the caller
    if f.read(2) == b"\x1f\x8b":
        f.seek(0)
        return GzipStream(f), True
    f.seek(0)
    return f, False


class FileScanner:
    """Cuts one dump file into frames.

    Regular files are memory-mapped (read-only, ``MADV_SEQUENTIAL``): no copy of the text except
    the numeric block handed to a worker, and the pages are file-backed page cache the kernel
    can drop, so a 10 GB dump does not need 10 GB of RAM. Anything that cannot be mapped is read
    in chunks instead (then at most the current frame plus one chunk is held).
    """

    def __init__(self, path: Path, chunk: int, use_mmap: bool = True,
                 release: int = _RELEASE) -> None:
        self.path = str(path)
        self.f, gz = open_raw(path)
        self.release_every = release
        use_mmap = use_mmap and not gz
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

    def stream_error(self) -> str | None:
        """Why a compressed file ended early (``None`` if it did not)."""
        return getattr(self.f, "error", None)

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
        if upto - self.dropped >= self.release_every:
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


def read_header(sc: FileScanner) -> dict | None:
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
        if item in ("NUMBER OF ATOMS", "NUMBER OF ENTRIES"):  # ENTRIES: `dump local`
            meta["natoms"] = _int_line(sc, "number of atoms")
            if meta["natoms"] < 0:
                raise DumpFormatError(sc.path, sc.line - 1, "negative number of atoms")
        elif item.startswith("BOX BOUNDS"):
            _box_bounds(sc, item[len("BOX BOUNDS"):].split(), meta)
        elif item == "TIME":
            got = sc.readline()
            try:
                meta["time"] = float(got[0]) if got else None
            except ValueError:
                raise DumpFormatError(sc.path, got[1], f"bad time {_show(got[0])}") from None
        elif item == "UNITS":
            sc.readline()
        elif item.startswith(("ATOMS", "ENTRIES")):
            word = "ATOMS" if item.startswith("ATOMS") else "ENTRIES"
            names = item[len(word):].split()
            if not names:
                raise DumpFormatError(sc.path, no, f"'ITEM: {word}' line names no columns")
            if "natoms" not in meta:
                raise DumpFormatError(sc.path, no, f"frame has no 'ITEM: NUMBER OF {word}'")
            meta["names"] = names
            return meta
        else:
            raise DumpFormatError(sc.path, no, f"unknown header item {_show(ln)}")


def _box_bounds(sc: FileScanner, flags: list[str], meta: dict) -> None:
    """The three lines after ``ITEM: BOX BOUNDS`` into ``meta`` (``box``, ``boundary`` and,
    for a triclinic box, ``tilt``)."""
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
            raise DumpFormatError(sc.path, got[1], f"bad box bounds line {_show(got[0])}")
    b = np.array(rows)
    meta["box"] = b[:, :2].copy()
    if triclinic:
        meta["tilt"] = b[:, 2].copy()


def _int_line(sc: FileScanner, what: str) -> int:
    got = sc.readline()
    if got is None:
        raise DumpFormatError(sc.path, sc.line, f"file ends before the {what}")
    try:
        return int(got[0].strip())
    except ValueError:
        raise DumpFormatError(sc.path, got[1], f"bad {what} {_show(got[0])}") from None
