"""The write-ups are rendered from the committed archives: the committed files are what the
archives give, and a number that moves in an archive moves the check to failure."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from slitflow.writeup import check, render_all
from slitflow.writeup.filters import fmt, kn, span, wilson
from slitflow.writeup.sources import Archives, Column, SourceError

ROOT = Path(__file__).resolve().parent.parent
ARCHIVES = ROOT / "docs" / "reproduction"


def test_committed_writeups_are_what_the_archives_give():
    diffs = check(ROOT)
    assert not diffs, "stale write-up (run `make docs`):\n" + "".join(diffs)[:4000]


def _archives_with_edited_paper(tmp_path: Path, case: str, column: str, factor: float) -> Path:
    """docs/reproduction as links, but the paper archive's metrics.csv a copy with one value
    of one case scaled."""
    root = tmp_path / "reproduction"
    root.mkdir()
    for entry in ARCHIVES.iterdir():
        if entry.name != "paper":
            (root / entry.name).symlink_to(entry)
    paper = root / "paper"
    paper.mkdir()
    for entry in (ARCHIVES / "paper").iterdir():
        if entry.name != "metrics.csv":
            (paper / entry.name).symlink_to(entry)
    m = pd.read_csv(ARCHIVES / "paper" / "metrics.csv")
    row = m["case"] == case
    assert row.sum() == 1
    m.loc[row, column] = m.loc[row, column] * factor
    m.to_csv(paper / "metrics.csv", index=False)
    return root


@pytest.mark.parametrize("case, column", [("theta20_Sr8", "pct_not_retained"),
                                          ("theta40_Sr4", "F_max_N")])
def test_a_number_edited_in_an_archive_makes_the_check_fail(tmp_path, case, column):
    archives = _archives_with_edited_paper(tmp_path, case, column, 1.1)
    diffs = check(ROOT, archives=archives)
    assert diffs, f"editing {column} of {case} changed no write-up"
    assert "docs/reproduction.md" in diffs[0]


def test_render_is_deterministic():
    a = render_all(ROOT)
    b = render_all(ROOT)
    assert a == b
    assert set(p.name for p in a) == {"reproduction.md", "design.md", "performance.md"}


def test_a_missing_column_or_case_is_an_error_naming_the_file():
    A = Archives(ARCHIVES)
    with pytest.raises(SourceError, match="paper/metrics.csv.*no_such_column"):
        A.paper.metrics.col("no_such_column")
    with pytest.raises(SourceError, match="paper/metrics.csv.*theta99_Sr1"):
        A.paper.metrics["theta99_Sr1"]
    with pytest.raises(SourceError, match="no row"):
        A.paper.metrics.where(slope=99.0)
    with pytest.raises(SourceError, match="no_such_archive"):
        _ = A.no_such_archive.metrics


def test_filters_print_the_write_ups_units():
    col = Column(pd.Series([1.234, math.nan, 5.0]).to_numpy(), "x", "t.csv")
    assert span(col) == "1.23-5.00"
    assert span(Column(pd.Series([2.001, 1.999]).to_numpy(), "x", "t.csv"), ".1f") == "2.0"
    assert kn(62360.0) == "62.4"
    assert fmt(math.nan) == "-"
    assert fmt(-0.001, ".1f") == "0.0"
    assert fmt(True) == "true"
    assert wilson(5, 5) == "5/5 [0.57, 1.00]"
    assert wilson(0, 5) == "0/5 [0.00, 0.43]"
    with pytest.raises(TypeError, match="column"):
        fmt(col)


def test_the_tables_read_the_archives():
    A = Archives(ARCHIVES)
    from slitflow.writeup import tables

    halt = tables.halt_form(A)
    m = A.paper.metrics["theta40_Sr4"]
    assert f"{m['F_max_N'] / 1e3:.2f}" in halt.split("theta40_Sr4")[1].splitlines()[0]


def test_series_are_decoded_to_physical_values():
    A = Archives(ARCHIVES)
    t = A.paper.series("theta40_closed", "time")
    fx = A.paper.series("theta40_closed", "fx")
    row = A.paper.metrics["theta40_closed"]
    assert 0 <= t[0] < 0.1 and abs(t[-1] - row.t_end) < 0.1
    peak = row.F_max_N
    assert abs(abs(fx).max() - peak) / peak < 0.05


def test_a_list_condition_matches_floats_as_stored():
    """S/r 3 and 6 are stored as 3.0000000000000004 and 6.000000000000001."""
    t = Archives(ARCHIVES).paper.metrics.where(slope=20.0, slit_over_r=[3.0, 6.0, 8.0])
    assert sorted(round(v, 6) for v in t.slit_over_r) == [3.0, 6.0, 8.0]


def test_every_committed_report_folder_has_its_command():
    """A report folder under docs/reproduction is remade by make reports, none by hand."""
    from slitflow.writeup.reports import REPORTS

    folders = {p.parent.name for p in ARCHIVES.glob("*/report.md")}
    assert folders == set(REPORTS)
    for name, args in REPORTS.items():
        assert (ROOT / args[0] / "archive.json").is_file(), name
        out = args[args.index("--out") + 1] if "--out" in args else args[0]
        assert Path(out).name == name


def test_remake_reports_refuses_an_unknown_folder():
    from slitflow.errors import SlitflowError
    from slitflow.writeup.reports import remake_reports

    with pytest.raises(SlitflowError, match="unknown report folder 'nope'"):
        remake_reports(ROOT, ["nope"])
