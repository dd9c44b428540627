"""The :class:`Frame`: one snapshot of a dump, whatever file format it came from.

Every reader of :mod:`slitflow.io` (text dumps, gzip, LIGGGHTS' legacy VTK and STL files) yields
this one type, so the HDF5 and ParaView writers and the metrics never need to know the source.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Frame", "INT_COLUMNS"]

#: Columns that LIGGGHTS writes as integers; they are returned as ``int64``.
INT_COLUMNS = frozenset({"id", "type", "mol", "proc", "procp1", "ix", "iy", "iz"})


@dataclass(frozen=True, slots=True)
class Frame:
    """One dump frame.

    Attributes
    ----------
    timestep:
        LIGGGHTS step number (``ITEM: TIMESTEP``; for VTK/STL files the number in the name).
    natoms:
        Number of rows in the frame (atoms; for a mesh frame, its cells). May be 0.
    box:
        ``(3, 2)`` array of ``lo, hi`` per axis (NaN if the frame has no box).
    columns:
        Column name -> 1-D numpy array of length ``natoms``; ``float64`` except the names in
        :data:`INT_COLUMNS` (``int64``). Order is the order in the file. Positions are always
        ``x y z`` when the file has any form of them (scaled or unwrapped coordinates are
        converted with the frame's box; the original columns are kept too).
    boundary:
        The boundary flags of ``ITEM: BOX BOUNDS`` (e.g. ``"ff ff ff"``).
    tilt:
        ``(3,)`` array ``xy xz yz`` for triclinic boxes, else ``None``.
    time:
        Value of ``ITEM: TIME`` if the dump has it (LAMMPS ``dump_modify time yes``), else
        ``None``.
    source, line:
        File and 1-based line of the frame's ``ITEM: TIMESTEP`` (for messages).
    mesh_points, mesh_cells:
        Only for mesh dumps (``mesh/stl``, ``mesh/vtk``, ``mesh/gran/VTK``): the ``(P, 3)``
        vertices and the ``(natoms, k)`` vertex indices of each cell; the columns are then
        per cell (``x y z`` is the cell centroid).

    Examples
    --------
    >>> from slitflow.io import read_frames
    >>> fr = read_frames("tests/data/liggghts_case/post/particles_1000.dump")[0]
    >>> fr.timestep, fr.natoms, fr.box.shape, fr["vx"].dtype, "radius" in fr
    (1000, 108, (3, 2), dtype('float64'), True)
    """

    timestep: int
    natoms: int
    box: np.ndarray
    columns: dict[str, np.ndarray]
    boundary: str = ""
    tilt: np.ndarray | None = None
    time: float | None = None
    source: str = ""
    line: int = 0
    mesh_points: np.ndarray | None = None
    mesh_cells: np.ndarray | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    @property
    def names(self) -> list[str]:
        """Column names in file order."""
        return list(self.columns)

    @property
    def is_mesh(self) -> bool:
        """True for a mesh frame (rows are cells, not atoms)."""
        return self.mesh_cells is not None

    def stack(self, *names: str) -> np.ndarray:
        """``(natoms, k)`` float array of the named columns, e.g. ``stack("x", "y", "z")``."""
        return np.column_stack([np.asarray(self.columns[n], dtype=float) for n in names]).reshape(
            self.natoms, len(names)
        )
