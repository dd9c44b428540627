"""ParaView series of the per-triangle barrier load (``output.barrier_pressure``).

``post/barrier_<step>.vtk`` of ``dump mesh/vtk`` are legacy VTK, which a ``.pvd`` cannot point
at and which carry no time, so they are written again as ``.vtp`` pieces of
``<out>/barrier_load.pvd``, in seconds like the particles' series (:mod:`slitflow.io.vtk.pvd`).
Cell data per triangle: ``traction`` (the grains' force on it over its area [Pa], 3
components, the sign of ``f_barrier``), ``pressure`` (its barrier-normal, x, component [Pa]),
``area`` [m^2] and ``triangle`` (its index in ``meshes/barrier.stl``).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from slitflow.atomic import move_staged
from slitflow.io.barrier_load import load_paths, read_mesh_load
from slitflow.io.vtk.pvd import _pvd, _xml_polydata

__all__ = ["write_load_pvd"]

NAME = "barrier_load"


def write_load_pvd(case_dir: str | os.PathLike, out: str | os.PathLike, pattern: str,
                   timestep: float) -> Path | None:
    """Write ``<out>/barrier_load.pvd`` from a case's ``dump mesh/vtk`` files.

    Parameters
    ----------
    case_dir : path
        The case folder.
    out : path
        The ParaView folder.
    pattern : str
        The files, relative to the case (``derived.barrier_pressure.mesh``).
    timestep : float
        LIGGGHTS' timestep [s]: a piece's time is its step times this.

    Returns
    -------
    Path or None
        The ``.pvd`` written, ``None`` when the case has no such file.
    """
    files = load_paths(case_dir, pattern)
    if not files:
        return None
    out = Path(out)
    stage = out / f".staging-load-{os.getpid()}"
    shutil.rmtree(stage, ignore_errors=True)
    (stage / NAME).mkdir(parents=True)
    entries = []
    try:
        for step, path in files:
            m = read_mesh_load(path)
            rel = f"{NAME}/{NAME}_{step}.vtp"
            cells = {"traction": m.traction, "pressure": m.traction[:, 0], "area": m.area,
                     "triangle": m.triangle}
            (stage / rel).write_bytes(_xml_polydata(m.points, {}, polys=m.cells,
                                                    cell_data=cells))
            entries.append((step * timestep, 0, rel))
        (stage / f"{NAME}.pvd").write_text(_pvd(entries))
        (out / NAME).mkdir(parents=True, exist_ok=True)
        move_staged(stage, out, [rel for _, _, rel in entries] + [f"{NAME}.pvd"])
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return out / f"{NAME}.pvd"
