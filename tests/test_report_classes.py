"""`slitflow report` of a graded archive writes the per-size-class table (classes.csv and the
report's "Per size class" section); a monodisperse one does not. The archive is a copy of
two cases of the committed graded40 archive (real LIGGGHTS runs of a lognormal mix)."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from tests.conftest import PAPER_ARCHIVE, paper_subset, slitflow_cli

GRADED = PAPER_ARCHIVE.parent / "graded40"
CASES = ["theta40_closed", "theta40_S0.3m"]


@pytest.fixture(scope="module")
def graded_report(tmp_path_factory):
    base = tmp_path_factory.mktemp("classes")
    arch = paper_subset(base / "arch", CASES, source=GRADED)
    res = slitflow_cli("report", str(arch), "--out", str(base / "rep"), "--no-figures",
                       "--no-pictures", timeout=900)
    assert res.returncode == 0, res.stderr
    return arch, base / "rep"


def test_classes_csv_accounts_for_every_grain_of_every_class(graded_report):
    arch, rep = graded_report
    t = pd.read_csv(rep / "classes.csv")
    study = json.loads((arch / "study.json").read_text())
    assert sorted(t["case"].unique()) == sorted(CASES)
    m = pd.read_csv(rep / "metrics.csv").set_index("case")
    for cid, g in t.groupby("case"):
        assert list(g["size_class"]) == list(range(1, 9))
        assert g["diameter"].is_monotonic_increasing
        # the passed list and the series' mass flow count the same grains
        assert g["passed_mass"].sum() == pytest.approx(m.loc[cid, "passed_mass"], rel=0.01,
                                                       abs=5.0)
        assert (g["passed_count"] + g["deposit_count"] <= g["released_count"]).all()
    closed = t[t["case"] == "theta40_closed"]
    assert (closed["passed_mass"] == 0).all()
    # kinetic sieving: the closed deposit is inversely graded
    assert closed["deposit_mean_height"].iloc[-1] > closed["deposit_mean_height"].iloc[0] + 0.2
    slit = t[t["case"] == "theta40_S0.3m"]
    assert slit["pct_passed"].between(0, 100).all()
    assert slit["pct_passed"].iloc[-1] > slit["pct_passed"].iloc[0]
    md = (rep / "report.md").read_text()
    assert "## Per size class" in md and "theta40_S0.3m | 8 |" in md
    assert study["name"]


def test_a_monodisperse_archive_has_no_class_table(tmp_path):
    arch = paper_subset(tmp_path / "arch", ["theta40_Sr5"])
    res = slitflow_cli("report", str(arch), "--out", str(tmp_path / "rep"), "--no-figures",
                       "--no-pictures")
    assert res.returncode == 0, res.stderr
    assert not (tmp_path / "rep" / "classes.csv").exists()
    assert "## Per size class" not in (tmp_path / "rep" / "report.md").read_text()
