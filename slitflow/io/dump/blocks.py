"""Parsing the numeric block of a text-dump frame (the atom lines), fast and exactly.

Nearly all bytes of a dump are atom lines, so this is where the time goes. The block is handed
to the compiled kernel of :mod:`slitflow.io.dump.numkernel` (or, if it was not built at install,
pandas' C tokenizer); the fast result is trusted only if rows and separators match what the
header promises, otherwise a line-by-line parser either reads the block correctly or names the
bad line in a :class:`~slitflow.io.errors.DumpFormatError`.
"""

from __future__ import annotations

import io

import numpy as np
import pandas as pd

from slitflow.io.dump import numkernel
from slitflow.io.errors import DumpFormatError

__all__ = ["parse_part", "parse_batch", "split_block", "int_indices", "show"]

Cols = list[np.ndarray]  # one 1-D float64 array per dump column


#: pandas < 3's default converter is not guaranteed to round correctly; ``round_trip`` is
#: Python's own. pandas 3 deprecates the option (its default passes the exactness tests).
_EXACT = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}


def _count(block: bytes, byte: int) -> int:
    """Occurrences of one byte; numpy's compare+count runs ~3x faster than ``bytes.count``."""
    if len(block) < 4096:
        return block.count(bytes((byte,)))
    return int(np.count_nonzero(np.frombuffer(block, dtype=np.uint8) == byte))


def _parse_fast(block: bytes, nrows: int, ncols: int, use_c: bool) -> Cols | None:
    """Kernel or pandas on a block of ``nrows`` complete lines; ``None`` if not trustworthy.

    Returns the columns pandas made, without the copy ``DataFrame.to_numpy`` would make to
    consolidate them (measured: ~25 % of the parse time).
    """
    if nrows == 0:
        return [np.empty(0) for _ in range(ncols)]
    if use_c and numkernel.available():
        return numkernel.parse(block, nrows, ncols)[0]  # None: the slow path names the line

    nsp = _count(block, 32)
    trailing = block[-2:-1] == b" "
    if nsp != nrows * (ncols if trailing else ncols - 1) or b"\t" in block or b"\r" in block:
        return None  # extra/missing values, double spaces, tabs: let the slow path decide
    try:
        df = pd.read_csv(
            io.BytesIO(block), sep=" ", header=None, engine="c", dtype=np.float64,
            na_filter=False, usecols=range(ncols), skip_blank_lines=False, **_EXACT,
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
                f"expected {ncols} values in an atom line, found {len(toks)}: {show(ln)}",
            )
        try:
            out[i] = [float(t) for t in toks]
        except ValueError:
            raise DumpFormatError(path, line0 + i, f"not a number in atom line: {show(ln)}") \
                from None
    return [np.ascontiguousarray(out[:, j]) for j in range(ncols)]


def parse_part(block: bytes, nrows: int, ncols: int, path: str, line0: int,
               ints: tuple[int, ...] = (), use_c: bool = True) -> Cols:
    """Parse one block in a worker; the integer columns (``ints``) come back as int64."""
    arr = _parse_fast(block, nrows, ncols, use_c)
    if arr is None:
        arr = _parse_slow(block, ncols, path, line0)
    for j in ints:
        arr[j] = arr[j].astype(np.int64)
    return arr


def parse_batch(blocks: list[bytes], nrows: list[int], ncols: int, paths: list[str],
                line0s: list[int], ints: tuple[int, ...] = (), use_c: bool = True
                ) -> list[Cols | DumpFormatError]:
    """Several small frames in one call (one per-call cost); per-frame fallback finds the broken
    one."""
    cols = _parse_fast(b"".join(blocks), sum(nrows), ncols, use_c)
    if cols is not None:
        for j in ints:
            cols[j] = cols[j].astype(np.int64)
        cuts = np.cumsum(nrows)[:-1]
        split = [np.split(c, cuts) for c in cols]
        return [[split[j][k] for j in range(ncols)] for k in range(len(blocks))]
    out: list[Cols | DumpFormatError] = []
    for block, n, path, line0 in zip(blocks, nrows, paths, line0s, strict=True):
        try:
            out.append(parse_part(block, n, ncols, path, line0, ints, use_c))
        except DumpFormatError as err:
            out.append(err)
    return out


def split_block(block: bytes, nrows: int, part: int) -> list[tuple[bytes, int, int]]:
    """Cut a numeric block at line ends into pieces of about ``part`` bytes.

    Returns ``(piece, nrows_in_piece, first_line_offset)`` tuples.
    """
    if len(block) <= part:
        return [(block, nrows, 0)]
    out = []
    start, row = 0, 0
    while start < len(block):
        end = block.find(b"\n", min(start + part, len(block) - 1))
        end = len(block) if end < 0 else end + 1
        piece = block[start:end]
        n = piece.count(b"\n")
        out.append((piece, n, row))
        start, row = end, row + n
    return out


def int_indices(names: list[str], int_columns) -> tuple[int, ...]:
    return tuple(j for j, n in enumerate(names) if n in int_columns)


def show(line: bytes, n: int = 60) -> str:
    """A line for an error message: decoded, cut to ``n`` characters, quoted."""
    s = line.decode("utf-8", "replace").rstrip()
    return repr(s if len(s) <= n else s[:n] + "...")
