"""A ParaView state for one case, and its picture rendered headless by ParaView itself.

``write_state(case)`` writes ``<case>/paraview/case_state.py`` next to ``case.pvd``: a ParaView
*Python* state, the scene of :mod:`slitflow.io.pv_scene` after a ``SETTINGS`` dictionary made
here from the case (camera, colour range, channel box). A Python state rather than a ``.pvsm``
XML state because the same file runs in the GUI (``paraview --script=...`` or File > Load
State) and in ``pvpython``, it finds ``case.pvd`` relative to its own location (a ``.pvsm``
stores absolute file names and asks for new ones when the folder has moved), and it is short,
readable code that does not depend on the ParaView version's proxy XML.

``screenshot(case, png)`` runs ``pvpython`` under ``xvfb-run`` on the state with the epilogue
:mod:`slitflow.io.pv_screenshot` (Debian's ParaView needs an X server to render;
``--force-offscreen-rendering`` alone crashes it) and checks that the PNG was written, because
pvpython exits 0 after errors.

The camera is computed here, not left to ParaView's "reset camera", so that a caller knows
where every point lands in the picture (:meth:`Camera.project`, used by the tests).
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slitflow.atomic import atomic_write_text
from slitflow.errors import SlitflowError
from slitflow.folders import CASE_FILES

__all__ = ["Camera", "ParaViewError", "STATE_NAME", "case_settings", "pvd_times",
           "screenshot", "state_text", "write_state"]

STATE_NAME = "case_state.py"
# From upstream, from the y = 0 side and from above: the grains on the bed, the barrier's
# upstream face and the slit are all seen.
VIEW_DIRECTION = (-1.0, -1.3, 1.1)
VIEW_ANGLE = 30.0  # ParaView's default vertical view angle [deg]
SIZE = (1200, 675)  # default picture [px]
FILL = 0.88  # the channel's corners land within this fraction of the picture's half-sizes
BACKGROUND = [1.0, 1.0, 1.0]
COLORMAP = "Viridis (matplotlib)"  # no grey in it: grains never look like the barrier
BARRIER_OPACITY = 0.4


class ParaViewError(SlitflowError):
    """ParaView, ``xvfb-run`` or the case's frames are missing, or the render failed."""


@dataclass(frozen=True)
class Camera:
    """A perspective camera as VTK defines it (vertical view angle, in degrees)."""

    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    view_up: tuple[float, float, float]
    view_angle: float = VIEW_ANGLE

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit vectors right, up (orthogonalised ``view_up``) and forward of the view."""
        fwd = np.subtract(self.focal_point, self.position, dtype=float)
        fwd /= np.linalg.norm(fwd)
        up = np.asarray(self.view_up, dtype=float)
        up = up - fwd * (up @ fwd)
        up /= np.linalg.norm(up)
        return np.cross(fwd, up), up, fwd

    def project(self, points, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """Pixel columns/rows (row 0 at the top) and depths of ``points`` (n, 3)."""
        right, up, fwd = self.axes()
        rel = np.atleast_2d(np.asarray(points, dtype=float)) - np.asarray(self.position)
        depth = rel @ fwd
        t = math.tan(math.radians(self.view_angle) / 2)
        ndc_x = (rel @ right) / (depth * t * width / height)
        ndc_y = (rel @ up) / (depth * t)
        px = np.column_stack([(ndc_x + 1) * width / 2, (1 - ndc_y) * height / 2])
        return px, depth

    def pixel_radius(self, radius, depth, height: int) -> np.ndarray:
        """On-screen radius [px] of a sphere of ``radius`` at ``depth``."""
        t = math.tan(math.radians(self.view_angle) / 2)
        return np.asarray(radius, dtype=float) / (np.asarray(depth) * t) * height / 2

    @classmethod
    def fitting(cls, lo, hi, up, size: tuple[int, int] = SIZE) -> Camera:
        """The camera looking along ``VIEW_DIRECTION`` at the box ``lo..hi``, as close as lets
        every corner land within ``FILL`` of the picture."""
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        focal = (lo + hi) / 2
        back = np.asarray(VIEW_DIRECTION, dtype=float)
        back /= np.linalg.norm(back)
        probe = cls(tuple(focal + back), tuple(focal), tuple(up))
        right, upv, fwd = probe.axes()
        corners = np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])
                            for c in (lo[2], hi[2])]) - focal
        t = math.tan(math.radians(VIEW_ANGLE) / 2) * FILL
        aspect = size[0] / size[1]
        dist = max(np.max(np.abs(corners @ right) / (t * aspect) - corners @ fwd),
                   np.max(np.abs(corners @ upv) / t - corners @ fwd))
        return cls(tuple(float(v) for v in focal + back * dist), tuple(float(v) for v in focal),
                   tuple(float(v) for v in upv))

    def as_dict(self) -> dict:
        return {"position": list(self.position), "focal_point": list(self.focal_point),
                "view_up": list(self.view_up), "view_angle": self.view_angle}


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
    g = np.asarray((info.get("derived") or {}).get("gravity_vector") or (0.0, 0.0, -1.0),
                   dtype=float)
    up = -g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, 1.0])
    cam = Camera.fitting(lo, hi, tuple(up), size)
    return {
        "pvd": "case.pvd",
        "written_in": str((case / CASE_FILES["paraview"]).resolve()),
        "case_id": info.get("case_id", case.name),
        "camera": cam.as_dict(),
        "channel": [[float(v) for v in lo], [float(v) for v in hi]],
        "speed_max": float(f"{speed_max:.3g}") if speed_max > 0 else 1.0,
        "colormap": COLORMAP,
        "background": BACKGROUND,
        "barrier_opacity": BARRIER_OPACITY,
        "sphere_resolution": [16, 12],
        "colorbar_position": [0.86, 0.15],
        "size": list(size),
    }


def state_text(settings: dict) -> str:
    """The state: the scene (:mod:`slitflow.io.pv_scene`), the case's settings, the call."""
    scene = (Path(__file__).with_name("pv_scene.py")).read_text()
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
    ``RESULT`` of :mod:`slitflow.io.pv_screenshot` (time shown, size, camera used)."""
    pvpython, xvfb = render_tools()
    png = Path(png).resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    tmp = png.with_name(f".{png.stem}.{os.getpid()}.png")
    script = Path(__file__).with_name("pv_screenshot.py")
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
