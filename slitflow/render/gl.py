"""Is there an OpenGL context to render pictures off-screen, and the error when there is not.

VTK picks its off-screen window at run time (EGL without a display, else X, else OSMesa). When
none works it may not raise but crash the interpreter in the GL layer (a segmentation fault in
``vtkEGLRenderWindow``), so the question is asked once per process in a child process that
renders a small sphere and reads the pixels back; the verdict is cached. A report then skips
its pictures with one note, and ``slitflow render`` stops with a one-line error (exit 2).

VTK 9.4+ tries the X window first and, without a display, prints "bad X server connection"
before it falls back to EGL. The probe reports the window class that drew the sphere, and
that class becomes this process's default (``VTK_DEFAULT_OPENGL_WINDOW``, VTK's runtime
setting; processes started afterwards inherit it), so pictures are drawn without the failed
attempt and its warning. A class the user has set is kept.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys

from slitflow.errors import SlitflowError

__all__ = ["WINDOW_CLASSES", "WINDOW_VARIABLE", "RenderUnavailable", "assume", "probe", "require",
           "reset"]

#: The child: a 16 x 16 off-screen window, one sphere, the pixels read back; prints the
#: window class when the sphere is drawn (some pixels differ from the black background).
PROBE = """
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the GL window factory)
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderWindow,
                                         vtkRenderer, vtkWindowToImageFilter)
from vtkmodules.util.numpy_support import vtk_to_numpy
src = vtkSphereSource()
mapper = vtkPolyDataMapper(); mapper.SetInputConnection(src.GetOutputPort())
actor = vtkActor(); actor.SetMapper(mapper)
ren = vtkRenderer(); ren.AddActor(actor); ren.SetBackground(0, 0, 0)
win = vtkRenderWindow(); win.SetOffScreenRendering(1); win.SetSize(16, 16); win.AddRenderer(ren)
win.Render()
grab = vtkWindowToImageFilter(); grab.SetInput(win); grab.Update()
px = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
print("ok" if px.max() > 0 else "blank", win.GetClassName())
"""

#: VTK's environment variable naming the OpenGL window class to create.
WINDOW_VARIABLE = "VTK_DEFAULT_OPENGL_WINDOW"

#: Window classes the probe may report (VTK's runtime settings page).
WINDOW_CLASSES = ("vtkXOpenGLRenderWindow", "vtkEGLRenderWindow", "vtkOSOpenGLRenderWindow")

#: Seconds the child may take (it is a second or two; a loaded machine stretches that).
TIMEOUT = 900.0

_verdict: dict[str, str | None] = {}


class RenderUnavailable(SlitflowError):
    """No OpenGL context for off-screen rendering; the message names what is missing."""


def _display_note() -> str:
    display = os.environ.get("DISPLAY")
    egl = os.environ.get("__EGL_VENDOR_LIBRARY_FILENAMES")
    parts = [f"DISPLAY={display}" if display else "no DISPLAY"]
    if egl:
        parts.append(f"__EGL_VENDOR_LIBRARY_FILENAMES={egl}")
    return ", ".join(parts)


def _last_warning(text: str) -> str:
    """The last VTK warning of the child's output, without its log prefix."""
    for line in reversed(text.splitlines()):
        if "|" in line and ("WARN" in line or "ERR" in line):
            msg = line.split("|", 1)[1].strip()
            return msg.replace("\x1b[0m", "").strip()
    return ""


def _ask() -> str | None:
    try:
        p = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                           timeout=TIMEOUT, env=dict(os.environ, PYTHONWARNINGS="ignore"))
    except subprocess.TimeoutExpired:
        return f"the OpenGL probe did not finish in {TIMEOUT:.0f} s ({_display_note()})"
    if p.returncode == 0 and p.stdout.startswith("ok"):
        window = p.stdout.split()[-1]
        if window in WINDOW_CLASSES:
            os.environ.setdefault(WINDOW_VARIABLE, window)
        return None
    if p.returncode < 0:
        how = f"crashed ({signal.Signals(-p.returncode).name})"
    elif p.returncode == 0:
        how = "drew nothing (blank image)"
    else:
        how = f"failed (exit {p.returncode})"
    why = _last_warning(p.stderr) or (p.stderr.strip().splitlines() or [""])[-1]
    return (f"no OpenGL context for off-screen rendering: a test render with VTK {how}; "
            f"{_display_note()}" + (f"; VTK: {why}" if why else "")
            + " (needs an EGL vendor library with a GPU or Mesa, an X display, or OSMesa)")


def probe() -> str | None:
    """None when off-screen rendering works in this environment, else why not (one line).
    Asked once per process."""
    if "verdict" not in _verdict:
        _verdict["verdict"] = _ask()
    return _verdict["verdict"]


def require() -> None:
    """Raise :class:`RenderUnavailable` unless off-screen rendering works."""
    why = probe()
    if why is not None:
        raise RenderUnavailable(why)


def assume(verdict: str | None) -> None:
    """Take the verdict of another process of the same environment (a process started to
    draw pictures for one that has asked already) instead of asking again."""
    _verdict["verdict"] = verdict


def reset() -> None:
    """Forget the cached verdict (the environment changed)."""
    _verdict.clear()
