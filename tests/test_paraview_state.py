"""``slitflow paraview``: the state rendered by ParaView itself (pvpython under Xvfb), and the
picture checked: not blank, the grains where the frame has them, the barrier visible.

The state fixes the camera (``SETTINGS["camera"]``), so every grain centre and every point of
the barrier projects to a known pixel (:meth:`slitflow.render.camera.Camera.project`). The case
is ``tests/data/liggghts_case``, written by LIGGGHTS.
"""

from __future__ import annotations

import ast
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from slitflow.io.h5 import iter_h5_frames
from slitflow.render.camera import Camera
from tests.conftest import slitflow_cli

DATA = Path(__file__).parent / "data" / "liggghts_case"
SIZE = (640, 360)
WHEN = 0.2  # [s]: step 4000, 108 grains at the barrier
BAR = 0.84  # the colour bar's strip starts at this fraction of the width
COLOURED = 30  # max - min of R, G, B: the colour map; the barrier, text and lines are grey


def _settings(state: Path) -> dict:
    """The ``SETTINGS`` literal of a written state (read, not run)."""
    tree = ast.parse(state.read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "SETTINGS":
            return ast.literal_eval(node.value)
    raise AssertionError(f"{state}: no SETTINGS")


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    if shutil.which("pvpython") is None or shutil.which("xvfb-run") is None:
        pytest.skip("pvpython or xvfb-run not found (make test installs python3-paraview xvfb)")
    case = tmp_path_factory.mktemp("pv") / "case"
    shutil.copytree(DATA, case)
    png = case.parent / "shot.png"
    res = slitflow_cli("paraview", str(case), "--screenshot", str(png), "--time", str(WHEN),
                       "--size", str(SIZE[0]), str(SIZE[1]), timeout=900)
    assert res.returncode == 0, res.stderr
    assert png.is_file(), res.stdout
    state = case / "paraview" / "case_state.py"
    frame = min(iter_h5_frames(case / "case.h5"), key=lambda f: abs(f.time - WHEN))
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    return {"case": case, "state": state, "settings": _settings(state), "img": img,
            "frame": frame, "stdout": res.stdout}


def _camera(settings: dict) -> Camera:
    return Camera.from_paraview(settings["camera"])


def _grains(r) -> tuple[np.ndarray, np.ndarray]:
    """Projected centres [px] and on-screen radii of the grains of the frame shown."""
    cam, fr = _camera(r["settings"]), r["frame"]
    px, depth = cam.project(fr.stack("x", "y", "z"), *SIZE)
    return px, cam.pixel_radius(np.asarray(fr.columns["radius"]), depth, SIZE[1])


def _saturation(img: np.ndarray) -> np.ndarray:
    return img.max(axis=-1) - img.min(axis=-1)


def test_picture_is_not_blank(rendered):
    img = rendered["img"]
    assert img.shape == (SIZE[1], SIZE[0], 3)
    background = np.all(img == 255, axis=-1)
    assert 0.3 < background.mean() < 0.98
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50
    assert "t = 0.2 s" in rendered["stdout"]


def test_grains_drawn_where_the_frame_has_them(rendered):
    img, sat = rendered["img"], _saturation(rendered["img"])
    px, rad = _grains(rendered)
    inside = (px[:, 0] > 2) & (px[:, 0] < SIZE[0] - 3) & (px[:, 1] > 2) & (px[:, 1] < SIZE[1] - 3)
    assert inside.sum() >= 0.9 * len(px), "the camera does not show the grains"
    assert np.all(rad > 2), "grains too small to check"
    cols, rows = np.round(px[inside]).astype(int).T
    hit = sat[rows, cols] > COLOURED
    assert hit.mean() > 0.9, f"{(~hit).sum()} of {hit.size} grain centres not in colour-map colour"
    # and nothing coloured where there is no grain (the colour bar's strip aside)
    yy, xx = np.nonzero(sat > COLOURED)
    away = xx < BAR * SIZE[0]
    # the grains' extent in the picture is the extent of their projected discs
    for got, lo, hi in ((xx[away], px[:, 0] - rad, px[:, 0] + rad),
                        (yy[away], px[:, 1] - rad, px[:, 1] + rad)):
        assert abs(got.min() - lo[inside].min()) < 4 and abs(got.max() - hi[inside].max()) < 4
    d = np.hypot(xx[away, None] - px[None, :, 0], yy[away, None] - px[None, :, 1])
    near = np.any(d <= rad[None, :] + 3, axis=1)
    assert near.mean() > 0.97, f"{(~near).sum()} coloured pixels away from every grain"
    # the colour bar is there too: coloured pixels in its strip
    assert (sat[:, int(BAR * SIZE[0]):] > COLOURED).sum() > 200
    assert img.shape[0] == SIZE[1]


def test_barrier_visible(rendered):
    import meshio

    img = rendered["img"]
    mesh = meshio.read(rendered["case"] / "meshes" / "barrier.stl")
    tris = mesh.points[np.concatenate([c.data for c in mesh.cells if c.type == "triangle"])]
    rng = np.random.default_rng(0)
    w = rng.dirichlet([1, 1, 1], size=(len(tris), 40))
    centre = tris.mean(axis=1, keepdims=True)
    pts = centre + 0.85 * (np.einsum("tsk,tkd->tsd", w, tris) - centre)  # off the edges
    cam = _camera(rendered["settings"])
    px, _ = cam.project(pts.reshape(-1, 3), *SIZE)
    gpx, grad = _grains(rendered)
    clear = ~np.any(np.hypot(px[:, None, 0] - gpx[None, :, 0], px[:, None, 1] - gpx[None, :, 1])
                    <= grad[None, :] + 4, axis=1)
    ok = clear & (px[:, 0] >= 0) & (px[:, 0] < SIZE[0]) & (px[:, 1] >= 0) & (px[:, 1] < SIZE[1])
    assert ok.sum() > 50, "the barrier is hidden by grains or out of the picture"
    cols, rows = px[ok].astype(int).T
    rgb = img[rows, cols]
    grey = (_saturation(rgb) < COLOURED) & (rgb.sum(axis=-1) < 3 * 255 - 45)
    assert grey.mean() > 0.9, f"barrier drawn at {grey.mean():.0%} of its clear points"


def test_state_settings_follow_the_case(rendered):
    s = rendered["settings"]
    assert s["pvd"] == "case.pvd"
    assert (rendered["state"].parent / s["pvd"]).is_file()
    speeds = [np.sqrt((f.stack("vx", "vy", "vz") ** 2).sum(axis=1)).max()
              for f in iter_h5_frames(rendered["case"] / "case.h5") if f.natoms]
    assert max(speeds) * 0.99 <= s["speed_max"] * 1.01
    compile(rendered["state"].read_text(), str(rendered["state"]), "exec")


def test_case_without_frames_is_one_line_exit_2(tmp_path):
    case = tmp_path / "case"
    case.mkdir()
    shutil.copy(DATA / "case.json", case)
    shutil.copytree(DATA / "meshes", case / "meshes")
    res = slitflow_cli("paraview", str(case), "--no-open")
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    assert res.stderr.count("\n") == 1 and "no frames" in res.stderr, res.stderr
    assert not (case / "paraview").exists()


def test_missing_pvpython_is_one_line_exit_2(tmp_path):
    import os
    import sys

    bare = tmp_path / "bin"
    bare.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "SLITFLOW_PVPYTHON"}
    env["PATH"] = str(bare)
    case = tmp_path / "case"
    case.mkdir()
    shutil.copy(DATA / "case.json", case)
    res = slitflow_cli("paraview", str(case), "--screenshot", str(tmp_path / "x.png"), env=env)
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert "Traceback" not in res.stderr and "pvpython not found" in res.stderr
    assert res.stderr.count("\n") == 1
    assert Path(sys.executable).is_file()
