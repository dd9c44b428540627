"""Pictures and movies rendered for real (VTK off-screen through EGL), checked in the image:
grains where the frame has them, spheres of their radius, the barrier visible, the PNG small,
the movie decodable with its frames; and without a GL context the report still completes while
``slitflow render`` stops with a one-line error."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from slitflow.render import gl
from tests.conftest import slitflow_cli

#: An environment where libglvnd finds no EGL vendor and X has no display: VTK cannot make a
#: context (checked by the first test).
NO_GL = {k: v for k, v in os.environ.items() if k != "DISPLAY"} | {
    "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent.json"}


@pytest.fixture(scope="module")
def has_gl():
    why = gl.probe()
    if why is not None:
        pytest.fail(f"off-screen rendering must work for these tests: {why}")


def synthetic_case(barrier_x=2.0) -> dict:
    """A case.json with what a picture reads: a 4 m channel, a barrier with one slit."""
    width, height, slit = 1.0, 0.8, 0.2
    lo, hi = (width - slit) / 2, (width + slit) / 2
    return {
        "case": {"id": "synthetic", "slope": 30.0, "slit_over_r": 4.0, "closed": False,
                 "slit_width": slit},
        "parameters": {"geometry": {"length": 4.0, "width": width, "height": height,
                                    "block_length": 1.0, "block_front": 1.2,
                                    "barrier_x": barrier_x, "barrier_thickness": 0.0}},
        "derived": {"timestep": 1e-4, "barrier": {
            "x": barrier_x, "width": width, "height": height, "thickness": 0.0,
            "slit_width": slit, "slit_count": 1, "slit_spacing": 0.0,
            "slits": [[lo, hi]], "panels": [[0.0, lo], [hi, width]]}},
    }


def frame(points, radius, speed) -> dict:
    pts = np.asarray(points, float)
    n = len(pts)
    return {"id": np.arange(1, n + 1), "type": np.ones(n, np.int64), "x": pts[:, 0],
            "y": pts[:, 1], "z": pts[:, 2], "vx": np.asarray(speed, float) * np.ones(n),
            "vy": np.zeros(n), "vz": np.zeros(n), "radius": np.asarray(radius, float) * np.ones(n),
            "mass": np.ones(n)}


def _differs(a: np.ndarray, b: np.ndarray, at: np.ndarray, tol: int = 30) -> np.ndarray:
    """At each pixel (col, row) of ``at``: do the two images differ there?"""
    c = np.clip(np.round(at).astype(int), 0, [a.shape[1] - 1, a.shape[0] - 1])
    return np.abs(a[c[:, 1], c[:, 0]].astype(int) - b[c[:, 1], c[:, 0]].astype(int)).sum(1) > tol


def test_no_gl_environment_really_fails():
    """The NO_GL environment makes VTK's test render fail for real (here a crash in EGL)."""
    p = subprocess.run([sys.executable, "-c", gl.PROBE], env=NO_GL, capture_output=True,
                       text=True, timeout=gl.TIMEOUT)
    assert not (p.returncode == 0 and p.stdout.startswith("ok")), p.stdout


#: A fresh process without a display: probe, then draw one sphere with pyvista; prints the
#: window class the probe chose, the class pyvista's window has and the brightest pixel.
DRAW_AFTER_PROBE = """
import os
from slitflow.render import gl
assert gl.probe() is None
import pyvista as pv
pl = pv.Plotter(off_screen=True, window_size=(32, 32))
pl.add_mesh(pv.Sphere())
img = pl.screenshot(return_img=True)
print(os.environ[gl.WINDOW_VARIABLE], pl.ren_win.GetClassName(), int(img.max()))
"""


def test_probe_picks_the_window_class_that_drew(has_gl):
    """Without a display VTK would try X first and warn "bad X server connection"; after the
    probe the process creates the window class that drew the probe's sphere, with no warning."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", gl.WINDOW_VARIABLE)}
    p = subprocess.run([sys.executable, "-c", DRAW_AFTER_PROBE], capture_output=True,
                       text=True, env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    chosen, created, brightest = p.stdout.split()
    assert chosen in gl.WINDOW_CLASSES and created == chosen
    assert int(brightest) > 0
    assert "bad X server connection" not in p.stderr


def test_synthetic_clusters_colour_size_and_barrier(has_gl, tmp_path):
    from slitflow.render.camera import study_cameras
    from slitflow.render.picture import Painter, png_bytes
    from slitflow.render.scene import case_scene

    scene = case_scene(synthetic_case())
    bare = case_scene(synthetic_case())
    bare.barrier_points = bare.barrier_triangles = None
    cams = study_cameras([scene], 800 / 450)
    slow = [(0.6 + 0.1 * i, 0.3 + 0.1 * j, 0.05) for i in range(3) for j in range(3)]
    fast_centre = (1.5, 0.5, 0.3)
    cols = frame(slow + [fast_centre], [0.05] * 9 + [0.25], [0.0] * 9 + [cams.speed_max])
    empty = frame(np.zeros((0, 3)), [], [])
    with Painter(cams) as p:
        img = p.draw(scene, cols, 1.5, "oblique")
        none = p.draw(scene, empty, 1.5, "oblique")
        no_barrier = p.draw(bare, empty, 1.5, "oblique")
        px_slow = p.project(np.asarray(slow), "oblique")
        c = np.asarray(fast_centre)
        cam = np.asarray(cams.oblique.position)
        fwd = (c - cam) / np.linalg.norm(c - cam)
        right = np.cross(fwd, [0, 0, 1.0])
        right /= np.linalg.norm(right)
        px_fast, px_edge = p.project(np.array([c, c + 0.25 * right]), "oblique")
        panel = p.project(np.array([[2.0, 0.2, 0.4]]), "oblique")
    assert img.shape == (450, 800, 3) and len(np.unique(img.reshape(-1, 3), axis=0)) > 50
    # grains are drawn where the frame has them, and only there
    assert _differs(img, none, px_slow).all()
    assert not _differs(img, none, px_slow + [0, 120]).any()  # bed below them: unchanged
    # colour by speed (viridis): at rest dark purple (B, R > G), at the top yellow (R, G > B)
    r, g, b = (img[int(round(px_slow[4][1])), int(round(px_slow[4][0]))].astype(int))
    assert b > g + 20 and r > g
    r, g, b = img[int(round(px_fast[1])), int(round(px_fast[0]))].astype(int)
    assert r > b + 60 and g > b + 60
    # a sphere of its radius: the yellow blob spans the projected diameter (within 15 %)
    row = img[int(round(px_fast[1]))].astype(int)
    yellow = np.flatnonzero((row[:, 0] > row[:, 2] + 60) & (row[:, 1] > row[:, 2] + 60))
    expected = 2 * abs(px_edge[0] - px_fast[0])
    assert abs((yellow.max() - yellow.min() + 1) - expected) < 0.15 * expected
    # the barrier is drawn (a panel's pixel changes when the barrier is left out)
    assert _differs(none, no_barrier, panel).all()
    assert len(png_bytes(img)) < 150_000


@pytest.fixture(scope="module")
def ran(smoke_ran, tmp_path_factory) -> Path:
    dst = tmp_path_factory.mktemp("render") / "smoke"
    shutil.copytree(smoke_ran, dst)
    return dst


def test_real_run_pictures_show_its_grains(has_gl, ran, tmp_path):
    from PIL import Image

    from slitflow.render.camera import study_cameras
    from slitflow.render.picture import Painter
    from slitflow.render.scene import grain_points
    from slitflow.render.study import render_sources, study_sources

    notes: list[str] = []
    sources = study_sources(ran, [(c.name, c.name) for c in sorted(ran.iterdir())
                                  if (c / "case.json").is_file()], False, notes)
    assert len(sources) == 2, notes
    res = render_sources(sources, tmp_path / "pictures")
    names = {(p.case_id, p.moment.name, p.view) for p in res.pictures}
    for s in sources:
        assert (s.case_id, "end", "oblique") in names and (s.case_id, "end", "slit") in names
        assert {m for c, m, _ in names if c == s.case_id} >= {"arrival", "end"}
    for p in res.pictures:
        assert p.path.stat().st_size <= 150_000
        im = np.asarray(Image.open(p.path).convert("RGB"))
        assert im.shape == (450, 800, 3) and im.std() > 10
    # the last frame of a real run: its grains' pixels are where the grains are (the closed
    # barrier's case, whose grains all stay in the oblique view's stretch)
    src = next(s for s in sources if s.scene.closed)
    cols = src.load(src.steps[-1])
    pos, _, _ = grain_points(cols, src.scene.n_types)
    cams = study_cameras([s.scene for s in sources], 800 / 450)
    with Painter(cams) as p:
        img = p.draw(src.scene, cols, 0.0, "oblique")
        none = p.draw(src.scene, {k: v[:0] for k, v in cols.items()}, 0.0, "oblique")
        at = p.project(pos, "oblique")
    inside = (at[:, 0] >= 0) & (at[:, 0] < 800) & (at[:, 1] >= 0) & (at[:, 1] < 450)
    assert inside.mean() > 0.95
    assert _differs(img, none, at[inside]).mean() > 0.9


def test_movie_decodes_with_every_frame(has_gl, ran, tmp_path):
    import imageio.v2 as iio

    from slitflow.render.movie import write_movie
    from slitflow.render.sources import folder_source

    case = next(c for c in sorted(ran.iterdir()) if (c / "case.json").is_file())
    src = folder_source(case)
    out, n = write_movie([src], tmp_path / "m.mp4", fps=5)
    assert n == len(src.steps) > 3
    with iio.get_reader(out) as r:
        frames = [f for f in r]
    assert len(frames) == n and frames[0].shape == (450, 800, 3)
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 0.5  # it moves


def test_cli_study_grid_gif_and_pictures(has_gl, ran, tmp_path):
    import imageio.v2 as iio

    gif = tmp_path / "grid.gif"
    res = slitflow_cli("render", str(ran), "--movie", "--gif", "--out", str(gif),
                       timeout=3600)
    assert res.returncode == 0, res.stderr
    frames = iio.mimread(gif)
    steps = {int(p.stem.split("_")[1]) for c in ran.iterdir() for p in c.glob(
        "post/particles_*.dump")}
    assert len(frames) == len(steps)
    assert frames[0].shape[:2] == (450, 1600)  # two tiles of 800 x 450 side by side
    res = slitflow_cli("render", str(ran), "--out", str(tmp_path / "pics"), timeout=3600)
    assert res.returncode == 0, res.stderr
    sheet = tmp_path / "pics" / "contact_sheet.png"
    assert sheet.is_file() and sheet.stat().st_size <= 150_000


def test_without_gl_render_fails_with_one_line(ran, tmp_path):
    res = slitflow_cli("render", str(ran), env=NO_GL, timeout=3600)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: no OpenGL context"), res.stderr
    assert not (ran / "pictures").exists()
