"""`slitflow report` on an archive alone writes design.csv, the "Design" section and the design
figures. The small archive is a subset of the committed reproduction archive (real Table-1
LIGGGHTS cases), copied so that nothing is written into docs/reproduction."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.conftest import paper_subset, slitflow_cli

CASES = [f"theta{s}_{c}" for s in (30, 40) for c in ("closed", "Sr4", "Sr5", "Sr6", "Sr8")]
FIGURES = ["design_chart", "design_alpha_vs_froude", "design_energy_vs_SD",
           "design_time_to_clog"]


@pytest.fixture(scope="module")
def small_archive(tmp_path_factory) -> Path:
    return paper_subset(tmp_path_factory.mktemp("design") / "arch", CASES)


def _not_blank(png: Path) -> None:
    from PIL import Image

    a = np.asarray(Image.open(png).convert("RGB"), float)
    assert a.shape[0] > 100 and a.shape[1] > 100
    ink = (a.sum(axis=2) < 600).mean()   # not white
    assert ink > 0.01, f"{png.name}: {ink:.3%} of the pixels drawn"
    assert len(np.unique(a.reshape(-1, 3), axis=0)) > 20, f"{png.name}: too few colours"


def test_report_of_an_archive_writes_design_csv_and_figures(small_archive, tmp_path):
    out = tmp_path / "rep"
    res = slitflow_cli("report", "--no-pictures", str(small_archive), "--out", str(out))
    assert res.returncode == 0, res.stderr
    d = pd.read_csv(out / "design.csv")
    assert set(d["level"]) == {"slope", "case"}
    slopes = d[d["level"] == "slope"]
    assert sorted(slopes.loc[slopes["model"] == "per slope", "slope"]) == [30.0, 40.0]
    assert set(slopes["model"]) == {"per slope", "slope covariate"}
    assert slopes["status"].isin(["fitted", "separated", "one outcome"]).all()
    assert (slopes["n"] == 4).sum() == 2 and (slopes["n"] == 8).sum() == 2
    fitted = slopes[slopes["status"] == "fitted"]
    for tag in ("50", "90"):
        assert (fitted[f"Sc_over_D_{tag}_low"] <= fitted[f"Sc_over_D_{tag}"]).all()
        assert (fitted[f"Sc_over_D_{tag}"] <= fitted[f"Sc_over_D_{tag}_high"]).all()
        # the set as text: every piece, its ends within low-high
        for _, r in fitted.iterrows():
            text = r[f"Sc_over_D_{tag}_set"]
            assert text.startswith(("[", "(")) and text.endswith(("]", ")"))
            assert (text.startswith("(-inf") == (r[f"Sc_over_D_{tag}_low"] == -math.inf))
    cov = fitted[fitted["model"] == "slope covariate"]   # the slope coefficient's test
    assert cov["b_covariate_p_lr"].between(0, 1).all()
    assert (cov["b_covariate_low"] <= cov["b_covariate"]).all()
    assert slopes.loc[slopes["status"] != "fitted", "b_covariate_p_lr"].isna().all()
    sep = slopes[slopes["status"].isin(["separated", "one outcome"])]
    assert (sep["bracket_low"] < sep["bracket_high"]).all()

    cases = d[d["level"] == "case"].set_index("case")
    assert sorted(cases.index) == sorted(CASES)
    assert (cases[["alpha", "kappa", "phi_approach", "deposit_height"]] > 0).all().all()
    assert cases["phi_approach"].lt(0.74).all() and cases["phi_deposit"].lt(0.74).all()
    op = cases[~cases["closed"].astype(bool)]
    assert (op["E_pass_over_KE_peak"].between(0, 1)).all()
    assert (op["E_pass_J"] > 0).all()
    # the sliding-block balance of the retained mass, from the case's own columns
    m = pd.read_csv(out / "metrics.csv").set_index("case").loc[cases.index]
    th = np.radians(cases["slope"])
    w = m["retained_mass"] * 9.81
    assert np.allclose(cases["W_downslope_N"], w * np.sin(th))
    assert np.allclose(cases["W_basal_limit_N"], w * (np.sin(th) - 0.577 * np.cos(th)))
    assert np.allclose(cases["F_st_over_W_downslope"], cases["F_st_N"] / (w * np.sin(th)))
    assert (cases["mu_b"] == 0.577).all()
    lid = cases["deposit_height"] >= 1.35 - 0.1
    assert (cases["deposit_at_lid"].astype(bool) == lid).all()
    # the same numbers as metrics.csv, which carries them per case too
    assert np.allclose(m["alpha"], cases["alpha"])

    md = (out / "report.md").read_text()
    assert "## Design" in md and "S_c/D (P=0.5)" in md and "E_pass/KE_peak" in md
    assert "F_st/(W sin θ)" in md and "deposit at lid" in md
    for name in FIGURES:
        assert f"figures/{name}.png" in md
        _not_blank(out / "figures" / f"{name}.png")
        assert (out / "figures" / f"{name}.svg").stat().st_size > 1000
    assert not (small_archive / "design.csv").exists()   # --out: the archive is untouched


def test_a_bracket_open_on_one_side_reads_as_an_inequality():
    from slitflow.report.design import _bracket

    assert _bracket(4.0, 6.0) == "4.00–6.00"
    assert _bracket(-math.inf, 5.0) == "< 5.00"
    assert _bracket(8.0, math.inf) == "> 8.00"
    assert _bracket(None, None) == _bracket(-math.inf, math.inf) != "> −∞"
