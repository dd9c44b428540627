"""The compiled number kernel returns exactly what Python's float() returns, or refuses; the
pandas path used without the kernel is exact too."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slitflow.io.dump import blocks, numkernel

TOKENS = [
    "0", "-0", "+5", "1", "0.1", "0.181568", "-1.77443e-05", "1.309", "2.7256", "1e-320",
    "4.9e-324", "1.7976931348623157e308", "1e309", "-1e400", "123456789012345678901",
    "9007199254740993", "9007199254740992", "0.30000000000000004", "1.5E+10", ".5", "5.",
    "1e22", "1e23", "3.14159265358979323846", "-0.000354419", "nan", "-nan", "inf", "-inf",
    "6.02214076e23", "1.000000000000000000001", "0.0000000000000000000000001", "Infinity",
    "2.2250738585072011e-308", "1.77443e-25", "8.98846567431158e307", "-7.3e-30",
]
BAD = ["1.2.3", "1e", "--1", "0x10", "1,5", "abc", "1e+", "5-", "0x1p3", "nan(1)", "1_0",
       "1e5e5", "e5", "."]

needs_kernel = pytest.mark.skipif(not numkernel.available(),
                                  reason="slitflow.io.dump._numkernel is not built (no C compiler "
                                         "at install; the pandas path is used)")


def _check_exact(toks: list[str], got: np.ndarray) -> None:
    for t, g in zip(toks, got, strict=True):
        w = float(t)
        if math.isnan(w):
            assert math.isnan(g), t
        else:
            assert g == w and math.copysign(1, g) == math.copysign(1, w), (t, g, w)


def _random_tokens() -> list[str]:
    """Numbers near the edges of Clinger's exact case, and LIGGGHTS-like ``%g`` ones."""
    rng = np.random.default_rng(7)
    n = 6000
    vals = rng.normal(size=n) * 10.0 ** rng.integers(-40, 40, n)
    toks = [f"{v:.{p}g}" for v, p in zip(vals, rng.integers(1, 20, n), strict=True)]
    return toks + [f"{m}e{e}" for m, e in zip(rng.integers(1, 2**62, 2000),
                                              rng.integers(-30, 30, 2000), strict=True)]


@needs_kernel
def test_numbers_match_python_float():
    ncols = 4
    toks = TOKENS + ["1"] * (-len(TOKENS) % ncols)
    rows = [toks[i:i + ncols] for i in range(0, len(toks), ncols)]
    block = "".join(" ".join(r) + " \n" for r in rows).encode()
    cols, bad = numkernel.parse(block, len(rows), ncols)
    assert bad == 0
    _check_exact(toks, np.column_stack(cols).ravel())


@needs_kernel
def test_random_numbers_are_correctly_rounded():
    toks = _random_tokens()
    block = ("\n".join(toks) + "\n").encode()
    cols, bad = numkernel.parse(block, len(toks), 1)
    assert bad == 0
    _check_exact(toks, cols[0])


def test_pandas_path_is_exact():
    """Without the kernel, pandas parses the block (not the line-by-line reference)."""
    toks = _random_tokens()
    toks = toks[: len(toks) // 4 * 4]
    rows = [toks[i:i + 4] for i in range(0, len(toks), 4)]
    block = "".join(" ".join(r) + " \n" for r in rows).encode()
    cols = blocks._parse_fast(block, len(rows), 4, use_c=False)
    assert cols is not None
    _check_exact(toks, np.column_stack(cols).ravel())


@needs_kernel
@pytest.mark.parametrize("tok", BAD)
def test_garbage_is_refused(tok):
    block = f"1 2 3 \n1 {tok} 3 \n".encode()
    cols, bad = numkernel.parse(block, 2, 3)
    assert cols is None and bad == 2


@needs_kernel
@pytest.mark.parametrize(
    "block, nrows, bad",
    [
        (b"1 2 3 \n4 5 \n", 2, 2),          # a value missing
        (b"1 2 3 \n4 5 6 7 \n", 2, 2),      # one too many
        (b"1 2 3 \n\n4 5 6 \n", 2, 2),      # blank line
        (b"1 2 3 \n4 5 6 \n7 8 9 \n", 2, 3),  # more lines than declared
        (b"1 2 3 \n4 5 6", 2, 2),           # no final newline (cut file)
        (b"1  2\t3\r\n4 5 6\n", 2, 0),      # odd but valid whitespace
    ],
)
def test_structure_is_checked(block, nrows, bad):
    cols, got = numkernel.parse(block, nrows, 3)
    assert got == bad and (cols is None) == (bad != 0)


@needs_kernel
def test_buffer_too_small_is_an_error():
    from slitflow.io.dump import _numkernel

    with pytest.raises(ValueError, match="nrows \\* ncols"):
        _numkernel.parse_block(b"1 2 \n", 1, 2, np.empty(1))


@needs_kernel
def test_switched_off_by_environment(monkeypatch):
    monkeypatch.setenv("SLITFLOW_CPARSER", "0")
    assert not numkernel.available()
