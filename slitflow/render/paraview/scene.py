"""The scene of a case in ParaView: the body of the state ``slitflow paraview`` writes.

This file runs inside ParaView (``paraview --script=case_state.py``, File > Load State, or
``pvpython``), so it may only use ParaView's Python and the standard library. slitflow copies it
into ``<case>/paraview/case_state.py`` after a ``SETTINGS`` dictionary computed from the case
(:mod:`slitflow.render.paraview.state`); the state then calls :func:`build`. Keeping the scene
in one static file means the state is plain, readable ParaView code and the case values are
data: the camera as ParaView's view properties (:meth:`slitflow.render.camera.Camera.to_paraview`)
and the colours of :mod:`slitflow.render.palette`.

What the scene shows (``docs/paraview.md``, "One command"):

* ``case.pvd`` opened relative to the state's own folder (the folder can be moved);
* block 0, the grains, as spheres: a Glyph filter with a Sphere of radius 0.5 scaled by the
  ``radius`` array with factor 2, every point glyphed (ParaView's default samples a subset);
* coloured by ``speed`` on a fixed range ``0 .. SETTINGS["speed_max"]`` (the largest speed of
  the case, so colours mean the same at every time), with a colour bar titled in m/s;
* block 1, the barrier, as a translucent grey surface (``SETTINGS["barrier_colour"]``), and
  the channel's edges as an outline;
* with ``SETTINGS["barrier_load"]`` (a case run with ``output.barrier_pressure``), the
  barrier's triangles of ``barrier_load.pvd`` coloured by their barrier-normal ``pressure``
  [Pa] (cell data) on a fixed range ``0 .. SETTINGS["pressure_max"]``, with a second colour
  bar;
* the animation time in seconds in the upper left corner;
* the camera of ``SETTINGS["camera"]`` (computed from the channel's geometry).
"""

import os


def _block(pv, reader, index, name):
    """Block ``index`` of the ``.pvd`` reader (ParaView names unnamed blocks ``Block<i>``)."""
    return pv.ExtractBlock(registrationName=name, Input=reader,
                           Selectors=[f"/Root/Block{index}"])


def _grains(pv, view, reader, s):
    flow = _block(pv, reader, 0, "flow (block 0)")
    glyph = pv.Glyph(registrationName="grains as spheres", Input=flow, GlyphType="Sphere")
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.ScaleArray = ["POINTS", "radius"]
    glyph.ScaleFactor = 2.0  # the sphere source has radius 0.5
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.Radius = 0.5
    glyph.GlyphType.ThetaResolution = s["sphere_resolution"][0]
    glyph.GlyphType.PhiResolution = s["sphere_resolution"][1]
    shown = pv.Show(glyph, view)
    shown.Representation = "Surface"
    pv.ColorBy(shown, ("POINTS", "speed"))
    lut = pv.GetColorTransferFunction("speed")
    lut.ApplyPreset(s["colormap"], True)
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(0.0, s["speed_max"])
    pv.GetOpacityTransferFunction("speed").RescaleTransferFunction(0.0, s["speed_max"])
    shown.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "speed [m/s]"
    bar.ComponentTitle = ""
    bar.TitleColor = s["line_colour"]
    bar.LabelColor = s["line_colour"]
    bar.WindowLocation = "Any Location"
    bar.Orientation = "Vertical"
    bar.Position = s["colorbar_position"]
    bar.ScalarBarLength = 0.6
    bar.HorizontalTitle = 1
    bar.RangeLabelFormat = "%-#.3g"
    return glyph


def _barrier(pv, view, reader, s):
    barrier = _block(pv, reader, 1, "barrier (block 1)")
    shown = pv.Show(barrier, view)
    shown.Representation = "Surface"
    shown.ColorArrayName = ["POINTS", ""]
    shown.AmbientColor = s["barrier_colour"]
    shown.DiffuseColor = s["barrier_colour"]
    shown.Opacity = s["barrier_opacity"]
    return barrier


def _barrier_load(pv, view, here, s):
    load = pv.PVDReader(registrationName="barrier_load.pvd",
                        FileName=os.path.join(here, s["barrier_load"]))
    shown = pv.Show(load, view)
    shown.Representation = "Surface"
    pv.ColorBy(shown, ("CELLS", "pressure"))
    lut = pv.GetColorTransferFunction("pressure")
    lut.ApplyPreset("Inferno (matplotlib)", True)
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(0.0, s["pressure_max"])
    shown.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "barrier pressure [Pa]"
    bar.ComponentTitle = ""
    bar.TitleColor = s["line_colour"]
    bar.LabelColor = s["line_colour"]
    bar.WindowLocation = "Any Location"
    bar.Orientation = "Vertical"
    bar.Position = [s["colorbar_position"][0] - 0.12, s["colorbar_position"][1]]
    bar.ScalarBarLength = 0.6
    bar.RangeLabelFormat = "%-#.3g"
    return load


def _channel(pv, view, s):
    lo, hi = s["channel"]
    box = pv.Box(registrationName="channel")
    box.XLength, box.YLength, box.ZLength = [hi[i] - lo[i] for i in range(3)]
    box.Center = [(hi[i] + lo[i]) / 2 for i in range(3)]
    shown = pv.Show(box, view)
    shown.Representation = "Outline"
    shown.AmbientColor = s["line_colour"]
    shown.DiffuseColor = s["line_colour"]
    return box


def _time(pv, view, s):
    clock = pv.AnnotateTime(registrationName="time [s]")
    clock.Format = "t = {time:.3f} s"
    shown = pv.Show(clock, view)
    shown.WindowLocation = "Upper Left Corner"
    shown.FontSize = 22
    shown.Color = s["line_colour"]
    return clock


def set_camera(view, camera):
    """Put the camera of ``SETTINGS["camera"]`` on ``view``: ParaView's own view properties
    (``CameraPosition``, ``CameraFocalPoint``, ``CameraViewUp``, ``CameraViewAngle``,
    ``CameraParallelProjection``), set one by one."""
    for name, value in camera.items():
        setattr(view, name, value)


def build(settings, here):
    """Build the scene in the active render view; returns the view, reader and times."""
    from paraview import simple as pv

    reader = pv.PVDReader(registrationName="case.pvd",
                          FileName=os.path.join(here, settings["pvd"]))
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    view = pv.GetActiveViewOrCreate("RenderView")
    view.OrientationAxesVisibility = 0
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = settings["background"]
    _grains(pv, view, reader, settings)
    _barrier(pv, view, reader, settings)
    if settings.get("barrier_load"):
        _barrier_load(pv, view, here, settings)
    _channel(pv, view, settings)
    _time(pv, view, settings)
    pv.Hide(reader, view)
    anim = pv.GetAnimationScene()
    anim.UpdateAnimationUsingDataTimeSteps()
    if times:
        anim.AnimationTime = times[-1]
    pv.Render(view)  # paraview.simple resets the camera at a view's first render: after it
    set_camera(view, settings["camera"])
    pv.Render(view)
    return {"view": view, "reader": reader, "times": times}
