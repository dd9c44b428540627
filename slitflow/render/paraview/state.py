"""A ParaView state for one case, and its picture rendered headless by ParaView itself.

``write_state(case)`` writes ``<case>/paraview/case_state.py`` next to ``case.pvd``: a ParaView
*Python* state, the scene of :mod:`slitflow.render.paraview.scene` after a ``SETTINGS``
dictionary made here from the case (camera, colour range, channel box). A Python state rather
than a ``.pvsm`` XML state because the same file runs in the GUI (``paraview --script=...`` or
File > Load State) and in ``pvpython``, it finds ``case.pvd`` relative to its own location (a
``.pvsm`` stores absolute file names and asks for new ones when the folder has moved), and it
is short, readable code that does not depend on the ParaView version's proxy XML.

``screenshot(case, png)`` runs ``pvpython`` under ``xvfb-run`` on the state with the epilogue
:mod:`slitflow.render.paraview.screenshot` (Debian's ParaView needs an X server to render;
``--force-offscreen-rendering`` alone crashes it) and checks that the PNG was written, because
pvpython exits 0 after errors.

The camera is computed here (:meth:`slitflow.render.camera.Camera.fit`), not left to
ParaView's "reset camera", so that a caller knows where every point lands in the picture
(:meth:`~slitflow.render.camera.Camera.project`, used by the tests); the colours are the
palette of every picture (:mod:`slitflow.render.palette`).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from slitflow.atomic import atomic_write_text
from slitflow.errors import SlitflowError
from slitflow.folders import CASE_FILES, Derived
from slitflow.render import palette
from slitflow.render.camera import Camera

__all__ = ["ParaViewError", "STATE_NAME", "case_settings", "pvd_times", "screenshot",
           "state_text", "write_state"]

STATE_NAME = "case_state.py"
# From upstream, from the y = 0 side and from above: the grains on the bed, the barrier's
# upstream face and the slit are all seen.
VIEW_DIRECTION = (-1.0, -1.3, 1.1)
SIZE = (1200, 675)  # default picture [px]
FILL = 0.88  # the channel's corners land within this fraction of the picture's half-sizes
HERE = Path(__file__).parent


class ParaViewError(SlitflowError):
    """ParaView, ``xvfb-run`` or the case's frames are missing, or the render failed."""


def channel_camera(lo, hi, up, size: tuple[int, int] = SIZE) -> Camera:
    """The camera looking along ``VIEW_DIRECTION`` at the box ``lo..hi`` [m], as close as lets
    every corner land within ``FILL`` of a picture of ``size`` pixels."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    corners = np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])
                        for c in (lo[2], hi[2])])
    return Camera.fit(corners, (lo + hi) / 2, VIEW_DIRECTION, up, size[0] / size[1], fill=FILL)


def pvd_times(pvd: Path) -> list[float]:
    """The time values of a ``.pvd`` collection, sorted, once each."""
    text = pvd.read_text()
    return sorted({float(m) for m in re.findall(r'timestep="([^"]+)"', text)})


def _channel_box(case: Path, params: dict, frames) -> tuple[np.ndarray, np.ndarray]:
    """The channel from ``parameters.geometry`` (x down the channel, y across, z normal to the
    bed); for a case without it, the simulation box of the first frame."""
    g = params.get("geometry") or {}
    if all(isinstance(g.get(k), (int, float)) for k in ("length", "width", "height")):
        return np.zeros(3), np.array([g["length"], g["width"], g["height"]], dtype=float)
    for fr in frames:
        box = np.asarray(fr.box, dtype=float)
        if box.shape == (3, 2) and np.all(np.isfinite(box)):
            return box[:, 0], box[:, 1]
    raise ParaViewError(f"{case / CASE_FILES['case_json']}: no parameters.geometry and no "
                        "frame with a box: cannot place the camera")


def case_settings(case: str | os.PathLike, size: tuple[int, int] = SIZE) -> dict:
    """The ``SETTINGS`` of a case's state (``<case>/paraview/case.pvd`` and ``case.h5`` must
    exist): the camera, the speed range over all frames and the channel box."""
    from slitflow.io.h5 import iter_h5_frames

    case = Path(case)
    info = json.loads((case / CASE_FILES["case_json"]).read_text())
    params = info.get("parameters") or {}
    frames = list(iter_h5_frames(case / CASE_FILES["case_h5"]))
    lo, hi = _channel_box(case, params, frames)
    speed_max = 0.0
    for fr in frames:
        if fr.natoms and all(c in fr.columns for c in ("vx", "vy", "vz")):
            v = fr.stack("vx", "vy", "vz")
            speed_max = max(speed_max, float(np.sqrt(np.einsum("ij,ij->i", v, v)).max()))
    g = np.asarray(Derived.of(info).gravity_vector or (0.0, 0.0, -1.0), dtype=float)
    up = -g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, 1.0])
    cam = channel_camera(lo, hi, tuple(up), size)
    return {
        "pvd": "case.pvd",
        "written_in": str((case / CASE_FILES["paraview"]).resolve()),
        "case_id": info.get("case_id", case.name),
        "camera": cam.to_paraview(),
        "channel": [[float(v) for v in lo], [float(v) for v in hi]],
        "speed_max": float(f"{speed_max:.3g}") if speed_max > 0 else 1.0,
        "colormap": palette.paraview_colormap(),
        "background": list(palette.BACKGROUND),
        "barrier_colour": list(palette.PARAVIEW_BARRIER),
        "barrier_opacity": palette.BARRIER_OPACITY["oblique"],
        "line_colour": list(palette.PARAVIEW_LINES),
        "sphere_resolution": [16, 12],
        "colorbar_position": [0.86, 0.15],
        "size": list(size),
        **_barrier_load(case, info),
    }


def _barrier_load(case: Path, info: dict) -> dict:
    """With ``output.barrier_pressure``: the per-triangle load beside the series
    (:mod:`slitflow.io.vtk.load`) and its largest barrier-normal pressure [Pa] over all steps,
    the fixed top of its colour range; {} without it."""
    from slitflow.io.barrier_load import load_paths, read_mesh_load

    record = Derived.of(info).barrier_pressure
    if not record or not (case / CASE_FILES["paraview"] / "barrier_load.pvd").exists():
        return {}
    top = max((float(np.max(read_mesh_load(p).traction[:, 0], initial=0.0))
               for _, p in load_paths(case, record["mesh"])), default=0.0)
    return {"barrier_load": "barrier_load.pvd",
            "pressure_max": float(f"{top:.3g}") if top > 0 else 1.0}


def state_text(settings: dict) -> str:
    """The state: the scene (:mod:`slitflow.render.paraview.scene`), the case's settings, the
    call."""
    scene = (HERE / "scene.py").read_text()
    head = (f"# ParaView state of case {settings['case_id']!r}, written by slitflow.\n"
            "# Open it with `paraview --script=case_state.py` (or File > Load State), or run\n"
            "# it with pvpython. It reads case.pvd from its own folder.\n")
    lines = ",\n".join(f"    {k!r}: {v!r}" for k, v in settings.items())
    tail = (
        f"\n\nSETTINGS = {{\n{lines},\n}}\n\n"
        "try:  # the folder the state is in; where it was written when run without a file\n"
        "    HERE = os.path.dirname(os.path.abspath(__file__))\n"
        "except NameError:\n"
        "    HERE = SETTINGS['written_in']\n"
        "SCENE = build(SETTINGS, HERE)\n")
    return head + scene + tail


def write_state(case: str | os.PathLike, size: tuple[int, int] = SIZE) -> Path:
    """Write ``<case>/paraview/case_state.py`` (atomically); returns its path."""
    case = Path(case)
    out = case / CASE_FILES["paraview"] / STATE_NAME
    atomic_write_text(out, state_text(case_settings(case, size)))
    return out


def pvpython_env() -> dict[str, str]:
    """The environment for Debian's pvpython: without the venv's variables, or it imports the
    venv's vtk and numpy and crashes."""
    env = dict(os.environ)
    for k in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):
        env.pop(k, None)
    return env


def render_tools() -> tuple[str, str]:
    """``pvpython`` and ``xvfb-run``, or a :class:`ParaViewError` naming what is missing."""
    pvpython = os.environ.get("SLITFLOW_PVPYTHON") or shutil.which("pvpython")
    if not pvpython:
        raise ParaViewError("pvpython not found (Debian: apt-get install python3-paraview; "
                            "or set SLITFLOW_PVPYTHON)")
    xvfb = shutil.which("xvfb-run")
    if not xvfb:
        raise ParaViewError("xvfb-run not found (Debian: apt-get install xvfb xauth): "
                            "pvpython needs an X server to render")
    return pvpython, xvfb


def screenshot(state: str | os.PathLike, png: str | os.PathLike, time: float,
               size: tuple[int, int] = SIZE, timeout: float = 900) -> dict:
    """Render ``state`` at ``time`` [s] into ``png`` with pvpython under xvfb-run; returns the
    ``RESULT`` of :mod:`slitflow.render.paraview.screenshot` (time shown, size, and the camera
    ParaView used, as its view properties: :meth:`~slitflow.render.camera.Camera.from_paraview`
    reads it)."""
    pvpython, xvfb = render_tools()
    png = Path(png).resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    tmp = png.with_name(f".{png.stem}.{os.getpid()}.png")
    script = HERE / "screenshot.py"
    args = [pvpython, str(script), str(Path(state).resolve()), str(tmp), repr(float(time)),
            str(size[0]), str(size[1])]
    auth_dir = Path(tempfile.mkdtemp(prefix="slitflow-xauth-"))
    try:
        for attempt in range(2):
            # pvpython aborts ("bad X server connection") when its display is not there:
            # -noreset, because pvpython's MPI start-up connects and disconnects, and an Xvfb
            # resetting after its last client left refuses the next one (seen on a busy
            # machine); a display number of this process's own (xvfb-run -a starts everyone
            # at 99 and can race), an X authority file of our own, and one retry.
            first = 100 + (os.getpid() * 7 + attempt * 131) % 800
            cmd = [xvfb, "-a", "-n", str(first), "-f", str(auth_dir / "Xauthority"),
                   "-s", "-screen 0 1920x1080x24 -noreset", *args]
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                                  env=pvpython_env(), stdin=subprocess.DEVNULL)
            if "bad X server connection" not in proc.stderr:
                break
        lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
        if not lines or not tmp.is_file() or tmp.stat().st_size == 0:
            err = [ln for ln in (proc.stderr + proc.stdout).splitlines()
                   if "Error" in ln or "error" in ln] or proc.stderr.strip().splitlines()
            raise ParaViewError(f"pvpython did not write {png.name} (exit {proc.returncode})"
                                + (f": {err[-1].strip()}" if err else ""))
        os.replace(tmp, png)
    except subprocess.TimeoutExpired:
        raise ParaViewError(f"pvpython did not finish {png.name} in {timeout:.0f} s") from None
    finally:
        tmp.unlink(missing_ok=True)
        shutil.rmtree(auth_dir, ignore_errors=True)
    return json.loads(lines[-1][len("RESULT "):])
