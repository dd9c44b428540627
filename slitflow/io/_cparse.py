"""Optional compiled kernel for the numeric blocks of a dump (pandas is the fallback).

Why it exists: the issue asks for a parser faster than ``pandas.read_csv`` and OVITO. pandas'
tokenizer spends half its time splitting fields into NUL-terminated strings before converting
them; a direct digit loop does both in one pass. Measured on this project's LIGGGHTS dumps, one
core, same run: this kernel ~3x pandas' C engine. It is ~100 lines of C, compiled once with
the system C compiler into the user cache (``$XDG_CACHE_HOME/slitflow``), loaded with
:mod:`ctypes` (which releases the GIL, so the thread pool scales), and verified: every number
it returns is the correctly rounded double of its text -- the fast path is Clinger's exact case
(mantissa < 2^53, power of ten <= 22, one IEEE multiply or divide), everything else (more
digits, large exponents, ``nan``, ``inf``) goes to the C library's ``strtod``.

If there is no compiler, the cache is not writable, or ``SLITFLOW_CPARSER=0`` is set,
:func:`kernel` returns ``None`` and the reader uses pandas; results are identical (tests run
both). A packaged (build-time) extension would remove the runtime compile; that needs the
build configuration, which this module deliberately does not touch.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import threading
from pathlib import Path

import numpy as np

SOURCE = r"""
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static const double P10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

static int is_ws(char c) { return c == ' ' || c == '\t' || c == '\r'; }
static int is_end(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

/* strtod on a copy of the token: exact for anything the fast path does not cover */
static const char *slow(const char *p, const char *end, double *v) {
    char tmp[128];
    const char *q = p;
    while (q < end && !is_end(*q)) q++;
    size_t len = (size_t)(q - p);
    if (len == 0 || len >= sizeof tmp) return NULL;
    for (const char *r = p; r < q; r++)               /* no hex floats: Python rejects them */
        if (*r == 'x' || *r == 'X' || *r == 'p' || *r == 'P') return NULL;
    memcpy(tmp, p, len);
    tmp[len] = 0;
    char *e;
    *v = strtod(tmp, &e);
    if ((size_t)(e - tmp) != len) return NULL;
    return q;
}

static const char *number(const char *p, const char *end, double *v) {
    const char *s = p;
    int neg = 0;
    if (p < end && (*p == '-' || *p == '+')) { neg = (*p == '-'); p++; }
    uint64_t m = 0;
    int nd = 0, frac = 0, any = 0;
    while (p < end && (unsigned)(*p - '0') < 10) {
        if (nd < 19) { m = m * 10 + (uint64_t)(*p - '0'); if (m) nd++; }
        else return slow(s, end, v);
        p++; any = 1;
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && (unsigned)(*p - '0') < 10) {
            if (nd < 19) { m = m * 10 + (uint64_t)(*p - '0'); if (m) nd++; frac++; }
            else return slow(s, end, v);
            p++; any = 1;
        }
    }
    if (!any) return slow(s, end, v);              /* nan, inf, garbage */
    int e10 = 0;
    if (p < end && (*p == 'e' || *p == 'E')) {
        p++;
        int eneg = 0, ed = 0;
        if (p < end && (*p == '-' || *p == '+')) { eneg = (*p == '-'); p++; }
        while (p < end && (unsigned)(*p - '0') < 10) {
            if (e10 < 100000) e10 = e10 * 10 + (*p - '0');
            p++; ed++;
        }
        if (!ed) return NULL;
        if (eneg) e10 = -e10;
    }
    if (p < end && !is_end(*p)) return NULL;
    e10 -= frac;
    if (m == 0) { *v = neg ? -0.0 : 0.0; return p; }
    if (m > (1ULL << 53) || e10 < -22 || e10 > 22) return slow(s, end, v);
    double d = (double)m;
    d = e10 < 0 ? d / P10[-e10] : d * P10[e10];
    *v = neg ? -d : d;
    return p;
}

/* Parse nrows lines of ncols numbers into out (column-major: out[j*nrows + i]).
   Returns 0, or the 1-based line (within the block) of the first line that is not exactly
   ncols numbers followed by a newline. */
long slitflow_parse_block(const char *buf, long n, long nrows, long ncols, double *out) {
    const char *p = buf, *end = buf + n;
    for (long i = 0; i < nrows; i++) {
        for (long j = 0; j < ncols; j++) {
            while (p < end && is_ws(*p)) p++;
            if (p >= end || *p == '\n') return i + 1;
            double v;
            const char *q = number(p, end, &v);
            if (!q) return i + 1;
            out[j * nrows + i] = v;
            p = q;
        }
        while (p < end && is_ws(*p)) p++;
        if (p >= end || *p != '\n') return i + 1;
        p++;
    }
    return p == end ? 0 : nrows + 1;
}
"""

_LOCK = threading.Lock()
_KERNEL: list = []  # [] = not tried yet, [None] = unavailable, [fn] = loaded


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "slitflow"


def _build() -> Path | None:
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return None
    tag = hashlib.sha256((SOURCE + sys.platform + sysconfig.get_platform()).encode())
    lib = _cache_dir() / f"cparse-{tag.hexdigest()[:16]}.so"
    if lib.exists():
        return lib
    lib.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=lib.parent) as tmp:
        src = Path(tmp) / "cparse.c"
        src.write_text(SOURCE)
        out = Path(tmp) / "cparse.so"
        proc = subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(out), str(src)],
                              capture_output=True, text=True, timeout=120)
        if proc.returncode != 0:
            return None
        os.replace(out, lib)  # atomic: concurrent builders produce the same file
    return lib


def kernel():
    """The loaded C function, or ``None`` (then use pandas). Built at most once per process."""
    with _LOCK:
        if not _KERNEL:
            fn = None
            if os.environ.get("SLITFLOW_CPARSER", "1") != "0":
                try:
                    lib = _build()
                    if lib is not None:
                        fn = ctypes.CDLL(str(lib)).slitflow_parse_block
                        fn.restype = ctypes.c_long
                        fn.argtypes = [ctypes.c_char_p, ctypes.c_long, ctypes.c_long,
                                       ctypes.c_long, ctypes.c_void_p]
                except (OSError, subprocess.SubprocessError):
                    fn = None
            _KERNEL.append(fn)
        return _KERNEL[0]


def parse(fn, block: bytes, nrows: int, ncols: int) -> tuple[list[np.ndarray] | None, int]:
    """Run the kernel on a block: (columns, 0) or (None, 1-based bad line within the block)."""
    out = np.empty((ncols, nrows))
    bad = fn(block, len(block), nrows, ncols, out.ctypes.data) if nrows else 0
    if bad:
        return None, int(bad)
    return list(out), 0
