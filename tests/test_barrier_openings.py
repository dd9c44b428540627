"""Barriers given by their openings: the plate mesher, the user-mesh checks, the per-opening
metrics on a real LIGGGHTS run of a barrier STL written here, and the bad inputs through the
CLI (exit 2, one line, nothing written)."""

from __future__ import annotations

import json
from collections import Counter

import meshio
import numpy as np
import pandas as pd
import pytest

from slitflow import liggghts
from slitflow.metrics.openings import assign
from slitflow.prepare.barrier import Barrier, barrier_mesh
from slitflow.prepare.plate import plate_mesh
from slitflow.prepare.user_mesh import triangles_in_box
from tests.conftest import slitflow_cli

# the smoke channel (0.6 m wide, 0.5 m high), barrier face at x = 1.6 m: a full-height slit
# 0.25 m wide and a window 0.15 m wide standing 0.12 m above the bed
SLOT = (0.05, 0.30, 0.0, 0.5)
WINDOW = (0.38, 0.53, 0.12, 0.42)
OPENINGS_TOML = ("openings = [{ y = [0.05, 0.30], z = [0.0, 0.5] }, "
                 "{ y = [0.38, 0.53], z = [0.12, 0.42] }]")


def _edges(tris: np.ndarray) -> Counter:
    return Counter((int(a), int(b)) for t in tris for a, b in ((t[0], t[1]), (t[1], t[2]),
                                                               (t[2], t[0])))


def _area(pts, tris) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(pts[tris[:, 1]] - pts[tris[:, 0]],
                                         pts[tris[:, 2]] - pts[tris[:, 0]]), axis=1)


def test_thick_plate_with_openings_is_closed_and_consistent():
    pts, tris = plate_mesh(1.6, 0.08, 0.6, 0.5, [SLOT, WINDOW])
    edges = _edges(tris)
    # every directed edge once, and its reverse once: closed, consistently oriented
    assert all(n == 1 and edges[(b, a)] == 1 for (a, b), n in edges.items())
    p = pts[tris]
    volume = np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0
    solid = 0.6 * 0.5 - 0.25 * 0.5 - 0.15 * 0.30
    assert volume == pytest.approx(0.08 * solid, rel=1e-12)  # > 0: normals point outward


def test_thin_plate_with_openings_faces_upstream_and_leaves_them_free():
    pts, tris = plate_mesh(1.6, 0.0, 0.6, 0.5, [SLOT, WINDOW])
    n = np.cross(pts[tris[:, 1]] - pts[tris[:, 0]], pts[tris[:, 2]] - pts[tris[:, 0]])
    assert np.all(n[:, 0] < 0) and np.all(pts[:, 0] == 1.6)
    assert _area(pts, tris).sum() == pytest.approx(0.6 * 0.5 - 0.25 * 0.5 - 0.15 * 0.3)
    for y0, y1, z0, z1 in (SLOT, WINDOW):
        e = 1e-9
        assert not triangles_in_box(pts, tris, (1.0, y0 + e, z0 + e), (2.0, y1 - e, z1 - e)).any()
        # grown by a hair, the opening's prism meets the plate round its edges
        assert triangles_in_box(pts, tris, (1.0, y0 - e, z0 - e), (2.0, y1 + e, z1 + e)).any()


def test_a_triangle_spanning_an_opening_is_found_though_its_corners_are_outside():
    pts = np.array([[1.6, -0.5, -0.5], [1.6, 1.5, -0.5], [1.6, 0.45, 1.5]])
    tris = np.array([[0, 1, 2]])
    y0, y1, z0, z1 = WINDOW
    assert not any(y0 < p[1] < y1 and z0 < p[2] < z1 for p in pts)
    assert triangles_in_box(pts, tris, (1.0, y0, z0), (2.0, y1, z1)).all()
    # a triangle beside the prism is not
    assert not triangles_in_box(pts + [0.0, 2.0, 0.0], tris, (1.0, y0, z0), (2.0, y1, z1)).any()


def test_barrier_with_openings_describes_them_and_slit_barriers_are_unchanged():
    b = Barrier(x=1.6, width=0.6, height=0.5, slit_width=0.15, slit_count=2,
                openings=(SLOT, WINDOW))
    d = b.describe()
    assert d["openings"] == [list(SLOT), list(WINDOW)] and d["slits"] == [(0.05, 0.3),
                                                                          (0.38, 0.53)]
    classic = Barrier(x=1.6, width=0.6, height=0.5, slit_width=0.2).describe()
    assert "openings" not in classic and "mesh" not in classic and "panels" in classic
    assert len(barrier_mesh(Barrier(x=1.6, width=0.6, height=0.5, slit_width=0.2))[1]) == 4


def test_grains_go_to_the_opening_holding_them_else_to_the_nearest():
    y = [0.1, 0.45, 0.45, 0.32, 0.58]
    z = [0.3, 0.2, 0.05, 0.3, 0.49]
    # inside the slot, inside the window, under the window's sill (nearest: the window,
    # 0.07 m below it, the slot is 0.08 m away), between them nearer the slot, right of all
    assert assign(y, z, [SLOT, WINDOW]).tolist() == [0, 1, 1, 0, 1]


def _write_user_stl(path, openings=(SLOT, WINDOW), shift=(0.0, 0.0, 0.0), binary=True):
    pts, tris = plate_mesh(1.6, 0.04, 0.6, 0.5, list(openings))
    meshio.write_points_cells(str(path), pts + np.asarray(shift), [("triangle", tris)],
                              file_format="stl", binary=binary)
    return len(tris)


def _study(tmp_path, barrier_lines: str, name="user") -> str:
    (tmp_path / f"{name}.toml").write_text(
        f'preset = "smoke"\n[study]\nname = "{name}"\n[geometry]\nbarrier_thickness = 0.04\n'
        f'[barrier]\n{barrier_lines}\n[sweep]\nclosed_reference = false\n')
    return str(tmp_path / f"{name}.toml")


@pytest.mark.liggghts
def test_user_stl_with_two_openings_runs_and_passed_mass_adds_up(tmp_path, has_liggghts):
    from slitflow.archive.write import archive_study
    from slitflow.metrics.study import compute_study
    from slitflow.report.build import build_report

    (tmp_path / "cad").mkdir()
    n_tri = _write_user_stl(tmp_path / "cad" / "dam.stl")  # binary STL, as CAD writes it
    study = _study(tmp_path, f'mesh = "cad/dam.stl"\n{OPENINGS_TOML}')
    out = tmp_path / "study"
    res = slitflow_cli("prepare", study, "--out", str(out))
    assert res.returncode == 0, res.stderr
    case = out / "theta40_open"
    cj = json.loads((case / "case.json").read_text())
    assert cj["derived"]["barrier"]["openings"] == [list(SLOT), list(WINDOW)]
    # binary STL holds float32: the barrier's x span is the mesh's, to its precision
    assert cj["derived"]["barrier"]["x"] == pytest.approx(1.6, abs=1e-6)
    assert cj["derived"]["barrier"]["thickness"] == pytest.approx(0.04, abs=1e-6)
    # the case folder holds the user's mesh as ASCII STL, triangle for triangle
    copy = (case / "meshes" / "barrier.stl").read_text()
    assert copy.startswith("solid") and copy.count("facet normal") == n_tri
    text = liggghts.run("in.slitflow", case, output="out.txt", timeout=120)
    assert f"mesh barrier containing {n_tri} triangle(s) successful" in text
    df, results = compute_study(out)
    row = df.set_index("case").loc["theta40_open"]
    series = pd.read_csv(case / "post" / "series.txt", sep=r"\s+")
    total = float(series["passed_mass"].iloc[-1])
    assert total > 0 and row["passed_mass"] == total
    parts = [row["passed_mass_o1"], row["passed_mass_o2"]]
    assert sum(parts) == pytest.approx(total, rel=1e-9)
    assert row["pct_passed_o1"] + row["pct_passed_o2"] == pytest.approx(row["pct_not_retained"])
    assert all(p > 0 for p in parts)  # grains came through the slot and the window
    assert 0.0 <= row["arch_height_over_Ho1"] <= 1.0 and 0.0 <= row["arch_height_over_Ho2"] <= 1.0
    assert row["slit_count"] == 2 and row["open_width"] == pytest.approx(0.40)
    rep = build_report(out, figures=False, vtk=False)
    assert "passed_mass_o2" in (rep.out / "metrics.csv").read_text().splitlines()[0]
    assert "## Per opening" in (rep.out / "report.md").read_text()
    # an archive keeps what the per-opening metrics need: the same values from it alone
    archive_study(out, tmp_path / "archive")
    again = compute_study(tmp_path / "archive")[0].set_index("case").loc["theta40_open"]
    for col in ("passed_mass_o1", "passed_mass_o2", "arch_height_over_Ho1",
                "arch_height_over_Ho2"):
        assert again[col] == pytest.approx(row[col], rel=1e-6), col
    assert again["jammed_o1"] == row["jammed_o1"] and again["jammed_o2"] == row["jammed_o2"]


BAD = {
    "unreadable": ("garbage", 'mesh = "dam.stl"\n' + OPENINGS_TOML, "dam.stl"),
    "missing": (None, 'mesh = "none.stl"\n' + OPENINGS_TOML, "none.stl"),
    "outside_domain": ((0.0, 0.0, 0.2), 'mesh = "dam.stl"\n' + OPENINGS_TOML, "inside the domain"),
    "opening_on_the_mesh": ((0.0, 0.0, 0.0), 'mesh = "dam.stl"\nopenings = [{ y = [0.05, 0.30],'
                            ' z = [0.0, 0.5] }, { y = [0.36, 0.56], z = [0.12, 0.42] }]',
                            "opening 2"),
    "openings_overlap": (None, "openings = [{ y = [0.05, 0.30], z = [0.0, 0.5] }, "
                         "{ y = [0.25, 0.40], z = [0.1, 0.3] }]", "overlap"),
    "opening_outside_channel": (None, "openings = [{ y = [0.45, 0.65], z = [0.0, 0.5] }]",
                                "inside the channel"),
    "mesh_without_openings": ((0.0, 0.0, 0.0), 'mesh = "dam.stl"', "barrier.openings"),
    "away_from_barrier_x": ((-0.3, 0.0, 0.0), 'mesh = "dam.stl"\n' + OPENINGS_TOML,
                            "geometry.barrier_x = 1.6"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_barrier_input_is_one_line_exit_2_and_nothing_written(tmp_path, name):
    mesh, lines, needle = BAD[name]
    if mesh == "garbage":
        (tmp_path / "dam.stl").write_bytes(b"solid x\n this is not an stl \x00\x01\n")
    elif mesh is not None:
        _write_user_stl(tmp_path / "dam.stl", shift=mesh)
    study = _study(tmp_path, lines)
    out = tmp_path / "study"
    res = slitflow_cli("prepare", study, "--out", str(out))
    assert res.returncode == 2, res.stdout + res.stderr
    lines_out = res.stderr.strip().splitlines()
    assert len(lines_out) == 1 and lines_out[0].startswith("error:"), res.stderr
    assert needle in lines_out[0] and "Traceback" not in res.stderr
    assert ("barrier.mesh" in lines_out[0]) or ("barrier.openings" in lines_out[0])
    assert lines_out[0].startswith(f"error: {study}: ")  # the study file first
    assert not out.exists()


def test_openings_make_one_open_case_per_slope_and_survive_the_study_copy(tmp_path):
    from slitflow.study.load import resolve
    from slitflow.study.sweep import expand
    from slitflow.study.toml_out import study_to_toml

    study = resolve(f'preset = "smoke"\n[barrier]\n{OPENINGS_TOML}\n')
    cases = {c["case"]["id"]: c["case"] for c in expand(study)}
    assert set(cases) == {"theta40_closed", "theta40_open"}
    assert cases["theta40_open"]["slit_width"] == pytest.approx(0.15)  # the narrowest opening
    assert resolve(study_to_toml(study)) == study


@pytest.mark.liggghts
def test_generated_thick_plate_with_openings_runs_in_liggghts(tmp_path, has_liggghts):
    from slitflow.prepare import prepare
    from slitflow.prepare.check import check_case
    from slitflow.study.load import resolve

    study = resolve(f'preset = "smoke"\n[geometry]\nbarrier_thickness = 0.05\n[barrier]\n'
                    f'{OPENINGS_TOML}\n')
    prepare(study, tmp_path / "study")
    n_tri = len(plate_mesh(1.6, 0.05, 0.6, 0.5, [SLOT, WINDOW])[1])
    res = check_case(tmp_path / "study" / "theta40_open", steps=400)
    assert res.ok, res.error
    assert f"mesh barrier containing {n_tri} triangle(s) successful" in res.output
    closed = check_case(tmp_path / "study" / "theta40_closed", steps=50)
    assert closed.ok and "mesh barrier containing 12 triangle(s) successful" in closed.output
