"""The contact output of a case (``output.contacts``): what the deck dumps, and how to read it.

Why three files per frame: LIGGGHTS 3.8 reports grain-grain contacts with ``compute
pair/gran/local`` and grain-mesh contacts (the barrier) with ``compute wall/gran/local``, but
the latter skips primitive walls (it warns "output will only happen for mesh wall - particle
pairs"); the force of a plane wall on each grain is kept instead by the wall's own
``store_force yes`` as a per-atom vector, dumped with ``dump custom``. A plane touches a sphere
at the foot of the perpendicular from its centre, so that vector and the plane give the contact
point exactly. None of this changes a trajectory: a run with the contact output writes the same
particle dumps and series, bit for bit (``tests/test_fields_liggghts.py``).

:func:`contact_section` is the deck's context and the record in ``case.json``
(``derived.contacts``): the file names, the column order of each compute (fixed by LIGGGHTS,
whatever order the keywords are given in) and the plane of each wall fix.
"""

from __future__ import annotations

from slitflow.folders.case import CASE_FILES

__all__ = ["PAIR_COLUMNS", "WALL_COLUMNS", "contact_section"]

#: ``compute pair/gran/local pos id force``: both centres, both ids and the periodic flag, the
#: force on the first grain from the second [N].
PAIR_COLUMNS = ("x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic", "fx", "fy", "fz")
#: ``compute wall/gran/local pos id force``: the contact point on the mesh, the grain's centre,
#: the mesh and triangle index and the grain's id, the force on the grain [N].
WALL_COLUMNS = ("cx", "cy", "cz", "x", "y", "z", "mesh", "triangle", "id", "fx", "fy", "fz")


def _planes(length: float, width: float, height: float, lid: bool) -> dict[str, list]:
    """Each plane wall fix of ``templates/partials/walls.j2``: its axis and position [m]."""
    planes = {"wall_floor": ["z", 0.0], "wall_side0": ["y", 0.0], "wall_side1": ["y", width],
              "wall_back": ["x", 0.0], "wall_end": ["x", length]}
    if lid:
        planes["wall_lid"] = ["z", height]
    return planes


def contact_section(enabled: bool, length: float, width: float, height: float,
                    lid: bool, barrier: bool = True) -> dict | None:
    """The contact output's deck context and ``case.json`` record; ``None`` when it is off
    (then the deck has not one line more). Without a barrier (a free-field companion) there
    is no mesh wall for ``compute wall/gran/local``, which LIGGGHTS then refuses: ``walls`` is
    ``None`` and the deck dumps the pairs and the plane walls only."""
    if not enabled:
        return None
    planes = _planes(length, width, height, lid)
    return {
        "pairs": CASE_FILES["contacts"],
        "walls": CASE_FILES["wall_contacts"] if barrier else None,
        "wall_forces": CASE_FILES["wall_forces"],
        "pair_columns": list(PAIR_COLUMNS),
        "wall_columns": list(WALL_COLUMNS),
        "planes": planes,
        "wall_force_columns": [f"f_force_{w}[{k}]" for w in planes for k in (1, 2, 3)],
    }
