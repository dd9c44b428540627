"""A graded case end to end: ``slitflow prepare`` and ``slitflow run`` with the real LIGGGHTS
(a lognormal mix of a few hundred grains in four size classes, a second of flow), then the
metrics row."""

from __future__ import annotations

import json

import numpy as np
import pytest

from slitflow import physics
from slitflow.metrics.case import case_metrics
from tests.conftest import prepared_study, slitflow_cli

GRADED = """
preset = "smoke"
[study]
name = "gradedsmoke"
[particles]
packing = "settled"
distribution = "lognormal"
d50 = 0.1
spread = 0.4
d_min = 0.06
d_max = 0.16
size_classes = 4
settle_max_time = 1.0
[sweep]
slit_over_r = [6.0]
closed_reference = false
[run]
end_time = 0.6
"""
CASE = "theta40_Sr6"


def _frame(path):
    """Rows of a dump: id type x y z vx vy vz omegax omegay omegaz radius mass."""
    return np.loadtxt(path, skiprows=9, ndmin=2)


@pytest.fixture(scope="module")
def graded_ran(tmp_path_factory, has_liggghts):
    study = prepared_study(tmp_path_factory.mktemp("graded"), "gradedsmoke", GRADED)
    res = slitflow_cli("run", str(study), "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    return study / CASE


@pytest.mark.liggghts
def test_graded_case_releases_the_target_mass_in_its_size_classes(graded_ran):
    manifest = json.loads((graded_ran / "case.json").read_text())
    gr = manifest["derived"]["grading"]
    assert gr["percentiles_by"] == "mass"
    assert gr["d_min"] <= gr["d10"] < gr["d50"] < gr["d90"] <= gr["d_max"]
    classes = gr["classes"]
    assert len(classes) == 4 and sum(c["count"] for c in classes) == gr["count"]
    density = manifest["parameters"]["particles"]["density"]
    largest = physics.sphere_mass(gr["d_max"], density)
    assert gr["target_mass"] == pytest.approx(150 * physics.sphere_mass(0.1, density))
    assert gr["target_mass"] <= gr["released_mass"] < gr["target_mass"] + largest
    # what LIGGGHTS holds at the gate's removal: the drawn grains, four grain types with the
    # classes' diameters and masses, the released mass
    first = _frame(graded_ran / "post/particles_0.dump")
    assert len(first) == gr["count"]
    types = first[:, 1].astype(int)
    assert set(types) == {c["type"] for c in classes if c["count"]}
    for c in classes:
        rows = first[types == c["type"]]
        assert len(rows) == c["count"]
        np.testing.assert_allclose(rows[:, 11], 0.5 * c["diameter"], rtol=1e-5)
        np.testing.assert_allclose(rows[:, 12], physics.sphere_mass(c["diameter"], density),
                                   rtol=1e-5)
    assert first[:, 12].sum() == pytest.approx(gr["released_mass"], rel=1e-5)
    # LIGGGHTS was given K + 1 atom types and the (K + 1) x (K + 1) tables
    assert "5 atom types" in (graded_ran / "particles.data").read_text()
    assert "peratomtypepair 5 " in (graded_ran / "in.slitflow").read_text()
    assert "ERROR" not in (graded_ran / "log.liggghts").read_text()


@pytest.mark.liggghts
def test_graded_case_metrics_are_in_d50(graded_ran):
    manifest = json.loads((graded_ran / "case.json").read_text())
    gr = manifest["derived"]["grading"]
    res = case_metrics(graded_ran)
    row = res.row
    assert res.ok and row["state"] == "done", row["flags"]
    s = manifest["case"]["slit_width"]
    assert s == pytest.approx(3.0 * gr["curve"]["d50"])  # S/r 6 with r = D50 / 2
    assert row["S_over_D50"] == pytest.approx(3.0)
    assert row["S_over_Dmax"] == pytest.approx(s / gr["d_max"]) and row["S_over_Dmax"] < 3.0
    assert row["released_mass"] == pytest.approx(gr["released_mass"])
    assert 0.0 <= row["pct_not_retained"] <= 100.0
    assert abs(row["mass_balance_error"]) < physics.sphere_mass(gr["d_max"], 2500.0)


@pytest.mark.liggghts
def test_per_class_rows_match_the_files_liggghts_wrote(graded_ran):
    """classes.csv's numbers, recounted from passed_particles.txt and the last dump frame."""
    from slitflow.metrics.classes import DEPOSIT_BAND_D

    manifest = json.loads((graded_ran / "case.json").read_text())
    gr = manifest["derived"]["grading"]
    density = manifest["parameters"]["particles"]["density"]
    res = case_metrics(graded_ran)
    rows = res.classes
    assert [r["size_class"] for r in rows] == [1, 2, 3, 4]
    assert sum(r["released_count"] for r in rows) == gr["count"]
    diam = np.array([c["diameter"] for c in gr["classes"]])
    passed = np.loadtxt(graded_ran / "post" / "passed_particles.txt", comments="#", ndmin=2)
    assert len(passed) > 0, "nothing passed the slit: the test would not test the passed part"
    pd_ = passed[:, 2]   # id time diameter x y z vx vy vz
    for r, d in zip(rows, diam, strict=True):
        mine = np.isclose(pd_, d, rtol=1e-3)   # the file has 4 significant digits
        assert r["passed_count"] == int(mine.sum())
        assert r["passed_mass"] == pytest.approx(physics.sphere_mass(pd_[mine], density).sum())
        assert r["pct_passed"] == pytest.approx(100 * r["passed_mass"] / r["released_mass"])
    assert sum(r["passed_count"] for r in rows) == len(pd_)
    last = sorted((graded_ran / "post").glob("particles_*.dump"),
                  key=lambda p: int(p.stem.split("_")[-1]))[-1]
    f = _frame(last)
    bx = manifest["derived"]["barrier"]["x"]
    band = (f[:, 2] < bx) & (f[:, 2] >= bx - DEPOSIT_BAND_D * gr["curve"]["d50"])
    band &= ~np.isin(f[:, 0], passed[:, 0])   # passed after the last frame: not retained
    for r in rows:
        mine = band & (f[:, 1] == r["size_class"])
        assert r["deposit_count"] == int(mine.sum())
        if mine.any():
            assert r["deposit_mean_height"] == pytest.approx(f[mine, 4].mean(), rel=1e-5)
