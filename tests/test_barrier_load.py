"""The load distribution on the barrier (``output.barrier_pressure``): readers of the files
LIGGGHTS wrote (``tests/data/pressure_case``), the definitions on synthetic fields, and a case
without the option.

* Hydrostatic ``p = rho g (h - z)`` over a plate: the resultant lies at ``h/3`` and the field
  fits the triangular shape, not the uniform one; a uniform field lies at ``h/2``.
* A uniform field with one cell raised by a known factor at a slit edge: that factor is the
  edge factor; the same raised cell away from the edges leaves it 1.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from slitflow.io.barrier_load import (
    CONTACT_COLUMNS,
    load_paths,
    read_barrier_contacts,
    read_mesh_load,
)
from slitflow.io.errors import DumpFormatError
from slitflow.metrics import load_distribution as ld
from slitflow.metrics.load_frames import barrier_face, read_load
from slitflow.prepare.contacts import WALL_COLUMNS
from slitflow.prepare.pressure import interval_steps

DATA = Path(__file__).parent / "data"
CASE = DATA / "pressure_case"
RHO_G = 1600.0 * 9.81


def _case_json() -> dict:
    return json.loads((CASE / "case.json").read_text())


# ---- readers, on files LIGGGHTS wrote --------------------------------------------------------

def test_reader_columns_are_the_decks():
    assert CONTACT_COLUMNS == WALL_COLUMNS


@pytest.mark.parametrize("step", [5368, 12078])
def test_mesh_file_is_the_barrier_stl(step):
    """The mesh frame is the barrier's: its triangle areas sum to the solid face W H - S H."""
    m = read_mesh_load(CASE / "post" / f"barrier_{step}.vtk")
    b = _case_json()["derived"]["barrier"]
    solid = b["width"] * b["height"] - sum((hi - lo) * b["height"] for lo, hi in b["slits"])
    assert m.step == step
    assert m.area.sum() == pytest.approx(solid, rel=1e-9)
    assert np.all(m.points[:, 0] == pytest.approx(b["x"]))
    assert sorted(m.triangle) == list(range(len(m.area)))


@pytest.mark.parametrize("step", [5368, 12078])
def test_contacts_and_triangles_agree(step):
    """The contacts touch the triangles the mesh file loads, and their force on the barrier
    sums (within the end-of-step recomputation of compute wall/gran/local) to the triangles'."""
    c = read_barrier_contacts(CASE / "post" / f"barrier_contacts_{step}.dump")
    m = read_mesh_load(CASE / "post" / f"barrier_{step}.vtk")
    assert len(c) > 0 and c.step == step
    loaded = set(m.triangle[np.abs(m.traction[:, 0]) > 0])
    assert set(c.triangle) == loaded
    per_tri = np.bincount(c.triangle, weights=c.force[:, 0], minlength=len(m.area))
    np.testing.assert_allclose(per_tri, m.traction[:, 0] * m.area, rtol=0.15, atol=1e-6)
    assert c.total[0] > 0.0  # the grains push the barrier downstream (+x)


def test_load_paths_in_step_order():
    rec = _case_json()["derived"]["barrier_pressure"]
    assert [s for s, _ in load_paths(CASE, rec["contacts"])] == [5368, 12078]
    assert [s for s, _ in load_paths(CASE, rec["mesh"])] == [5368, 12078]


def test_bad_file_is_one_line_error(tmp_path):
    bad = tmp_path / "barrier_contacts_7.dump"
    bad.write_text((CASE / "post" / "barrier_contacts_5368.dump").read_text()
                   .replace("c_barrier_load[12] ", ""))
    with pytest.raises(DumpFormatError):
        read_barrier_contacts(bad)
    with pytest.raises(DumpFormatError, match="not a mesh"):
        read_mesh_load(CASE / "post" / "barrier_contacts_5368.dump")


def test_case_table_from_committed_frames():
    """The table of the committed frames: the slit face, and the rest frame the last."""
    cj = _case_json()
    t = read_load(CASE, cj, None, 0.1)
    assert list(t.step) == [5368, 12078]
    assert t.rest.step == 12078
    np.testing.assert_allclose(t.mesh_force, t.force, rtol=0.15)
    assert t.grid.solid.sum() < t.grid.solid.size  # the slit is open
    assert 0.0 < t.rest.h_F < t.rest.h <= cj["derived"]["barrier"]["height"] + 0.1


# ---- synthetic fields -----------------------------------------------------------------------

def _field(width, height, openings, pressure, n=200):
    """Point forces on a fine grid of the solid face carrying ``pressure(y, z)`` [Pa]."""
    y = (np.arange(n) + 0.5) * width / n
    z = (np.arange(n) + 0.5) * height / n
    yy, zz = np.meshgrid(y, z, indexing="ij")
    solid = np.ones_like(yy, bool)
    for y0, y1, z0, z1 in openings:
        solid &= ~((yy > y0) & (yy < y1) & (zz > z0) & (zz < z1))
    yy, zz = yy[solid], zz[solid]
    f = pressure(yy, zz) * (width / n) * (height / n)
    pts = np.column_stack([np.zeros_like(yy), yy, zz])
    return pts, f


@pytest.mark.parametrize("shape,ratio", [("triangular", 1 / 3), ("uniform", 1 / 2)])
def test_resultant_height_of_guideline_shapes(shape, ratio):
    h, width, height = 0.6, 2.0, 1.0
    if shape == "triangular":
        def p(y, z):
            return RHO_G * np.clip(h - z, 0.0, None)
    else:
        def p(y, z):
            return np.where(z < h, 5000.0, 0.0)
    pts, f = _field(width, height, [], p)
    assert ld.resultant_height(pts[:, 2], f) == pytest.approx(ratio * h, rel=2e-3)
    grid = ld.face_grid(width, height, [], 0.05)
    pmap = ld.pressure_map(grid, pts, f)
    assert np.nansum(pmap * grid.area) == pytest.approx(f.sum(), rel=1e-12)
    own = ld.shape_misfit(grid, pmap, h, shape)
    other = ld.shape_misfit(grid, pmap, h, "uniform" if shape == "triangular" else "triangular")
    assert own < 0.02 < 0.2 < other
    z, prof = ld.profile(grid, pmap)
    if shape == "triangular":  # the profile is the hydrostatic line, bin-averaged
        inside = z + 0.025 <= h
        np.testing.assert_allclose(prof[inside], RHO_G * (h - z[inside]), rtol=2e-2)


def test_resultant_height_above_a_bed():
    pts, f = _field(1.0, 1.0, [], lambda y, z: np.where(z < 0.5, 1.0, 0.0))
    assert ld.resultant_height(pts[:, 2] + 0.1, f, bed=0.1) == pytest.approx(0.25, rel=2e-3)
    assert math.isnan(ld.resultant_height(pts[:0, 2], f[:0]))


def test_edge_factor_of_a_known_peak():
    """A slit at 0.9..1.1 m: a uniform 4 kPa over the face, one cell beside the slit edge at
    3 times that; the edge factor is 3 over the panel mean (which the raised cell lifts)."""
    width, height, d = 2.0, 1.0, 0.1
    slit = [(0.9, 1.1, 0.0, height)]
    grid = ld.face_grid(width, height, slit, d)
    assert grid.y[np.isclose(grid.y, 0.9)].size and grid.y[np.isclose(grid.y, 1.1)].size
    yc, zc = grid.centres

    def with_peak(y_peak):
        pmap = np.where(grid.solid, 4000.0, np.nan)
        i, j = int(np.argmin(np.abs(yc - y_peak))), int(np.argmin(np.abs(zc - 0.35)))
        pmap[i, j] = 12000.0
        return pmap

    pmap = with_peak(0.85)
    mean = np.nansum(pmap * grid.area) / grid.area.sum()
    assert ld.edge_factor(grid, pmap, height, d) == pytest.approx(12000.0 / mean)
    far = with_peak(0.25)  # raised cell 0.65 m from the edge: the edge band is flat
    assert ld.edge_factor(grid, far, height, d) == pytest.approx(
        4000.0 / (np.nansum(far * grid.area) / grid.area.sum()))
    closed = ld.face_grid(width, height, [], d)
    assert math.isnan(ld.edge_factor(closed, np.full(closed.solid.shape, 1.0), height, d))


def test_contacts_on_a_slit_side_go_to_the_panel():
    grid = ld.face_grid(2.0, 1.0, [(0.9, 1.1, 0.0, 1.0)], 0.1)
    pmap = ld.pressure_map(grid, np.array([[0.0, 0.95, 0.25], [0.0, 1.1, 0.25]]),
                           np.array([10.0, 20.0]))
    assert np.nansum(pmap * grid.area) == pytest.approx(30.0)
    assert np.all(np.isnan(pmap[~grid.solid]))


def test_barrier_face_of_a_case():
    cj = _case_json()
    g = barrier_face(cj, 0.1)
    lo, hi = cj["derived"]["barrier"]["slits"][0]
    yc, _ = g.centres
    assert not g.solid[(yc > lo) & (yc < hi)].any() and g.solid[(yc < lo) | (yc > hi)].all()
    closed = dict(cj, case=dict(cj["case"], closed=True))
    assert barrier_face(closed, 0.1).solid.all()


def test_interval_steps_align_with_the_series():
    assert interval_steps(0.0, 1226, 0.005, 61, lambda s: round(s / 8.16e-5)) == 1226
    assert interval_steps(0.01, 1226, 0.005, 61, lambda s: round(s / 8.16e-5)) == 122
    assert interval_steps(0.0123, 1226, 0.005, 61, lambda s: round(s / 8.16e-5)) == 151


# ---- a case without the option (the run ones: tests/test_barrier_load_liggghts.py) -------------

def test_no_load_no_figure_no_section(tmp_path):
    from slitflow.metrics.case import CaseResult
    from slitflow.report.load import load_figures

    res = CaseResult({"case": "x", "state": "done"}, True)
    assert load_figures({"x": res}, tmp_path / "figs") == {}
    assert not (tmp_path / "figs").exists()


# ---- ParaView ---------------------------------------------------------------------------------

def test_paraview_series_of_the_triangle_load(tmp_path):
    """barrier_load.pvd: one piece per dumped step at step x dt, each the barrier mesh with
    the per-triangle pressure LIGGGHTS wrote (read back by VTK itself)."""
    pv = pytest.importorskip("pyvista")
    from slitflow.io.vtk.load import write_load_pvd

    cj = _case_json()
    rec, dt = cj["derived"]["barrier_pressure"], cj["derived"]["timestep"]
    pvd = write_load_pvd(CASE, tmp_path, rec["mesh"], dt)
    text = pvd.read_text()
    assert f'timestep="{5368 * dt!r}"' in text and "barrier_load_12078.vtp" in text
    for step in (5368, 12078):
        m = read_mesh_load(CASE / "post" / f"barrier_{step}.vtk")
        grid = pv.read(tmp_path / "barrier_load" / f"barrier_load_{step}.vtp")
        assert grid.n_cells == len(m.area)
        np.testing.assert_allclose(grid.cell_data["pressure"] * grid.cell_data["area"],
                                   m.traction[:, 0] * m.area)
        np.testing.assert_allclose(grid.compute_cell_sizes()["Area"], m.area, rtol=1e-6)
    assert write_load_pvd(DATA / "liggghts_case", tmp_path / "none", rec["mesh"], dt) is None


# ---- the study fields -------------------------------------------------------------------------

@pytest.mark.parametrize("extra,message", [
    ("barrier_pressure_interval = 0.01", "output.barrier_pressure_interval = 0.01: only with "
                                         "output.barrier_pressure = true"),
    ("barrier_pressure = true\nbarrier_pressure_interval = 5.0",
     "output.barrier_pressure_interval = 5.0: must be <= run.end_time"),
    ("barrier_pressure_interval = -1.0", "output.barrier_pressure_interval"),
])
def test_bad_interval_is_one_line_exit_2(tmp_path, extra, message):
    from tests.conftest import slitflow_cli

    (tmp_path / "s.toml").write_text(f'preset = "smoke"\n[output]\n{extra}\n')
    res = slitflow_cli("prepare", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"))
    assert res.returncode == 2, res.stderr
    assert message in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()


def test_deck_with_the_option_only(tmp_path):
    """Off, the deck has none of the load lines; on, both dumps at the interval's steps, in
    the fresh and the resume deck."""
    from tests.conftest import prepared_study

    on = prepared_study(tmp_path, "on", 'preset = "smoke"\n[study]\nname = "on"\n[output]\n'
                        "barrier_pressure = true\nbarrier_pressure_interval = 0.01\n")
    off = prepared_study(tmp_path, "off", 'preset = "smoke"\n[study]\nname = "off"\n')
    case = json.loads((on / "theta40_Sr4" / "case.json").read_text())
    n = case["derived"]["barrier_pressure"]["steps"]
    assert n == 2 * case["derived"]["steps"]["series"]
    for deck in ("in.slitflow", "in.resume"):
        text = (on / "theta40_Sr4" / deck).read_text()
        assert f"dump barrier_load all local {n} post/barrier_contacts_*.dump" in text
        assert f"dump barrier_mesh all mesh/vtk {n} post/barrier_*.vtk id area " \
               "stresscomponents stress barrier" in text
        assert "barrier_load" not in (off / "theta40_Sr4" / deck).read_text()
    assert "barrier_pressure" not in json.loads(
        (off / "theta40_Sr4" / "case.json").read_text())["derived"]
