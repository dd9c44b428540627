"""The colours of every 3-D picture: the report's pictures and the ParaView state.

One table for both renderers (:mod:`slitflow.render.picture` draws with VTK through pyvista,
:mod:`slitflow.render.paraview` writes a state ParaView draws), so that a ParaView screenshot
and a report picture of a case read the same: speed on the same colour map over a white
background, the barrier translucent so the grains behind it show.

Colours are RGB in 0..1. The colour map is named as matplotlib (and so pyvista) names it;
:data:`PARAVIEW_PRESETS` gives the same map under the name of ParaView's preset.
"""

from __future__ import annotations

__all__ = ["BACKGROUND", "BARRIER_COLOUR", "BARRIER_OPACITY", "CLASS_COLORMAP", "COLORMAP",
           "HEIGHT_COLORMAP", "PARAVIEW_BARRIER", "PARAVIEW_LINES", "PARAVIEW_PRESETS",
           "paraview_colormap"]

#: Colour map of the grain speed: perceptually uniform and without grey in it, so a grain never
#: looks like the barrier or the channel's lines.
COLORMAP = "viridis"
#: Colour maps of a deposit at rest (one colour in speed): by each grain's height above the
#: bed (one grain size), by its size class (a grain-size distribution; distinct ends).
HEIGHT_COLORMAP = "cividis"
CLASS_COLORMAP = "plasma"
#: matplotlib's name of a colour map -> ParaView's preset of the same map.
PARAVIEW_PRESETS = {"viridis": "Viridis (matplotlib)"}
BACKGROUND = (1.0, 1.0, 1.0)
#: The barrier in the report's pictures: a blue-grey that no speed colour takes.
BARRIER_COLOUR = (0.35, 0.45, 0.75)
#: Barrier opacity per view: see through it from upstream (the oblique view, also ParaView's);
#: the slit view shows the panels around the slit.
BARRIER_OPACITY = {"oblique": 0.45, "slit": 0.8}
#: The barrier in ParaView: neutral grey, because there a user recolours the grains by any
#: array with any preset, and a grey surface never reads as grains.
PARAVIEW_BARRIER = (0.42, 0.44, 0.50)
#: The channel's outline, the time and the colour bar's text in ParaView.
PARAVIEW_LINES = (0.25, 0.25, 0.25)


def paraview_colormap(name: str = COLORMAP) -> str:
    """ParaView's preset name of the matplotlib colour map ``name``.

    Examples
    --------
    >>> paraview_colormap()
    'Viridis (matplotlib)'
    """
    try:
        return PARAVIEW_PRESETS[name]
    except KeyError:
        raise ValueError(f"no ParaView preset known for colour map {name!r} "
                         f"(known: {', '.join(sorted(PARAVIEW_PRESETS))})") from None
