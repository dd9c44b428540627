"""Script run by ParaView's ``pvpython`` (under ``xvfb-run``) to render a case state to a PNG.

Usage: ``pvpython slitflow/render/paraview/screenshot.py STATE PNG TIME WIDTH HEIGHT``. It runs
the state ``slitflow paraview`` wrote (as ParaView would: ``__file__`` is the state, so
``case.pvd`` is found next to it), moves the animation to ``TIME`` [s], saves the view as
``PNG`` and prints one line ``RESULT {json}`` with the time shown, the image size and the camera
ParaView used, as its view properties (so a caller can project points into the image:
``slitflow.render.camera.Camera.from_paraview``). Only ParaView's Python and the standard
library are available here; pvpython exits 0 even after errors, so the caller checks the PNG
and the line.
"""

import json
import sys

#: The view properties of ParaView's camera (what ``Camera.from_paraview`` reads).
CAMERA = ("CameraPosition", "CameraFocalPoint", "CameraViewUp", "CameraViewAngle",
          "CameraParallelProjection")


def _value(v):
    """A view property as JSON: a list of floats, or a number."""
    try:
        return [float(x) for x in v]
    except TypeError:
        return float(v)


def main(state, png, time, width, height):
    from paraview import simple as pv

    with open(state) as fh:
        code = compile(fh.read(), state, "exec")
    ns = {"__file__": state, "__name__": "__slitflow_state__"}
    exec(code, ns)
    scene = ns["SCENE"]
    view = scene["view"]
    view.ViewSize = [width, height]
    pv.GetAnimationScene().AnimationTime = time
    view.ViewTime = time
    pv.Render(view)
    pv.SaveScreenshot(png, view, ImageResolution=[width, height], TransparentBackground=0)
    out = {
        "time": view.ViewTime,
        "times": scene["times"],
        "size": [width, height],
        "camera": {name: _value(getattr(view, name)) for name in CAMERA},
    }
    print("RESULT " + json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]))
