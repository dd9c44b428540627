"""The barrier-load output of a case (``output.barrier_pressure``): what the deck dumps.

Why two files per output step: LIGGGHTS 3.8 keeps the force of every grain contact on each
triangle of a ``fix mesh/surface/stress`` mesh and writes it per triangle with ``dump mesh/vtk
... stresscomponents`` (the triangle's summed force over its area, ``f_i / A_i`` [Pa], signed,
the force of the grains on the mesh, the same sum that makes ``f_barrier``), but a slit panel
is two triangles over the barrier's full height, so the triangles cannot say where on the
face the load acts. ``compute wall/gran/local`` gives every grain-barrier contact with its
contact point and force, which can be binned on any grid of the face; it is the only mesh wall
with ``fix wall/gran`` (the plane walls are primitive walls, which that compute skips), so its
rows are the barrier's contacts. Both are instantaneous: the state at the dumped step.

:func:`pressure_section` is the deck's context and the record in ``case.json``
(``derived.barrier_pressure``): file names, the dump interval in steps and the column order.
"""

from __future__ import annotations

from slitflow.folders.case import CASE_FILES
from slitflow.prepare.contacts import WALL_COLUMNS

__all__ = ["MESH_ARRAYS", "interval_steps", "pressure_section"]

#: The per-triangle arrays of ``dump mesh/vtk``: triangle id, area [m^2], force per area
#: (fx, fy, fz over the area, the grains' force on the mesh) [Pa] and the mean normal and
#: shear stress magnitudes [Pa].
MESH_ARRAYS = ("id", "area", "stresscomponents", "stress")


def interval_steps(interval: float, dump_steps: int, series_interval: float,
                   series_steps: int, to_steps) -> int:
    """Steps between two barrier-load dumps: the particle dump's when ``interval`` is 0; a
    whole multiple of the series' steps when ``interval`` is a whole multiple of the series
    interval (so that a dump falls on every k-th series row, among them the row of F_max);
    else ``to_steps(interval)``, the rounding every other interval of the deck gets."""
    if interval <= 0.0:
        return int(dump_steps)
    k = interval / series_interval
    if round(k) >= 1 and abs(k - round(k)) < 1e-9 * max(1.0, k):
        return int(round(k)) * int(series_steps)
    return int(to_steps(interval))


def pressure_section(enabled: bool, interval_steps: int) -> dict | None:
    """The barrier-load output's deck context and ``case.json`` record; ``None`` when it is
    off (then the deck has not one line more).

    Parameters
    ----------
    enabled : bool
        ``output.barrier_pressure``.
    interval_steps : int
        Steps between two dumps (``output.barrier_pressure_interval``, or the particle dump's).

    Returns
    -------
    dict or None
        ``contacts`` and ``mesh`` (file patterns), ``steps``, ``contact_columns``,
        ``mesh_arrays``.
    """
    if not enabled:
        return None
    return {
        "contacts": CASE_FILES["barrier_contacts"],
        "mesh": CASE_FILES["barrier_mesh"],
        "steps": int(interval_steps),
        "contact_columns": list(WALL_COLUMNS),
        "mesh_arrays": list(MESH_ARRAYS),
    }
