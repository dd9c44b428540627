"""The compiled number kernel for the numeric blocks of a dump, when it was built at install.

Why a compiled kernel: pandas' tokenizer first splits the fields into NUL-terminated strings and
then converts them; the kernel (``slitflow/io/dump/_numkernel.c``) does both in one pass over the
bytes and releases the GIL, so the reader's thread pool scales. ``benchmarks/bench_dump_parser.py``
times it against the pandas path on a LIGGGHTS-written dump.

Why it is built at install time and never at run time: a cluster node may have no compiler or a
read-only home, many array tasks would compile at once, and loading a shared library from a
user-writable cache is a hazard. ``setup.py`` declares it as an *optional* extension, so an
install without a C compiler still works; then :func:`available` is false and
:mod:`slitflow.io.dump.blocks` uses pandas, with the same numbers (the tests run both).
``SLITFLOW_CPARSER=0`` in the environment selects the pandas path as well.

Exactness: every number the kernel returns is the correctly rounded double of its text, or the
kernel refuses the line (``tests/test_io_numkernel.py``).
"""

from __future__ import annotations

import os

import numpy as np

try:
    from slitflow.io.dump import _numkernel
except ImportError:  # installed without a C compiler, or run from a source tree not built
    _numkernel = None

__all__ = ["available", "parse"]


def available() -> bool:
    """True if the compiled kernel is installed and not switched off (``SLITFLOW_CPARSER=0``)."""
    return _numkernel is not None and os.environ.get("SLITFLOW_CPARSER", "1") != "0"


def parse(block: bytes, nrows: int, ncols: int) -> tuple[list[np.ndarray] | None, int]:
    """Parse ``nrows`` lines of ``ncols`` numbers: ``(columns, 0)``, or ``(None, bad line)``.

    The bad line is 1-based within the block: the first line that is not exactly ``ncols``
    numbers and a newline (``nrows + 1`` if the block holds more lines than declared).
    """
    if _numkernel is None:
        raise RuntimeError("slitflow.io.dump._numkernel is not built (see setup.py)")
    out = np.empty((ncols, nrows))
    bad = _numkernel.parse_block(block, nrows, ncols, out) if nrows else 0
    if bad:
        return None, int(bad)
    return list(out), 0
