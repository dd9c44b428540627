"""The compiled number kernel returns exactly what Python's float() returns, or refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slitflow.io import _cparse

TOKENS = [
    "0", "-0", "+5", "1", "0.1", "0.181568", "-1.77443e-05", "1.309", "2.7256", "1e-320",
    "4.9e-324", "1.7976931348623157e308", "1e309", "-1e400", "123456789012345678901",
    "9007199254740993", "9007199254740992", "0.30000000000000004", "1.5E+10", ".5", "5.",
    "1e22", "1e23", "3.14159265358979323846", "-0.000354419", "nan", "-nan", "inf", "-inf",
    "6.02214076e23", "1.000000000000000000001", "0.0000000000000000000000001",
]
BAD = ["1.2.3", "1e", "--1", "0x10", "1,5", "abc", "1e+", "5-", "0x1p3"]


@pytest.fixture(scope="module")
def fn():
    k = _cparse.kernel()
    if k is None:
        pytest.skip("no C compiler: the compiled kernel is unavailable")
    return k


def test_numbers_match_python_float(fn):
    ncols = 4
    toks = TOKENS + ["1"] * (-len(TOKENS) % ncols)
    rows = [toks[i:i + ncols] for i in range(0, len(toks), ncols)]
    block = "".join(" ".join(r) + " \n" for r in rows).encode()
    cols, bad = _cparse.parse(fn, block, len(rows), ncols)
    assert bad == 0
    got = np.column_stack(cols).ravel()
    want = [float(t) for t in toks]
    for t, g, w in zip(toks, got, want, strict=True):
        if math.isnan(w):
            assert math.isnan(g), t
        else:
            assert g == w and math.copysign(1, g) == math.copysign(1, w), (t, g, w)


@pytest.mark.parametrize("tok", BAD)
def test_garbage_is_refused(fn, tok):
    block = f"1 2 3 \n1 {tok} 3 \n".encode()
    cols, bad = _cparse.parse(fn, block, 2, 3)
    assert cols is None and bad == 2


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
def test_structure_is_checked(fn, block, nrows, bad):
    cols, got = _cparse.parse(fn, block, nrows, 3)
    assert got == bad and (cols is None) == (bad != 0)
