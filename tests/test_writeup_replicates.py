"""The replicate, design-replicate and two-slit numbers of docs/reproduction.md, checked
against the committed archives read another way (their metrics.csv, the case files' own
columns), and the claim check that stops a render when a rerun makes a sentence false."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slitflow.errors import SlitflowError
from slitflow.writeup import render_all
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables import replicates as R
from slitflow.writeup.tables import two_slits as T2

ROOT = Path(__file__).resolve().parent.parent
ARCHIVES = ROOT / "docs" / "reproduction"
CELLS = [(s, sr) for s in (30.0, 35.0, 40.0) for sr in (4.0, 5.0, 6.0)]


@pytest.fixture(scope="module")
def A():
    return Archives(ARCHIVES)


def _design_cases(folder: str) -> pd.DataFrame:
    d = pd.read_csv(ARCHIVES / folder / "design.csv")
    d = d[(d["level"] == "case") & ~d["closed"].astype(str).eq("True")]
    return d


def _in_cells(d: pd.DataFrame) -> pd.DataFrame:
    keep = np.zeros(len(d), bool)
    for s, sr in CELLS:
        keep |= np.isclose(d["slope"], s) & np.isclose(d["slit_over_r"], sr)
    return d[keep]


def test_still_discharging_is_every_unjammed_run_the_end_time_stopped(A):
    """The list matches the source archives' metrics.csv (reason end_time, not jammed)."""
    want = set()
    for _, r in _in_cells(_design_cases("design")).iterrows():
        m = pd.read_csv(ARCHIVES / r["source"] / "metrics.csv").set_index("case")
        row = m.loc[r["case"]]
        if row["reason"] == "end_time" and not bool(row["jammed"]):
            want.add((r["source"], r["case"]))
    got = R.still_discharging(A)
    assert {(g.source, g.case) for g in got} == want
    assert len(want) >= 1
    for g in got:
        assert g.end_time == 100.0
        assert g.rate > 0, f"{g.case} listed as discharging but its passed mass is flat"


def test_decoded_series_agree_with_metrics(A):
    """The passed mass at the end of the decoded series is the metrics' %nr, and a run that
    jammed passes nothing after t_clog."""
    for folder, case in [("replicates", "theta40_Sr5_rep1"), ("paper", "theta40_Sr6")]:
        m = A.folder(folder).metrics[case]
        s = R.case_tables(A, folder, case).series
        pct = 100 * s["passed_mass"].iloc[-1] / m["released_mass"]
        assert pct == pytest.approx(m["pct_not_retained"], rel=1e-6)
    m = A.paper.metrics["theta40_Sr6"]
    quiet = float(m["t_end"]) - float(m["t_clog"]) - 0.05
    assert R.discharge_rate(A, "paper", "theta40_Sr6", window=quiet) == 0.0
    assert R.discharge_rate(A, "replicates", "theta40_Sr5_rep1") > 1.0


def test_latest_jam_is_the_largest_t_clog_of_the_cells(A):
    d = _in_cells(_design_cases("design"))
    d = d[d["jammed"].astype(str) == "True"]
    late = R.latest_jam(A)
    assert float(late["t_clog"]) == pytest.approx(d["t_clog"].max())


def test_design_runs_keeps_slit_ratios_that_are_not_exact_integers(A):
    d = _design_cases("design")
    six = d[np.isclose(d["slope"], 30.0) & np.isclose(d["slit_over_r"], 6.0)]
    assert (six["slit_over_r"] != 6.0).any(), "the archive no longer has an inexact S/r"
    assert len(R.design_runs(A, 30.0, [4.0, 6.0])) == len(six) + len(
        d[np.isclose(d["slope"], 30.0) & np.isclose(d["slit_over_r"], 4.0)])


def test_mixed_cells_count_both_outcomes(A):
    d = _design_cases("design_retained50")
    for m in R.mixed_cells(A, "design_retained50"):
        g = d[np.isclose(d["slope"], m.slope) & np.isclose(d["S_over_D"], m.S_over_D)]
        assert (m.clogged, m.n) == ((g["jammed"].astype(str) == "True").sum(), len(g))
        assert 0 < m.clogged < m.n


@pytest.mark.parametrize("folder", ["design", "design_retained50"])
def test_covariate_refit_over_30_40_reproduces_the_report(A, folder):
    """Refitted over the report's own span of slopes, the model gives design.csv's rows."""
    d = pd.read_csv(ARCHIVES / folder / "design.csv")
    rows = d[(d["level"] == "slope") & (d["model"] == "slope covariate")].set_index("slope")
    for r in R.covariate_fit(A, folder, fit_slopes=(30.0, 40.0)):
        want = rows.loc[r["slope"]]
        for col in ("Sc_over_D_50", "Sc_over_D_50_low", "Sc_over_D_50_high", "mcfadden_r2"):
            assert r[col] == pytest.approx(want[col], rel=1e-6), (folder, r["slope"], col)
        assert r["n"] == want["n"]


def test_replicate_table_rows_agree_with_the_pooled_replicates_csv(A):
    text = R.replicate_table(A)
    lines = [x for x in text.splitlines()[2:]]
    assert len(lines) == len(R.REPLICATE_CELLS)
    pooled = pd.read_csv(ARCHIVES / "replicates" / "replicates.csv")
    for line, (slope, sr) in zip(lines, R.REPLICATE_CELLS, strict=True):
        runs = R.replicate_runs(A, slope, sr)
        p = pooled[np.isclose(pooled["slope"], slope) & np.isclose(pooled["slit_over_r"], sr)]
        assert int(p["n"].iloc[0]) == len(runs)
        assert int(p["n_jammed"].iloc[0]) == runs.count(jammed=True)
        assert line.count("free at") == len(runs) - runs.count(jammed=True)


def test_expect_returns_nothing_or_names_the_claim():
    assert R.expect(True, "x") == ""
    with pytest.raises(SlitflowError, match="no longer holds.*all three jam"):
        R.expect(False, "all three jam")


def _archives_with(tmp_path: Path, folder: str, case: str, column: str, value) -> Path:
    root = tmp_path / "reproduction"
    root.mkdir()
    for entry in ARCHIVES.iterdir():
        if entry.name != folder:
            (root / entry.name).symlink_to(entry)
    (root / folder).mkdir()
    for entry in (ARCHIVES / folder).iterdir():
        if entry.name != "metrics.csv":
            (root / folder / entry.name).symlink_to(entry)
    m = pd.read_csv(ARCHIVES / folder / "metrics.csv")
    m.loc[m["case"] == case, column] = value
    m.to_csv(root / folder / "metrics.csv", index=False)
    return root


def test_a_rerun_that_makes_a_sentence_false_stops_the_render(tmp_path):
    """If a 40 deg S/r 5 replicate that was free jammed, "only the paper seed jams" is false:
    the render names the claim instead of writing it."""
    archives = _archives_with(tmp_path, "replicates", "theta40_Sr5_rep1", "jammed", True)
    with pytest.raises(R.ClaimError, match="40 deg S/r 5"):
        render_all(ROOT, archives=archives)


def test_slit_sides_split_every_passed_grain_near_its_slit(A):
    for folder in T2.ARCHIVES.values():
        for case in A.folder(folder).metrics.case:
            t = R.case_tables(A, folder, case)
            sides = T2.slit_sides(A, folder, case)
            assert sum(s["grains"] for s in sides) == len(t.passed) == int(
                t.series["passed_count"].iloc[-1])
            slits = t.case_json["derived"]["barrier"]["slits"]
            centre = float(t.case_json["parameters"]["geometry"]["width"]) / 2
            y = t.passed["y"].to_numpy()
            # two slits symmetric about the centre line: nearest slit = side of the line
            assert sides[0]["grains"] == int((y < centre).sum())
            for (lo, hi), side in zip(slits, (y < centre, y >= centre), strict=True):
                assert abs(np.median(y[side]) - (lo + hi) / 2) < 0.15, (folder, case)
            assert max(s["t_last"] for s in sides) == pytest.approx(
                float(A.folder(folder).metrics[case]["t_clog"]), abs=0.01)


def test_two_slit_rows_pair_each_case_with_its_one_slit_and_narrow_slit(A):
    T = T2.two_slit_rows(A)
    assert len(T) == 8
    for r in T:
        assert r["open_over_r"] == pytest.approx(2 * r["each_over_r"])
        narrow = A.paper.metrics[T2.narrow_case(r["slope"], r["each_over_r"])]
        assert r["pct_not_retained_narrow"] == narrow["pct_not_retained"]
        assert 0 <= r["pct_at_peak"] <= r["pct_not_retained"]
        assert 0 <= r["pct_at_peak_baseline"] <= r["pct_not_retained_baseline"]
    diffs = T2.spacing_differences(T)
    assert len(diffs) == 4 and min(diffs) >= 0


def test_profile_sets_are_quoted_and_read_back_as_design_csv_gives_them(A):
    """A union of pieces reads back piece by piece; a row without the set column falls back
    to [low, high]; the committed per-slope rows read back to their low/high ends."""
    row = pd.Series({"Sc_over_D_50_set": "(-inf, 0.94] ∪ [4.06, inf)"})
    assert R.set_pieces(row) == [(-np.inf, 0.94), (4.06, np.inf)]
    old = pd.Series({"Sc_over_D_90_low": -np.inf, "Sc_over_D_90_high": 3.4})
    assert R.critical_set(old, "90") == "[-inf, 3.40]"
    assert R.critical_set(pd.Series({"Sc_over_D_50_low": np.nan,
                                     "Sc_over_D_50_high": np.nan})) == "-"
    d = pd.read_csv(ARCHIVES / "design" / "design.csv")
    for _, r in d[(d["level"] == "slope") & (d["status"] == "fitted")].iterrows():
        pieces = R.set_pieces(r)
        assert pieces[0][0] == pytest.approx(r["Sc_over_D_50_low"], abs=5e-3)
        assert pieces[-1][1] == pytest.approx(r["Sc_over_D_50_high"], abs=5e-3)
