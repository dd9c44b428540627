"""A figure saved twice gives the same bytes, so regenerating a committed report from unchanged
data changes no file."""

from __future__ import annotations

from slitflow.report import figures


def _figure():
    fig, ax = figures.plt.subplots()
    ax.plot([0, 1, 2], [1, 3, 2], marker="o", label="a")
    ax.legend()
    return fig


def test_saving_the_same_figure_twice_gives_identical_files(tmp_path):
    a = figures._save(_figure(), tmp_path / "a", "f")
    b = figures._save(_figure(), tmp_path / "b", "f")
    assert [p.suffix for p in a] == [".png", ".svg"]
    for pa, pb in zip(a, b, strict=True):
        assert pa.read_bytes() == pb.read_bytes(), pa.name
    assert b"<dc:date>" not in a[1].read_bytes()
