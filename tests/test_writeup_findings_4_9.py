"""The case-file values findings 4-9 and the graded section quote (slitflow.writeup.tables.
findings_4_9), checked against the committed archives' own tables, and the Markdown reflow."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slitflow.writeup import render_all
from slitflow.writeup.sources import Archives, Column, SourceError
from slitflow.writeup.tables import findings_4_9 as F

ROOT = Path(__file__).resolve().parent.parent
ARCHIVES = ROOT / "docs" / "reproduction"


@pytest.fixture(scope="module")
def A() -> Archives:
    return Archives(ARCHIVES)


def test_passed_at_the_end_is_the_metrics_pct_not_retained(A):
    m = A.paper.metrics.where(closed=False)
    at_end = F.passed_at(A.paper, m, 1e3)
    assert np.allclose(at_end.values, m.pct_not_retained.values, atol=0.02)
    assert F.passed_kg(A.paper, "theta40_Sr5", 0.0) == 0.0


def test_passed_mass_grows_with_time_and_after_adds_up(A):
    times = [5.0, 10.0, 20.0, 40.0, 80.0]
    for case in ("theta30_Sr8", "theta40_Sr5", "theta35_Sr7"):
        v = [F.passed_at(A.paper, case, t) for t in times]
        assert all(b >= a for a, b in zip(v, v[1:], strict=False)), case
        total = float(A.paper.metrics[case]["pct_not_retained"])
        assert F.passed_at(A.paper, case, 20.0) + F.passed_after(A.paper, case, 20.0) == \
            pytest.approx(total, abs=0.02)
    t0 = float(A.paper.metrics["theta40_Sr5"]["t0"])
    assert F.mean_rate(A.paper, "theta40_Sr5", 10.0) == pytest.approx(
        F.passed_kg(A.paper, "theta40_Sr5", 10.0) / (10.0 - t0))


def test_arch_times_use_the_metrics_arch(A):
    """The arch whose times are quoted is the one metrics.csv reports: an arch where the
    table has one, none where it has none, and it stands complete after its first interval
    halts and before the run ends."""
    m = A.paper.metrics.where(closed=False, slope=[30.0, 35.0, 40.0])
    first, complete = F.arch_times(A.paper, m, "first"), F.arch_times(A.paper, m)
    for r, t1, t2 in zip(m.rows, first, complete, strict=True):
        has_arch = float(r["arch_height_over_Hbar"]) > 0
        assert math.isfinite(t2) == has_arch, r["case"]
        if has_arch:
            assert 0 <= t1 <= t2 <= float(r["t_end"]) - float(r["t0"]) + 1e-9
    with pytest.raises(ValueError, match="which"):
        F.arch_times(A.paper, m, "last")


def test_front_peak_ratio_agrees_with_t_lag(A):
    """F_max is in the front's window exactly when t_lag is: the ratio is >= 1 there, <= 1
    otherwise."""
    m = A.paper.metrics.where(slope=[20.0, 30.0, 40.0])
    ratio = F.front_peak_ratio(A.paper, m, window=0.5)
    for r, q in zip(m.rows, ratio, strict=True):
        assert (q >= 1.0) == (float(r["t_lag"]) < 0.5), (r["case"], q, r["t_lag"])


def test_wall_minutes_sum_the_archived_attempts(A):
    status = json.loads(A.graded40.attr("theta40_closed", "status_json"))
    want = sum(a["wall_time_s"] for a in status["attempts"]) / 60
    assert F.wall_minutes(A.graded40, "theta40_closed") == pytest.approx(want)
    assert F.sim_seconds(A.graded40, "theta40_S0.3m") == pytest.approx(100.0, abs=0.01)
    assert F.case_json(A.graded40, "theta40_closed")["derived"]["grading"]["count"] == \
        int(A.graded40.classes.where(case="theta40_closed").released_count.sum)


def test_missing_case_file_names_it(A):
    with pytest.raises(SourceError, match="theta99_Sr1.h5"):
        F.passed_kg(A.paper, "theta99_Sr1", 1.0)


def test_statistics_on_known_columns():
    up = Column(np.array([1.0, 2.0, 3.0, np.nan]), "a", "t.csv")
    down = Column(np.array([9.0, 4.0, 1.0, 7.0]), "b", "t.csv")
    assert F.spearman(up, down) == pytest.approx(-1.0)
    assert F.half_spread_pct(Column(np.array([90.0, 110.0]), "c", "t.csv")) == \
        pytest.approx(10.0)
    assert F.and_list([1.0, 2.0, 3.0]) == "1, 2 and 3"
    assert F.and_list(pd.Series([0.25]), ".2f") == "0.25"


def test_reflow_rewraps_paragraphs_and_items_and_keeps_blocks():
    text = ("A first line\nwith 0.8-1.0 H_bar and\n2 more words.\n\n"
            "* an item\n  that goes on\n* another\n\n| a | b |\n|---|---|\n\n```sh\nx  y\n```\n")
    out = F.reflow(text, width=30)
    assert out.startswith("A first line with 0.8-1.0\nH_bar and 2 more words.\n\n")
    assert "* an item that goes on\n* another" in out
    assert "| a | b |\n|---|---|" in out and "```sh\nx  y\n```" in out
    assert F.reflow(out, width=30) == out


def test_reflow_never_starts_a_line_like_a_markdown_block():
    words = "the value is - 3 or 1. a number # x < 0.001 and + 2 more words follow here"
    out = F.reflow(words, width=14)
    assert len(out.splitlines()) > 1
    for line in out.splitlines():
        assert not re.match(r"^(\d+[.)]|[*+-]|#+|>|\|)(\s|$)", line), line


def test_the_second_packing_seed_paragraph_appears_with_its_archive(tmp_path, A):
    """The finding-7 paragraph on seed 12346 renders only when packing_seed2 is committed;
    a stand-in archive (the seed-12345 settled study) shows it quotes that archive's F/F0."""
    root = tmp_path / "reproduction"
    root.mkdir()
    for entry in ARCHIVES.iterdir():
        (root / entry.name).symlink_to(entry)
    without = render_all(ROOT, archives=root)
    if not (ARCHIVES / "packing_seed2").is_dir():
        assert all("With a second packing seed" not in t for t in without.values())
        (root / "packing_seed2").symlink_to(ARCHIVES / "packing_settled")
    text = " ".join(render_all(ROOT, archives=root)[ROOT / "docs" / "reproduction.md"].split())
    assert "With a second packing seed (12346" in text
    s2 = Archives(root).packing_seed2.metrics.where(slope=20.0, slit_over_r=3.0)
    assert f"gives F_max/F0 = {s2.F_over_F0.max:.2f}" in text
