"""ParaView output: checked with ParaView itself (pvpython) and rendered with pyvista."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import slitflow.render.paraview.probe
from slitflow.io import read_frames
from slitflow.io.vtk import write_case_pvd
from tests import io_fixtures

data_case = io_fixtures.data_case  # the committed LIGGGHTS output (tests/data)
STEPS = io_fixtures.STEPS


@pytest.fixture(scope="module")
def pvd_case(data_case, tmp_path_factory) -> Path:
    dst = tmp_path_factory.mktemp("pvd") / "case"
    shutil.copytree(data_case, dst)
    write_case_pvd(dst)
    return dst


def test_vtp_content(pvd_case):
    pv = pytest.importorskip("pyvista")
    out = pvd_case / "paraview"
    assert {p.name for p in out.iterdir()} == {"case.pvd", "particles.pvd", "barrier.vtp",
                                               "particles"}
    (fr,) = read_frames(pvd_case / "post/particles_5000.dump")
    m = pv.read(out / "particles/particles_5000.vtp")
    assert m.n_points == fr.natoms == m.n_cells
    np.testing.assert_array_equal(m.points, fr.stack("x", "y", "z"))
    np.testing.assert_array_equal(m["id"], fr["id"])
    np.testing.assert_array_equal(m["angular_velocity"][:, 1], fr["omegay"])
    v = fr.stack("vx", "vy", "vz")
    np.testing.assert_allclose(m["speed"], np.linalg.norm(v, axis=1))
    np.testing.assert_allclose(m["kinetic_energy"], 0.5 * fr["mass"] * (v**2).sum(1))
    assert pv.read(out / "particles/particles_7000.vtp").n_points == 0
    b = pv.read(out / "barrier.vtp")
    assert b.n_cells == 4 and b.bounds[0] == b.bounds[1] == 1.0


def _pvpython_env() -> dict[str, str]:
    env = dict(os.environ)
    for k in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):
        env.pop(k, None)
    return env


def test_pvd_opens_in_paraview(pvd_case):
    exe = shutil.which("pvpython")
    if exe is None:
        print("SKIP reason: pvpython not found (apt-get install python3-paraview)")
        pytest.skip("pvpython not found (apt-get install --no-install-recommends python3-paraview)")
    proc = subprocess.run([exe, slitflow.render.paraview.probe.__file__, str(pvd_case / "paraview/case.pvd")],
                          capture_output=True, text=True, timeout=300, env=_pvpython_env(),
                          cwd=pvd_case)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    assert lines, f"pvpython printed no result (rc {proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    assert "ERROR" not in proc.stderr, proc.stderr  # pvpython exits 0 even after reader errors
    res = json.loads(lines[-1][len("RESULT "):])
    np.testing.assert_allclose(res["times"], np.array(STEPS) * io_fixtures.TIMESTEP)
    counts = [f.natoms for f in read_frames(str(pvd_case / "post/particles_*.dump"))]
    assert [p[0] for p in res["points"]] == counts  # block 0: the particles
    assert {p[1] for p in res["points"]} == {8}  # block 1: the barrier at every time
    assert {"velocity", "speed", "kinetic_energy", "angular_velocity", "radius", "id"} <= set(
        res["arrays"])


RENDER = r"""
import sys
import numpy as np
import pyvista as pv
pv.OFF_SCREEN = True
parts = pv.read(sys.argv[1])
barrier = pv.read(sys.argv[2])
pl = pv.Plotter(off_screen=True, window_size=(400, 300))
pl.set_background("white")
pl.add_mesh(barrier, color="grey", opacity=0.6)
pl.add_mesh(parts.glyph(geom=pv.Sphere(radius=1.0), scale="radius", orient=False),
            scalars="speed", cmap="viridis")
pl.camera_position = "xy"
pl.reset_camera()
img = pl.screenshot(sys.argv[3], return_img=True)
print("SHAPE", img.shape)
"""


def test_render_is_not_blank(pvd_case, tmp_path):
    pytest.importorskip("pyvista")
    png = tmp_path / "frame.png"
    out = pvd_case / "paraview"
    # in a subprocess: without a working EGL, VTK segfaults instead of raising
    proc = subprocess.run([sys.executable, "-c", RENDER, str(out / "particles/particles_3000.vtp"),
                           str(out / "barrier.vtp"), str(png)],
                          capture_output=True, text=True, timeout=300)
    if proc.returncode < 0:
        pytest.skip(f"off-screen rendering crashed (signal {-proc.returncode}): no EGL/OSMesa?")
    assert proc.returncode == 0, proc.stderr
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert img.shape == (300, 400, 3)
    not_white = (np.abs(img - 255).sum(axis=2) > 30).mean()
    assert 0.02 < not_white < 0.95, f"{not_white:.3f} of the pixels are drawn"
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20, "more than a flat silhouette"
