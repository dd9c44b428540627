"""The case-file values and tables of the reproduction's archive, fidelity and first three
findings (``slitflow.writeup.tables.case_series`` and ``fidelity``), read from the committed
archives: each is checked against what the report computes from the same case file, or
against a balance the archive must satisfy."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slitflow.archive.layout import read_case_file
from slitflow.metrics.case import metrics_from_tables
from slitflow.writeup import render_all
from slitflow.writeup.sources import Archives, SourceError
from slitflow.writeup.tables import case_series as cs
from slitflow.writeup.tables import fidelity

ROOT = Path(__file__).resolve().parent.parent
ARCHIVES = ROOT / "docs" / "reproduction"


@pytest.fixture(scope="module")
def A() -> Archives:
    return Archives(ARCHIVES)


@pytest.mark.parametrize("case", ["theta20_Sr6", "theta40_Sr4", "theta10_Sr9", "theta20_Sr10"])
def test_arch_stop_times_are_the_reports(A, case):
    """The fast path (three frame datasets and t0 from metrics.csv) gives the markers that
    stage (b) of the metrics gives from the whole case file."""
    full = metrics_from_tables(read_case_file(ARCHIVES / "paper" / "cases" / f"{case}.h5", case))
    want = [float(v) for v, ok in zip(full.arch.t_stop_minus_t0, full.arch.halted_end,
                                      strict=True) if ok]
    assert cs.arch_stop_times(A.paper, case) == pytest.approx(want, abs=1e-9)
    n = len(want)
    assert n >= round(10 * float(A.paper.metrics[case]["arch_height_over_Hbar"]))


def test_passed_values_agree_with_metrics_and_each_other(A):
    m = A.paper.metrics
    for r in m.where(closed=False):
        c = r["case"]
        end = cs.passed_pct_at(A.paper, c, 1e9)
        assert end == pytest.approx(float(r["pct_not_retained"]), abs=1e-6)
        by_grains = 100.0 * cs.passed_grains(A.paper, c) * cs.grain_mass(A.paper, c) \
            / cs.released_mass(A.paper, c)
        assert by_grains == pytest.approx(end, abs=100.0 * cs.grain_mass(A.paper, c)
                                          / cs.released_mass(A.paper, c))
        if str(r["jammed"]) == "True" and cs.passed_grains(A.paper, c):
            # t_clog is the series row after which less than half a grain passes: the last
            # crossing, to the series interval (5 ms)
            assert cs.last_pass(A.paper, c) == pytest.approx(float(r["t_clog"]), abs=0.011)
        assert cs.passed_pct_at(A.paper, c, 0.0) == 0.0


def test_pauses_and_quiet_spell_partition_the_passing(A):
    c = "theta20_Sr8"
    p = cs.pauses(A.paper, c)
    assert p == sorted(p, key=lambda d: -d["length"])
    assert len(p) == cs.passed_grains(A.paper, c) - 1
    span = cs.last_pass(A.paper, c) - cs.first_pass(A.paper, c)
    assert sum(d["length"] for d in p) == pytest.approx(span, abs=1e-6)
    assert 0 < cs.quiet_at_end(A.paper, c) < cs.end_time(A.paper, c)


def test_last_frame_mass_balances_with_the_passed_mass(A):
    """Everything upstream of the barrier plus what passed is the released mass (grains
    deleted past the gauge are counted as passed; between the barrier and the gauge lie a
    few grains at most)."""
    for c in ["theta40_closed", "theta40_Sr6", "theta10_Sr2"]:
        upstream = cs.mass_near_barrier(A.paper, c, distance=1e3)
        passed = float(A.paper.metrics[c]["pct_not_retained"])
        grain = 100.0 * cs.grain_mass(A.paper, c) / cs.released_mass(A.paper, c)
        assert upstream + passed == pytest.approx(100.0, abs=20 * grain)
        assert cs.mass_near_barrier(A.paper, c, 1.0) <= upstream
        assert cs.upstream_quantile(A.paper, c, 0.5) < cs.front_x(A.paper, c)
    # a grain pressed on a closed barrier overlaps its face by less than a tenth of its radius
    assert cs.front_x(A.paper, "theta40_closed") <= 8.0 + 5e-3


def test_a_static_load_needs_a_grain_at_the_barrier(A):
    for r in A.paper.metrics.where(closed=True):
        n = cs.grains_at_barrier(A.paper, r["case"])
        assert (n > 0) == (float(r["F_st_N"]) > 0)
    # grains standing in the slit opening are not on the barrier's face
    t = read_case_file(ARCHIVES / "paper" / "cases" / "theta10_Sr2.h5", "theta10_Sr2")
    x, r, y = (np.asarray(t.final.columns[k], float) for k in ("x", "radius", "y"))
    (lo, hi), = t.case_json["derived"]["barrier"]["slits"]
    front = (x < 8.0) & (x + r >= 8.0 - 1e-3)
    in_slit = front & (y > lo) & (y < hi)
    assert in_slit.any()
    assert cs.grains_at_barrier(A.paper, "theta10_Sr2") == int((front & ~in_slit).sum())


def test_attempts_and_wall_times(A):
    at = cs.attempts(A.paper, "theta10_Sr6")
    assert [a["mode"] for a in at] == ["fresh", "resume"]
    assert at[0]["reason"] == "interrupted"
    assert at[1]["from_time"] <= at[0]["to_time"]
    assert cs.wall_minutes(A.paper, "theta10_Sr6") == pytest.approx(
        sum(a["minutes"] for a in at))
    assert math.isnan(cs.wall_minutes(A.paper, "theta40_Sr4"))
    assert "theta40_Sr4" in fidelity.resumed_cases(A.paper)
    table = fidelity.costs(A)
    row40 = next(line for line in table.splitlines() if line.startswith("| 40 deg"))
    assert "resumed" in row40
    with pytest.raises(SourceError, match="no such case file"):
        cs.attempts(A.paper, "theta99_Sr1")


def test_packing_table_sets_each_settled_case_beside_its_lattice_case(A):
    table = fidelity.packing(A, "packing_settled")
    rows = table.splitlines()[2:]
    settled = A.packing_settled.metrics
    assert len(rows) == 2 * len(settled)
    s, lat = A.packing_settled.metrics["theta20_Sr6"], A.paper.metrics["theta20_Sr6"]
    f0 = A.packing_settled.metrics["theta20_closed"]["F_max_N"]
    line = next(r for r in rows if r.startswith("| 20 deg S/r 6 | settled"))
    assert f"| {s['F_max_N'] / f0:.2f} |" in line
    assert f"| {s['pct_not_retained']:.2f} |" in line
    lline = next(r for r in rows if r.startswith("| 20 deg S/r 6 | lattice"))
    assert f"| {lat['pct_not_retained']:.2f} |" in lline
    d = fidelity.packing_delta(A, "packing_settled", "F_max_N", 40.0, closed=False)
    assert len(d) == 2 and d.max < 0


def test_unchanged_by_rerun_sees_an_edited_value(tmp_path, A):
    same = fidelity.unchanged_by_rerun(A)
    assert same and set(same) <= set(fidelity.reruns(A))
    root = tmp_path / "reproduction"
    root.mkdir()
    for entry in ARCHIVES.iterdir():
        if entry.name != "paper_halt_v1.csv":
            (root / entry.name).symlink_to(entry)
    v1 = pd.read_csv(ARCHIVES / "paper_halt_v1.csv")
    v1.loc[v1["case"] == same[0], "F_max_N"] *= 1.001
    v1.to_csv(root / "paper_halt_v1.csv", index=False)
    assert fidelity.unchanged_by_rerun(Archives(root)) == same[1:]


def test_pending_counts_entries_and_refuses_a_bad_file(tmp_path, A):
    assert fidelity.pending(A) == sum(
        len(v) for v in json.loads((ARCHIVES / "pending.json").read_text()).values())
    (tmp_path / "pending.json").write_text('{"paper": {"theta10_Sr2": "stale"}, "x": {}}')
    assert fidelity.pending(Archives(tmp_path)) == 1
    (tmp_path / "pending.json").write_text("[1, 2]")
    with pytest.raises(SourceError, match="pending.json"):
        fidelity.pending(Archives(tmp_path))


def test_runs_of_names_consecutive_values():
    assert fidelity.runs_of([2.0, 3.0, 4.0, 5.0, 7.0, 8.0, 9.0]) == "2-5 and 7-9"
    assert fidelity.runs_of([6.000000000000001, 10.0]) == "6 and 10"
    assert fidelity.runs_of([2, 4, 6]) == "2, 4 and 6"
    assert fidelity.runs_of([]) == "none"


def _settled_copy(src: pd.DataFrame, case_map: dict[str, tuple[str, float]], seed: int,
                  pending: str | None = None) -> pd.DataFrame:
    """Rows of packing_settled/metrics.csv under new case ids and S/r (a stand-in for an
    archive still to come); ``pending`` marks one case as not done."""
    rows = []
    for new, (old, sr) in case_map.items():
        r = src[src["case"] == old].iloc[0].copy()
        r["case"], r["seed"] = new, seed
        if sr:
            r["slit_over_r"] = sr
        if new == pending:
            r["state"] = "pending"
            for c in ("pct_not_retained", "F_max_N", "t_clog", "arch_height_over_Hbar"):
                r[c] = np.nan
        rows.append(r)
    return pd.DataFrame(rows)


def test_the_new_packing_archives_are_quoted_when_they_arrive(tmp_path):
    """With packing_settled20 and packing_seed2 present, the write-up quotes their cases
    beside the lattice ones and finding 3 points to them instead of "not tested"."""
    root = tmp_path / "reproduction"
    root.mkdir()
    for entry in ARCHIVES.iterdir():
        if entry.name not in ("packing_settled20", "packing_seed2"):
            (root / entry.name).symlink_to(entry)
    src = pd.read_csv(ARCHIVES / "packing_settled" / "metrics.csv")
    s20 = _settled_copy(src, {"theta20_Sr8": ("theta20_Sr6", 8.0),
                              "theta20_Sr9": ("theta20_Sr3", 9.0),
                              "theta20_Sr10": ("theta20_Sr6", 10.0)}, 12345,
                        pending="theta20_Sr10")
    seed2 = _settled_copy(src, {"theta20_closed": ("theta20_closed", 0.0),
                                "theta20_Sr3": ("theta20_Sr3", 0.0)}, 12346)
    seed2.loc[seed2["case"] == "theta20_closed", "F_max_N"] = 7000.0
    for name, frame in (("packing_settled20", s20), ("packing_seed2", seed2)):
        (root / name).mkdir()
        frame.to_csv(root / name / "metrics.csv", index=False)
    text = next(t for p, t in render_all(ROOT, archives=root).items()
                if p.name == "reproduction.md")
    flat = " ".join(text.split())  # the write-up is reflowed: compare words, not lines
    assert "**The settled packing at 20 deg, S/r 8-10**" in flat
    assert "2 of its 3 cases done" in flat
    lattice8 = pd.read_csv(ARCHIVES / "paper" / "metrics.csv").set_index("case").loc[
        "theta20_Sr8"]
    item = flat.split("* 20 deg S/r 8: settled")[1].split("* ")[0]
    assert f"lattice (seed 12345) {lattice8['pct_not_retained']:.2f} % passed" in item
    assert "* 20 deg S/r 10: settled" not in flat
    ratio = float(seed2.loc[seed2["case"] == "theta20_Sr3", "F_max_N"].iloc[0]) / 7000.0
    row = next(t for t in text.splitlines()
               if t.startswith("| 20 deg S/r 3 | settled | 12346"))
    assert f"| {ratio:.2f} |" in row
    assert "packing_settled20/`, one run each)" in flat
    assert "At S/r 8 it gives" in flat and "At S/r 9 it gives" in flat
    assert "S/r 10 with the settled block is not yet archived" in flat
    assert "no settled case at S/r 7-10 is archived" not in flat
    if "packing_settled20" not in Archives(ARCHIVES).names:
        assert "no settled case at S/r 7-10 is archived" in " ".join(
            (ROOT / "docs" / "reproduction.md").read_text().split())


def test_missing_case_file_is_named(A):
    with pytest.raises(SourceError, match="theta99_Sr1"):
        cs.passed_pct_at(A.paper, "theta99_Sr1", 10.0)
