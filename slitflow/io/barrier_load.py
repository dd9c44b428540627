"""The load on the barrier as LIGGGHTS writes it with ``output.barrier_pressure``.

Two files per output step, both read with slitflow's dump readers (``dump local`` text and
legacy VTK, :mod:`slitflow.io.dump`, :mod:`slitflow.io.vtk.legacy`), so this module only gives
their columns a meaning:

* ``post/barrier_contacts_<step>.dump`` (``compute wall/gran/local pos id force``): one row per
  grain on the barrier mesh; the columns are in the order of
  :data:`slitflow.prepare.contacts.WALL_COLUMNS` (contact point, grain centre, mesh, triangle,
  grain id, force on the grain [N]). :class:`BarrierContacts` turns the force round: the force
  *on the barrier*, the sign of ``f_barrier``.
* ``post/barrier_<step>.vtk`` (``dump mesh/vtk ... id area stresscomponents stress``): per
  triangle its index (``meshid``), area [m^2], the grains' force on it over its area
  (``stress[1..3]`` [Pa], signed; times the area it sums to ``f_barrier``) and the magnitudes
  of its mean normal and shear stress (``normal_stress_average``, ``shear_stress_average``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slitflow.io.dump import read_frames, resolve_dump_paths
from slitflow.io.dump.paths import step_from_name
from slitflow.io.errors import DumpFormatError

__all__ = ["BarrierContacts", "MeshLoad", "load_paths", "read_barrier_contacts",
           "read_mesh_load"]

#: ``compute wall/gran/local pos id force``, as :data:`slitflow.prepare.contacts.WALL_COLUMNS`.
CONTACT_COLUMNS = ("cx", "cy", "cz", "x", "y", "z", "mesh", "triangle", "id", "fx", "fy", "fz")
#: The arrays a ``dump mesh/vtk ... id area stresscomponents stress`` file holds per triangle.
MESH_COLUMNS = ("meshid", "area", "stress[1]", "stress[2]", "stress[3]")


@dataclass(frozen=True)
class BarrierContacts:
    """The grains touching the barrier at one step.

    Attributes
    ----------
    step : int
        LIGGGHTS step.
    point : ndarray
        ``(n, 3)`` contact points on the mesh [m].
    centre : ndarray
        ``(n, 3)`` centres of the grains [m].
    triangle : ndarray
        ``(n,)`` index of the barrier triangle touched.
    force : ndarray
        ``(n, 3)`` force of each grain on the barrier [N] (minus the compute's force on the
        grain), the sign of ``f_barrier``.
    """

    step: int
    point: np.ndarray
    centre: np.ndarray
    triangle: np.ndarray
    force: np.ndarray

    def __len__(self) -> int:
        return len(self.force)

    @property
    def total(self) -> np.ndarray:
        """The summed force on the barrier [N]."""
        return self.force.sum(axis=0)


@dataclass(frozen=True)
class MeshLoad:
    """The per-triangle load of the barrier mesh at one step.

    Attributes
    ----------
    step : int
        LIGGGHTS step.
    points, cells : ndarray
        Mesh vertices ``(P, 3)`` [m] and the vertex indices of each triangle ``(n, 3)``.
    triangle : ndarray
        ``(n,)`` triangle index (the ``triangle`` of :class:`BarrierContacts`).
    area : ndarray
        ``(n,)`` triangle areas [m^2].
    traction : ndarray
        ``(n, 3)`` the grains' force on each triangle over its area [Pa].
    """

    step: int
    points: np.ndarray
    cells: np.ndarray
    triangle: np.ndarray
    area: np.ndarray
    traction: np.ndarray

    @property
    def total(self) -> np.ndarray:
        """Sum of traction times area: the force on the mesh [N]."""
        return (self.traction * self.area[:, None]).sum(axis=0)


def _one_frame(path: Path):
    frames = read_frames(path)
    if len(frames) != 1:
        raise DumpFormatError(path, None, f"{len(frames)} frames, expected 1")
    return frames[0]


def read_barrier_contacts(path: str | os.PathLike) -> BarrierContacts:
    """One ``post/barrier_contacts_<step>.dump``.

    Parameters
    ----------
    path : path
        The file.

    Returns
    -------
    BarrierContacts
        Its rows, the force turned into the force on the barrier.

    Raises
    ------
    DumpFormatError
        Not one frame of the 12 columns of ``compute wall/gran/local pos id force``.
    """
    path = Path(path)
    fr = _one_frame(path)
    n = len(CONTACT_COLUMNS)
    if fr.natoms and len(fr.names) != n:
        raise DumpFormatError(path, None, f"{len(fr.names)} columns, expected {n} "
                              f"({' '.join(CONTACT_COLUMNS)})")
    t = fr.stack(*fr.names) if fr.natoms else np.zeros((0, n))
    return BarrierContacts(step=fr.timestep, point=t[:, 0:3].copy(), centre=t[:, 3:6].copy(),
                           triangle=t[:, 7].astype(np.int64), force=-t[:, 9:12])


def read_mesh_load(path: str | os.PathLike) -> MeshLoad:
    """One ``post/barrier_<step>.vtk`` of ``dump mesh/vtk``.

    Parameters
    ----------
    path : path
        The file.

    Returns
    -------
    MeshLoad
        The mesh with its per-triangle area and force per area.

    Raises
    ------
    DumpFormatError
        Not a mesh, or without the arrays of :data:`MESH_COLUMNS`.
    """
    path = Path(path)
    fr = _one_frame(path)
    if fr.mesh_cells is None:
        raise DumpFormatError(path, None, "not a mesh (dump mesh/vtk) file")
    lacking = [c for c in MESH_COLUMNS if c not in fr]
    if lacking:
        raise DumpFormatError(path, None, f"no array {' '.join(lacking)} (the deck's dump "
                              "mesh/vtk must write id area stresscomponents)")
    return MeshLoad(step=fr.timestep, points=fr.mesh_points, cells=fr.mesh_cells,
                    triangle=np.asarray(fr["meshid"], np.int64), area=np.asarray(fr["area"]),
                    traction=fr.stack("stress[1]", "stress[2]", "stress[3]"))


def load_paths(case_dir: str | os.PathLike, pattern: str) -> list[tuple[int, Path]]:
    """``(step, path)`` of every file of a case's barrier-load output named like ``pattern``
    (``derived.barrier_pressure.contacts`` or ``.mesh``), in step order; [] when none."""
    try:
        paths = resolve_dump_paths(str(Path(case_dir) / pattern))
    except FileNotFoundError:
        return []
    steps: dict[int, Path] = {step_from_name(p): p for p in paths}
    return sorted(steps.items())
