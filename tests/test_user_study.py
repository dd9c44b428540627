"""A user's own study end to end, as a new user writes it: a CAD dam written here as ASCII STL
with two openings (a full-height slit and a window above the bed), a rough bed and a two-value
friction sweep, prepared, run in real LIGGGHTS and reported through the command line; the mesh's
place against ``geometry.barrier_x``, its closed reference (the same mesh shut) and the inputs
the closed and the open case share upstream of the barrier."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slitflow.prepare.fingerprint import normalize_deck
from slitflow.prepare.plate import plate_mesh
from slitflow.prepare.user_mesh import shut_openings, triangles_in_box
from slitflow.stl import read_triangles
from tests.conftest import slitflow_cli
from tests.test_barrier_openings import OPENINGS_TOML, SLOT, WINDOW

X, THICKNESS = 1.6, 0.04  # the smoke channel's barrier face, the dam's thickness
FRICTIONS = (0.4, 0.577)
IDS = {f"theta40_{outlet}_friction{f:g}" for outlet in ("closed", "open") for f in FRICTIONS}


def write_ascii_stl(path: Path, x: float = X, thickness: float = THICKNESS,
                    openings=(SLOT, WINDOW)) -> int:
    """A dam as CAD exports it in text: facets with their normals, x from ``x``; returns the
    number of triangles."""
    pts, tris = plate_mesh(x, thickness, 0.6, 0.5, list(openings))
    lines = ["solid dam"]
    for t in tris:
        a, b, c = pts[t]
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        lines += [f"  facet normal {n[0]:.6e} {n[1]:.6e} {n[2]:.6e}", "    outer loop"]
        lines += [f"      vertex {p[0]:.6e} {p[1]:.6e} {p[2]:.6e}" for p in (a, b, c)]
        lines += ["    endloop", "  endfacet"]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines + ["endsolid dam"]) + "\n")
    return len(tris)


def study_file(tmp_path: Path, barrier_x: float = X, thickness: float = THICKNESS) -> Path:
    text = f"""preset = "smoke"
[study]
name = "dam"
[geometry]
barrier_x = {barrier_x}
barrier_thickness = {thickness}
bed = "rough"
[barrier]
mesh = "cad/dam.stl"
{OPENINGS_TOML}
[sweep.fields]
"contact.friction" = [{FRICTIONS[0]}, {FRICTIONS[1]}]
"""
    path = tmp_path / "dam.toml"
    path.write_text(text)
    return path


@pytest.fixture
def prepared(tmp_path) -> Path:
    """The study prepared by the real command, nothing run."""
    write_ascii_stl(tmp_path / "cad" / "dam.stl")
    res = slitflow_cli("prepare", str(study_file(tmp_path)), "--out", str(tmp_path / "dam"))
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""  # no third-party warning on the way (meshio's overflow note)
    return tmp_path / "dam"


@pytest.mark.parametrize("shift, thickness, found", [
    (-0.2, THICKNESS, "spans x 1.4..1.44 m"),   # the whole dam 0.2 m upstream
    (0.0, 0.06, "thickness 0.04 m"),            # the study says another thickness
])
def test_a_mesh_away_from_barrier_x_is_refused_naming_both(tmp_path, shift, thickness, found):
    write_ascii_stl(tmp_path / "cad" / "dam.stl", x=X + shift)
    study = study_file(tmp_path, thickness=thickness)
    out = tmp_path / "dam"
    res = slitflow_cli("prepare", str(study), "--out", str(out))
    assert res.returncode == 2, res.stdout + res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    line = lines[0]
    # the study file, the field, the mesh file and both positions
    assert line.startswith(f"error: {study}: barrier.mesh = ") and "dam.stl" in line, line
    assert found in line and "geometry.barrier_x = 1.6" in line, line
    assert f"geometry.barrier_thickness = {thickness:g}" in line, line
    assert not out.exists()


def test_errors_about_the_mesh_name_the_study_file(tmp_path):
    (tmp_path / "cad").mkdir()
    (tmp_path / "cad" / "dam.stl").write_text("solid dam\n this is not an stl\n")
    study = study_file(tmp_path)
    res = slitflow_cli("prepare", str(study), "--out", str(tmp_path / "dam"))
    assert res.returncode == 2
    assert res.stderr.startswith(f"error: {study}: barrier.mesh = ") and \
        res.stderr.count("\n") == 1, res.stderr


def _facets(path: Path) -> set[tuple]:
    pts, tris = read_triangles(path)
    return {tuple(sorted(tuple(np.round(p, 9)) for p in pts[t])) for t in tris}


def test_the_closed_reference_is_the_same_mesh_with_its_openings_shut(prepared):
    closed_dir, open_dir = prepared / "theta40_closed_friction0.4", \
        prepared / "theta40_open_friction0.4"
    shut, opened = (_facets(d / "meshes" / "barrier.stl") for d in (closed_dir, open_dir))
    assert opened < shut  # every triangle of the open dam is in the closed one
    pts, tris = read_triangles(closed_dir / "meshes" / "barrier.stl")
    lids = [t for t in tris if tuple(sorted(tuple(np.round(p, 9)) for p in pts[t]))
            not in opened]
    lid = pts[np.asarray(lids)]
    normal = np.cross(lid[:, 1] - lid[:, 0], lid[:, 2] - lid[:, 0])
    assert np.allclose(lid[:, :, 0], X) and np.all(normal[:, 0] < 0)  # upstream face, facing up
    area = 0.5 * np.linalg.norm(normal, axis=1).sum()
    assert area == pytest.approx(sum((o[1] - o[0]) * (o[3] - o[2]) for o in (SLOT, WINDOW)))
    for y0, y1, z0, z1 in (SLOT, WINDOW):  # no longer open
        e = 1e-6
        assert triangles_in_box(pts, tris, (X - 1, y0 + e, z0 + e), (X + 1, y1 - e, z1 - e)).any()
    # conforming: no vertex of the dam lies inside an edge of a lid
    for t in lids:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            d = pts[b] - pts[a]
            s = (pts - pts[a]) @ d / (d @ d)
            off = np.linalg.norm(pts - pts[a] - np.outer(s, d), axis=1)
            inside = (s > 1e-9) & (s < 1 - 1e-9) & (off < 1e-9)
            assert not inside.any(), (t, np.flatnonzero(inside))
    same = [json.loads((d / "case.json").read_text())["derived"]["barrier"]
            for d in (closed_dir, open_dir)]
    assert same[0]["x"] == same[1]["x"] == pytest.approx(X)
    assert same[0]["thickness"] == same[1]["thickness"] == pytest.approx(THICKNESS)
    assert same[0]["shut_openings"] == same[1]["openings"] == [list(SLOT), list(WINDOW)]


def test_shutting_a_thin_mesh_fills_its_openings_exactly():
    pts, tris = plate_mesh(2.0, 0.0, 0.6, 0.5, [SLOT, WINDOW])
    p2, t2 = shut_openings(pts, tris, [SLOT, WINDOW])
    area = 0.5 * np.linalg.norm(np.cross(p2[t2[:, 1]] - p2[t2[:, 0]],
                                         p2[t2[:, 2]] - p2[t2[:, 0]]), axis=1).sum()
    assert area == pytest.approx(0.6 * 0.5)  # the full plate, no overlap, no gap


def test_closed_and_open_cases_share_every_input_upstream_of_the_barrier(prepared):
    for f in FRICTIONS:
        closed, open_ = (prepared / f"theta40_{o}_friction{f:g}" for o in ("closed", "open"))
        for name in ("particles.data", "meshes/gauge.stl"):  # packing and bed, the gauge
            assert (closed / name).read_bytes() == (open_ / name).read_bytes(), name
        for deck in ("in.slitflow", "in.resume"):
            a, b = ((d / deck).read_text() for d in (closed, open_))
            assert normalize_deck(a) == normalize_deck(b), deck  # every command the same
            differ = [(x, y) for x, y in zip(a.splitlines(), b.splitlines(), strict=True)
                      if x != y]
            assert differ and all(x.startswith("#") and y.startswith("#") for x, y in differ)
        files = {p.relative_to(closed).as_posix() for p in closed.rglob("*") if p.is_file()}
        assert files == {p.relative_to(open_).as_posix() for p in open_.rglob("*")
                         if p.is_file()}
        cj = json.loads((closed / "case.json").read_text())
        assert cj["derived"]["bed"]["count"] > 0  # the rough bed is part of the shared packing


def _series(case: Path) -> pd.DataFrame:
    return pd.read_csv(case / "post" / "series.txt", sep=r"\s+")


@pytest.mark.liggghts
def test_the_users_study_runs_and_reports_in_its_own_language(prepared, has_liggghts):
    from slitflow.metrics.study import compute_study
    from slitflow.report.figures import draw_force_moment, draw_pct_nr
    from slitflow.report.opening_figures import _cases, draw_opening

    study = prepared
    assert {c["id"] for c in json.loads((study / "study.json").read_text())["cases"]} == IDS
    res = slitflow_cli("run", str(study), "--jobs", "2", "--quiet", timeout=600)
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("report", str(study), "--no-vtk", "--no-h5", timeout=600)
    assert res.returncode == 0, res.stderr
    assert res.stderr == "", res.stderr

    # the approach: one flow upstream, so one Froude number for the closed and the open case
    df = pd.read_csv(study / "metrics.csv").set_index("case")
    for f in FRICTIONS:
        c, o = f"theta40_closed_friction{f:g}", f"theta40_open_friction{f:g}"
        sc, so = _series(study / c), _series(study / o)
        before = sc["time"] < min(df.loc[c, "t0"], df.loc[o, "t0"])
        assert before.sum() > 10
        for col in ("ap_count", "ap_vx", "ap_depth", "passed_mass", "ke"):
            assert np.array_equal(sc.loc[before, col], so.loc[before, col]), (f, col)
        for col in ("approach_depth", "approach_velocity", "front_velocity", "froude"):
            assert df.loc[o, col] == pytest.approx(df.loc[c, col], rel=1e-12), (f, col)
        assert df.loc[o, "approach_source"] == f"series to t0 of {c}"
        # per opening: the masses add up, each opening has its clogging verdict
        parts = df.loc[o, ["passed_mass_o1", "passed_mass_o2"]].astype(float)
        assert parts.sum() == pytest.approx(df.loc[o, "passed_mass"], rel=1e-9)
        for k in (1, 2):
            assert df.loc[o, f"jammed_o{k}"] in (True, False)
            assert 0.0 <= df.loc[o, f"arch_height_over_Ho{k}"] <= 1.0
            assert df.loc[o, f"jammed_o{k}"] == (not math.isnan(df.loc[o, f"t_clog_o{k}"]))
        assert df.loc[o, "open_area_ratio"] == pytest.approx(
            sum((r[1] - r[0]) * (r[3] - r[2]) for r in (SLOT, WINDOW)) / (0.6 * 0.5))
        assert df.loc[c, "open_area_ratio"] == 0.0 and df.loc[c, "slit_count"] == 2

    md = (study / "report.md").read_text()
    # the barrier by its openings, not by its narrowest one
    assert "## Barrier" in md and "2 openings (width x height: 0.25 m x 0.5 m, 0.15 m x 0.3 m)" \
        in md and "open area ratio 0.567" in md
    header = next(ln for ln in md.splitlines() if ln.startswith("| case | θ"))
    assert "openings" in header and "open area ratio" in header and "S/r" not in header
    assert "F_max^N [kN]" in header and "MA" not in header  # one peak force
    # a figure per opening, one line per sweep value
    for k in (1, 2):
        assert f"figures/fig_opening{k}.png" in md
        assert (study / "figures" / f"fig_opening{k}.png").read_bytes()[:4] == b"\x89PNG"
    full, results = compute_study(study)
    cases = _cases(full, results)
    fig = draw_opening(2, cases)
    passed_axis = fig.axes[0]
    assert len(passed_axis.get_lines()) == len(FRICTIONS)
    labels = [t.get_text() for t in passed_axis.get_legend().get_texts()]
    assert labels == [f"θ = 40°, contact.friction = {f:g}" for f in FRICTIONS]
    for draw in (draw_pct_nr, draw_force_moment):
        ax = draw(full).axes[0]
        assert len(ax.get_lines()) == len(FRICTIONS)
        assert [t.get_text() for t in ax.get_legend().get_texts()] == labels
        assert "open area ratio" in ax.get_xlabel()
    assert "[kN]" in draw_force_moment(full).axes[0].get_ylabel()
    assert "[kN m]" in draw_force_moment(full).axes[1].get_ylabel()

    # the deposits are coloured by height, not by a speed that is zero everywhere
    end = re.findall(r"- oblique: (end[^\n]*)", md)
    assert len(end) == len(IDS) and all("coloured by height" in e for e in end), end
    assert "pictures/contact_sheet.png" in md
