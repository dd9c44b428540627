"""One frame of a case -> one picture: the scene, the grains coloured by speed (or, in a
deposit, by height or size class), a colour bar, the time, drawn off-screen by VTK (through
pyvista) with a study's camera.

A :class:`Painter` holds one off-screen window for many pictures: a report of fifty cases opens
one GL context, not fifty, and between pictures only the grains (and, between cases, the barrier)
are replaced. A grain is a sphere impostor (VTK's point-Gaussian mapper: one camera-facing
square per grain of half-width its radius, in world units, cut to a disc and shaded as a
sphere) rather than a tessellated sphere: a software renderer (Mesa llvmpipe) then draws 7640
grains in a small fraction of the time, at the same size on screen.

Pictures are written as palette PNGs (256 colours, no dithering): a rendered scene of shaded
spheres loses nothing visible and the file stays well under 150 kB at 800 x 450, small enough
for a committed report.
"""

from __future__ import annotations

import copy
import io
from pathlib import Path

import numpy as np

from slitflow.atomic import atomic_write_bytes
from slitflow.render import gl
from slitflow.render.camera import SLIT_DEPTH_D, StudyCameras
from slitflow.render.palette import (
    BACKGROUND,
    BARRIER_COLOUR,
    BARRIER_OPACITY,
    CLASS_COLORMAP,
    COLORMAP,
    HEIGHT_COLORMAP,
)
from slitflow.render.scene import (
    CaseScene,
    barrier_polydata,
    bed_mesh,
    far_wall_mesh,
    grain_classes,
    grain_points,
    grains_cloud,
    outline_mesh,
)

__all__ = ["COLOURINGS", "VIEWS", "WINDOW", "Painter", "png_bytes", "write_png"]

#: Picture size in pixels (width, height).
WINDOW = (800, 450)
#: The views of a case: name -> what the caption says.
VIEWS = {"oblique": "oblique view from upstream",
         "slit": "through the slit from downstream (the grains within 4 D upstream of the "
                 "barrier and in the slit)"}
#: What the grains are coloured by: the point array, the colour bar's title, its colour map
#: (:mod:`slitflow.render.palette`). Speed shows a moving flow; a deposit at rest is one colour
#: in speed, so it is coloured by what differs there: the height of each grain (one grain size)
#: or its size class (a grain-size distribution).
COLOURINGS = {"speed": ("speed", "speed [m/s]", COLORMAP),
              "height": ("height", "height z [m]", HEIGHT_COLORMAP),
              "class": ("class", "size class (1 = finest)", CLASS_COLORMAP)}
#: Fragment code of a grain's splat: the disc of the square, darkened towards its rim (a sphere
#: lit from the camera); outside the disc nothing is drawn.
SPHERE_SPLAT = """//VTK::Color::Impl
  float dist2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);
  if (dist2 > 1.0) { discard; }
  float shade = 0.45 + 0.55 * sqrt(1.0 - dist2);
  ambientColor *= shade;
  diffuseColor *= shade;
"""


def png_bytes(img: np.ndarray, colours: int = 256) -> bytes:
    """``img`` (h, w, 3 uint8) as a palette PNG."""
    from PIL import Image

    im = Image.fromarray(np.ascontiguousarray(img[..., :3], np.uint8), "RGB")
    pal = im.quantize(colors=colours, method=Image.Quantize.FASTOCTREE,
                      dither=Image.Dither.NONE)
    buf = io.BytesIO()
    pal.save(buf, format="PNG", compress_level=6)  # 9: 3x the time for 5 % less
    return buf.getvalue()


def write_png(path: Path, img: np.ndarray) -> Path:
    """Write ``img`` atomically as a palette PNG."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, png_bytes(img))
    return path


class Painter:
    """An off-screen window drawing the cases of one study with its cameras and speed scale.

    :class:`~slitflow.render.gl.RenderUnavailable` when there is no GL context (asked in a
    child process first, so a broken GL layer cannot take this process down).
    """

    def __init__(self, cameras: StudyCameras, size: tuple[int, int] = WINDOW):
        gl.require()
        import pyvista as pv

        self.cameras = cameras
        self.size = size
        theme = copy.deepcopy(pv.global_theme)
        # no multisampling: the impostors shade their own rims, and 8x MSAA (pyvista's
        # default) more than doubles the rasterizing of a picture on a software GL
        theme.multi_samples = 0
        theme.anti_aliasing = None
        self.plotter = pv.Plotter(off_screen=True, window_size=list(size), theme=theme)
        self.plotter.set_background(BACKGROUND)
        self._scene: CaseScene | None = None
        self._case_actors: list = []
        self._barrier = None
        self._grains = self._grain_actor()
        self._label = self.plotter.add_text("", position=(10, size[1] - 28), font_size=11,
                                            color="black")

    def _grain_actor(self):
        """The grains' actor: sphere impostors of the radius array, coloured by speed, and
        the colour bar of the same lookup table."""
        import pyvista as pv
        from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
        from vtkmodules.vtkRenderingCore import vtkActor
        from vtkmodules.vtkRenderingOpenGL2 import vtkOpenGLPointGaussianMapper

        self._luts = {name: pv.LookupTable(cmap=cmap)
                      for name, (_, _, cmap) in COLOURINGS.items()}
        m = vtkOpenGLPointGaussianMapper()
        m.SetInputData(grains_cloud(np.zeros((0, 3)), [], []))
        m.SetScaleArray("radius")
        m.SetScaleFactor(1.0)
        m.SetSplatShaderCode(SPHERE_SPLAT)
        m.EmissiveOff()
        m.SetScalarModeToUsePointFieldData()
        m.SetColorModeToMapScalars()
        m.ScalarVisibilityOn()
        actor = vtkActor()
        actor.SetMapper(m)
        self.plotter.renderer.AddActor(actor)
        bar = vtkScalarBarActor()
        self._bar = bar
        bar.SetNumberOfLabels(5)
        bar.SetLabelFormat("%.3g")
        bar.SetPosition(0.89, 0.08)
        bar.SetWidth(0.09)
        bar.SetHeight(0.8)
        for tp in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
            tp.SetColor(0, 0, 0)
            tp.ShadowOff()
            tp.ItalicOff()
            tp.BoldOff()
        bar.UnconstrainedFontSizeOn()
        bar.GetTitleTextProperty().SetFontSize(14)
        bar.GetLabelTextProperty().SetFontSize(12)
        self.plotter.renderer.AddViewProp(bar)
        self._grains = actor
        self.colour_by("speed")
        return actor

    def colour_by(self, colouring: str, scene: CaseScene | None = None) -> None:
        """Colour the grains by ``colouring`` (a key of :data:`COLOURINGS`) on the study's
        scale: speed from 0 to the cameras' speed scale, height from the bed to the top of
        the domain, the size classes 1..K of the scene."""
        if colouring not in COLOURINGS:
            raise ValueError(f"unknown colouring {colouring!r}")
        array, title, _ = COLOURINGS[colouring]
        n = max(1, scene.n_types if scene is not None else 1)
        lo, hi = {"speed": (0.0, self.cameras.speed_max),
                  "height": (0.0, scene.height if scene is not None else 1.0),
                  "class": (0.5, n + 0.5)}[colouring]
        lut = self._luts[colouring]
        if colouring == "class":
            lut.n_values = n
        lut.scalar_range = (lo, hi)
        m = self._grains.GetMapper()
        m.SetLookupTable(lut)
        m.SetScalarRange(lo, hi)
        m.SelectColorArray(array)
        self._bar.SetLookupTable(lut)
        self._bar.SetTitle(title)
        self._bar.SetNumberOfLabels(n if colouring == "class" else 5)
        self._bar.SetLabelFormat("%.0f" if colouring == "class" else "%.3g")
        self.colouring = colouring
        self.colour_range = (lo, hi)

    # ------------------------------------------------------------------ case and frame

    def _set_case(self, scene: CaseScene) -> None:
        if self._scene is scene:
            return
        p = self.plotter
        for a in self._case_actors:
            p.remove_actor(a, render=False)
        self._case_actors = [
            p.add_mesh(bed_mesh(scene), color=(0.82, 0.80, 0.76), lighting=True,
                       render=False, reset_camera=False),
            p.add_mesh(far_wall_mesh(scene), color=(0.93, 0.93, 0.93), opacity=0.5,
                       render=False, reset_camera=False),
            p.add_mesh(outline_mesh(scene), color=(0.45, 0.45, 0.45), line_width=1,
                       render=False, reset_camera=False)]
        self._barrier = None
        mesh = barrier_polydata(scene)
        if mesh is not None:
            self._barrier = p.add_mesh(mesh, color=BARRIER_COLOUR, opacity=0.35,
                                       render=False, reset_camera=False)
            self._case_actors.append(self._barrier)
            # the rims of the openings; a closed (watertight) CAD barrier has none
            rims = mesh.extract_feature_edges(boundary_edges=True, feature_edges=False,
                                              manifold_edges=False, non_manifold_edges=False)
            if rims.n_points:
                self._case_actors.append(p.add_mesh(rims, color=(0.1, 0.15, 0.45),
                                                    line_width=2, render=False,
                                                    reset_camera=False))
        self._scene = scene

    def _set_grains(self, cloud) -> None:
        self._grains.GetMapper().SetInputData(cloud)
        self._grains.SetVisibility(cloud.n_points > 0)

    def _set_view(self, view: str) -> None:
        cam = getattr(self.cameras, view)
        p = self.plotter
        p.camera_position = cam.to_pyvista()
        p.camera.view_angle = cam.view_angle
        if self._barrier is not None:
            self._barrier.prop.opacity = BARRIER_OPACITY[view]
        p.renderer.ResetCameraClippingRange()

    def draw(self, scene: CaseScene, columns: dict, time: float, view: str = "oblique",
             label: str = "", colouring: str = "speed", time_text: str = "",
             bar: bool = True) -> np.ndarray:
        """The picture (h, w, 3 uint8) of one frame's ``columns`` at ``time`` [s], the grains
        coloured by ``colouring`` (:data:`COLOURINGS`); ``time_text`` replaces the label's
        ``t = ...``; without the colour ``bar`` for a tile of a contact sheet, which shows
        one bar for all its tiles."""
        if view not in VIEWS:
            raise ValueError(f"unknown view {view!r}")
        self._set_case(scene)
        span = (-np.inf, np.inf)
        if view == "slit":
            d = 2.0 * float(np.median(columns["radius"])) if len(columns["radius"]) else 0.0
            span = (self.cameras.barrier_x - SLIT_DEPTH_D * d, self.cameras.slit_x_max)
        pos, r, speed = grain_points(columns, scene.n_types, *span)
        classes = grain_classes(columns, scene.n_types, *span)
        self.colour_by(colouring, scene)
        self._bar.SetVisibility(bar)
        self._set_grains(grains_cloud(pos, r, speed, classes))
        self._label.SetInput(f"{label or scene.case_id}   {time_text or f't = {time:.2f} s'}")
        self._set_view(view)
        return self.snapshot()

    def snapshot(self) -> np.ndarray:
        """Render the window and read its pixels back (h, w, 3 uint8, row 0 at the top)."""
        from vtkmodules.util.numpy_support import vtk_to_numpy
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        win = self.plotter.render_window
        win.Render()
        grab = vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.ShouldRerenderOff()
        grab.Update()
        w, h = self.size
        px = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
        return np.ascontiguousarray(px.reshape(h, w, 3)[::-1])

    # ------------------------------------------------------------------ geometry of a view

    def project(self, points: np.ndarray, view: str) -> np.ndarray:
        """Pixel (column, row) in the picture of each world point (n, 3), row 0 at the top:
        VTK's world-to-display transform of the view's camera."""
        self._set_view(view)
        ren = self.plotter.renderer
        h = self.size[1]
        out = []
        for x, y, z in np.asarray(points, float).reshape(-1, 3):
            ren.SetWorldPoint(float(x), float(y), float(z), 1.0)
            ren.WorldToDisplay()
            dx, dy, _ = ren.GetDisplayPoint()
            out.append((dx, h - 1 - dy))
        return np.asarray(out)

    def close(self) -> None:
        self.plotter.close()

    def __enter__(self) -> Painter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
