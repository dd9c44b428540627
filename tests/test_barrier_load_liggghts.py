"""The barrier-load output of real LIGGGHTS runs (``output.barrier_pressure``).

The smoke preset (150 grains, 40 deg, 1 s of simulated time, a second of wall time per case)
with the option on and the load dumped at every series row:

* the per-triangle force per area times the triangle areas sums to the force LIGGGHTS
  reports on the barrier (``f_barrier``, the series' ``fx fy fz`` at the same step) within
  2 % at every row where the force is not negligible;
* the contacts' moment about the barrier's base line over their force, ``h_F``, is the
  series' ``my / fx`` there too (within the end-of-step recomputation of the contacts);
* the "at F_max" frame is the series' F_max row, and the option changes no trajectory: the
  series is the one of the same case without it, byte for byte.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from slitflow import liggghts
from slitflow.io import read_series
from slitflow.io.barrier_load import load_paths, read_mesh_load
from slitflow.metrics.case import case_metrics
from slitflow.metrics.load_frames import LOAD_COLUMNS
from tests.conftest import prepared_study

pytestmark = [pytest.mark.liggghts, pytest.mark.slow]

SMOKE_PRESSURE = """preset = "smoke"
[study]
name = "smokepressure"
[output]
barrier_pressure = true
barrier_pressure_interval = 0.005
"""
CASES = ("theta40_closed", "theta40_Sr4")


@pytest.fixture(scope="module")
def pressure_study(has_liggghts, tmp_path_factory) -> Path:
    study = prepared_study(tmp_path_factory.mktemp("pressure"), "smokepressure",
                           SMOKE_PRESSURE)
    for case in CASES:
        liggghts.run("in.slitflow", study / case, output="out.txt", timeout=300)
    return study


@pytest.fixture(scope="module")
def plain_closed(has_liggghts, tmp_path_factory) -> Path:
    study = prepared_study(tmp_path_factory.mktemp("plain"), "smoke")
    liggghts.run("in.slitflow", study / "theta40_closed", output="out.txt", timeout=300)
    return study / "theta40_closed"


def _loaded_rows(case: Path):
    s = read_series(case / "post" / "series.txt").set_index("step")
    f = s[["fx", "fy", "fz"]].to_numpy(float)
    big = np.linalg.norm(f, axis=1) > 0.01 * np.linalg.norm(f, axis=1).max()
    return s, set(s.index[big])


@pytest.mark.parametrize("name", CASES)
def test_triangles_integrate_to_f_barrier(pressure_study, name):
    case = pressure_study / name
    s, loaded = _loaded_rows(case)
    files = dict(load_paths(case, "post/barrier_*.vtk"))
    assert loaded <= set(files), "a load frame at every series row"
    for step in sorted(loaded):
        total = read_mesh_load(files[step]).total
        ref = s.loc[step, ["fx", "fy", "fz"]].to_numpy(float)
        assert np.linalg.norm(total - ref) <= 0.02 * np.linalg.norm(ref), step
    assert len(loaded) > 20


@pytest.mark.parametrize("name", CASES)
def test_resultant_height_is_the_moment_over_the_force(pressure_study, name):
    case = pressure_study / name
    r = case_metrics(case)
    s, loaded = _loaded_rows(case)
    t = r.load
    rows = [k for k, step in enumerate(t.step) if step in loaded and s.loc[step, "fx"] > 0
            and s.loc[step, "fx"] > 0.05 * s["fx"].max()]
    series_hf = np.array([s.loc[t.step[k], "my"] / s.loc[t.step[k], "fx"] for k in rows])
    rel = np.abs(t.h_F[rows] / series_hf - 1.0)
    assert np.median(rel) < 0.02 and np.all(t.h_F[rows] <= t.h[rows])
    assert t.peak.step == int(s["fx"].idxmax())
    assert r.row["load_F_peak"] == pytest.approx(r.row["F_max_N"], rel=0.15)
    assert 0.0 < r.row["hF_over_h_peak"] < 1.0 and 0.0 < r.row["hF_over_h_rest"] < 1.0
    if name.endswith("closed"):
        assert np.isnan(r.row["edge_factor_peak"])
    else:
        assert r.row["edge_factor_rest"] > 1.0


def test_option_changes_no_trajectory(pressure_study, plain_closed):
    with_option = (pressure_study / "theta40_closed" / "post" / "series.txt").read_bytes()
    assert with_option == (plain_closed / "post" / "series.txt").read_bytes()


def test_figure_and_paraview_of_the_load(pressure_study, tmp_path):
    """Each case with the output gets its report figure, and its ParaView folder the
    per-triangle series, which the state colours on the range of the largest pressure."""
    from slitflow.io import write_case_pvd
    from slitflow.render.paraview.state import case_settings
    from slitflow.report.load import load_figures

    case = pressure_study / "theta40_Sr4"
    results = {name: case_metrics(pressure_study / name) for name in CASES}
    figs = load_figures(results, tmp_path)
    assert sorted(p[0].name for p in figs.values()) == [f"load_{n}.png" for n in sorted(CASES)]
    assert all(p[0].stat().st_size > 10_000 for p in figs.values())
    write_case_pvd(case)
    pvd = case / "paraview" / "barrier_load.pvd"
    assert pvd.read_text().count("<DataSet") == len(load_paths(case, "post/barrier_*.vtk"))
    top = max(read_mesh_load(p).traction[:, 0].max() for _, p in
              load_paths(case, "post/barrier_*.vtk"))
    s = case_settings(case)
    assert s["barrier_load"] == "barrier_load.pvd"
    assert s["pressure_max"] == pytest.approx(top, rel=5e-3)


def test_case_without_the_option_has_nan_columns_and_no_figure(plain_closed, tmp_path):
    from slitflow.report.load import load_figures

    r = case_metrics(plain_closed)
    assert r.ok and r.load is None and not np.isnan(r.row["F_max_N"])
    assert all(np.isnan(r.row.get(k, np.nan)) for k in LOAD_COLUMNS)
    assert "barrier load" not in r.row["flags"]
    assert load_figures({"theta40_closed": r}, tmp_path / "figs") == {}
    assert not (tmp_path / "figs").exists()


def test_case_with_the_option_but_no_files_is_flagged(pressure_study, tmp_path):
    """The option on, its files gone: NaN columns and a one-line flag; the metrics count."""
    case = shutil.copytree(pressure_study / "theta40_closed", tmp_path / "case")
    for p in (case / "post").glob("barrier_*"):
        p.unlink()
    r = case_metrics(case)
    assert r.ok and r.load is not None and r.load.peak is None
    assert all(np.isnan(r.row[k]) for k in LOAD_COLUMNS)
    assert "barrier load: no post/barrier_contacts_*.dump" in r.row["flags"]
    assert not np.isnan(r.row["F_max_N"])


def test_archive_keeps_the_load_table(pressure_study, tmp_path):
    """An archive of the cases gives the run folder's load columns (to the compact precision)
    and the same figures, with none of the 100-odd load files: the table is in the case file."""
    import h5py

    from slitflow.archive.layout import case_file, read_case_file
    from slitflow.archive.write import archive_study
    from slitflow.metrics.case import metrics_from_tables
    from slitflow.report.load import load_figures

    out = tmp_path / "archive"
    archive_study(pressure_study, out, only=CASES)
    folder = {name: case_metrics(pressure_study / name) for name in CASES}
    stored = {name: metrics_from_tables(read_case_file(case_file(out, name), name))
              for name in CASES}
    for name in CASES:
        a, b = folder[name], stored[name]
        assert b.load is not None and b.load.peak is not None
        for k in LOAD_COLUMNS:
            assert b.row[k] == pytest.approx(a.row[k], rel=1e-5, abs=1e-6, nan_ok=True), \
                (name, k)
        assert np.isfinite(b.row["hF_peak"]) and b.row["load_F_peak"] > 0
        np.testing.assert_array_equal(b.load.step, a.load.step)
        np.testing.assert_array_equal(b.load.grid.solid, a.load.grid.solid)
        np.testing.assert_allclose(b.load.peak.pmap, a.load.peak.pmap,
                                   atol=1e-5 * np.nanmax(np.abs(a.load.peak.pmap)))
    figs = load_figures(stored, tmp_path / "figs")
    assert sorted(p[0].name for p in figs.values()) == [f"load_{n}.png" for n in sorted(CASES)]
    assert all(p[0].stat().st_size > 10_000 for p in figs.values())
    # a damaged load group is a flag of that case, not a failure of the archive
    path = case_file(out, CASES[0])
    with h5py.File(path, "a") as h5:
        del h5["load/grid/solid"]
    t = read_case_file(path, CASES[0])
    assert t.load is None
    assert any(f.startswith("archive barrier load unreadable") for f in t.flags)
