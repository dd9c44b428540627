"""The committed test data is what LIGGGHTS writes: the deck, run now, gives the same bytes.

Why: the parser tests read ``tests/data/liggghts_case`` without the binary; this test keeps that
data honest (and tells when a LIGGGHTS update changes its output format).
"""

from __future__ import annotations

import pytest

from tests import io_fixtures

liggghts_case = io_fixtures.liggghts_case  # the session fixture (real LIGGGHTS run)
pytestmark = pytest.mark.liggghts


def test_committed_outputs_are_what_liggghts_writes_now(liggghts_case):
    data = io_fixtures.DATA_CASE
    for name in ("in.slitflow", "particles.data", "case.json", "meshes/barrier.stl",
                 "meshes/gauge.stl"):
        assert (liggghts_case / name).read_bytes() == (data / name).read_bytes(), name
    for name in io_fixtures.OUTPUTS:
        assert (liggghts_case / name).read_bytes() == (data / name).read_bytes(), name
    written = {p.relative_to(liggghts_case).as_posix()
               for p in (liggghts_case / "post").iterdir()}
    assert written == {p for p in io_fixtures.OUTPUTS if p.startswith("post/")}
