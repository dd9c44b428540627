"""``slitflow report --baseline``: a two-slit study set beside the one-slit study of the same
open width, with F0 from the baseline's closed barrier; and the barrier layout keeps one-slit
and two-slit cases of the same slit width apart as replicates."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from slitflow.metrics.baseline import COMPARISON_COLUMNS, baseline_comparison
from slitflow.metrics.study import compute_study, replicate_summary
from tests.conftest import private_copy, slitflow_cli

TWO_SLITS = """preset = "smoke"
[study]
name = "twoslit"
[barrier]
slit_count = 2
slit_spacing = 0.2
[sweep]
slit_over_r = [2.0, 4.0]
closed_reference = false
"""


@pytest.fixture(scope="module")
def two_slit_ran(tmp_path_factory, has_liggghts):
    root = tmp_path_factory.mktemp("twoslit")
    (root / "twoslit.toml").write_text(TWO_SLITS)
    study = root / "twoslit"
    res = slitflow_cli("prepare", str(root / "twoslit.toml"), "--out", str(study))
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("run", str(study), "--quiet")
    assert res.returncode == 0, res.stderr + res.stdout
    return study


@pytest.mark.liggghts
def test_two_slits_beside_the_one_slit_of_the_same_open_width(two_slit_ran, smoke_ran, tmp_path):
    base = private_copy(smoke_ran, tmp_path)
    res = slitflow_cli("report", "--no-pictures", str(two_slit_ran), "--no-vtk", "--no-h5", "--baseline",
                       str(base))
    assert res.returncode == 0, res.stderr
    assert "1 case(s) paired" in res.stdout

    cmp = pd.read_csv(two_slit_ran / "comparison.csv")
    assert list(cmp.columns) == COMPARISON_COLUMNS
    # two slits of 2 r are paired with the one slit of 4 r; two of 4 r have no partner
    assert len(cmp) == 1
    row = cmp.iloc[0]
    assert row["case"] == "theta40_Sr2" and row["baseline_case"] == "theta40_Sr4"
    assert row["slit_count"] == 2 and row["baseline_slit_count"] == 1
    assert math.isclose(row["open_over_r"], 4.0, rel_tol=1e-9)

    own = pd.read_csv(two_slit_ran / "metrics.csv").set_index("case")
    ref = pd.read_csv(base / "metrics.csv").set_index("case") if (
        base / "metrics.csv").exists() else compute_study(base)[0].set_index("case")
    f0 = ref.loc["theta40_closed", "F_max_N"]
    assert f0 > 0
    assert own["F0_N"].tolist() == pytest.approx([f0, f0])
    assert own.loc["theta40_Sr2", "F_over_F0"] == pytest.approx(
        own.loc["theta40_Sr2", "F_max_N"] / f0)
    assert row["F_max_ratio"] == pytest.approx(
        own.loc["theta40_Sr2", "F_max_N"] / ref.loc["theta40_Sr4", "F_max_N"])
    assert row["pct_not_retained_baseline"] == pytest.approx(
        ref.loc["theta40_Sr4", "pct_not_retained"])

    report = (two_slit_ran / "report.md").read_text()
    assert "## Against the baseline" in report and "F0 of 2 case(s) from the closed" in report
    assert (two_slit_ran / "figures" / "baseline_comparison.png").stat().st_size > 0

    # without the baseline the two-slit study has no F0 and no comparison table
    res = slitflow_cli("report", "--no-pictures", str(two_slit_ran), "--no-vtk", "--no-h5", "--no-figures",
                       "--out", str(tmp_path / "alone"))
    assert res.returncode == 0, res.stderr
    alone = pd.read_csv(tmp_path / "alone" / "metrics.csv")
    assert alone["F0_N"].isna().all() and not (tmp_path / "alone" / "comparison.csv").exists()


@pytest.mark.liggghts
def test_one_and_two_slits_of_one_width_are_not_replicates(two_slit_ran, smoke_ran):
    one, _ = compute_study(smoke_ran)
    two, _ = compute_study(two_slit_ran)
    assert set(one["slit_count"]) == {1} and set(two["slit_count"]) == {2}
    assert (two["open_width"] == 2 * two["slit_width"]).all()
    summary = replicate_summary(pd.concat([one, two], ignore_index=True))
    at4 = summary[(summary["slit_over_r"].round(3) == 4.0) & ~summary["closed"].astype(bool)]
    assert sorted(at4["slit_count"]) == [1, 2] and (at4["n"] == 1).all()


def _rows(**cols) -> pd.DataFrame:
    n = len(next(iter(cols.values())))
    base = dict(state=["done"] * n, closed=[False] * n, model=["hooke"] * n,
                rolling=["cdt"] * n, slope=[30.0] * n, seed=[1] * n, slit_spacing=[0.0] * n,
                slit_count=[1] * n, jammed=[True] * n, arch_height_over_Hbar=[0.5] * n,
                F_max_N_avg=[1.0] * n, F_over_F0=[0.9] * n, M_max_over=[1.0] * n,
                t_lag=[1.0] * n, pct_not_retained=[10.0] * n, F_max_N=[100.0] * n)
    base.update(cols)
    return pd.DataFrame(base)


def test_a_partner_needs_the_same_seed_slope_and_open_width():
    study = _rows(case=["a", "b", "c"], slit_width=[0.1, 0.1, 0.1], slit_over_r=[2.0] * 3,
                  slit_count=[2] * 3, open_width=[0.2, 0.2, 0.2], seed=[1, 2, 1],
                  slope=[30.0, 30.0, 40.0], F_max_N=[150.0, 150.0, 150.0])
    base = _rows(case=["x", "y", "closed"], slit_width=[0.2, 0.3, 0.0],
                 slit_over_r=[4.0, 6.0, 0.0], open_width=[0.2, 0.3, 0.0],
                 closed=[False, False, True], F_max_N=[120.0, 100.0, 200.0],
                 pct_not_retained=[4.0, 30.0, 0.0])
    got = baseline_comparison(study, base)
    assert got["case"].tolist() == ["a"] and got["baseline_case"].tolist() == ["x"]
    assert got.loc[0, "F_max_ratio"] == pytest.approx(150.0 / 120.0)
    assert got.loc[0, "pct_not_retained_diff"] == pytest.approx(6.0)
    assert got.loc[0, "open_over_r"] == pytest.approx(4.0)
    pending = study.assign(state="pending")
    assert baseline_comparison(pending, base).empty


def test_a_baseline_that_is_not_a_study_is_refused(tmp_path, smoke_study):
    res = slitflow_cli("report", str(smoke_study), "--baseline", str(tmp_path / "nope"))
    assert res.returncode == 2 and "not a prepared study" in res.stderr
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (smoke_study / "comparison.csv").exists()
