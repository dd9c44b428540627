"""The barrier-load table of a case (``output.barrier_pressure``) in its archive case file.

A run folder's load output is one contacts dump and one mesh VTK per load frame: 160-1700
files, 20-120 MB for a design-flow case. What the metrics and the report read of them is the
:class:`~slitflow.metrics.load_frames.LoadTable`: one row per frame (force, mesh force,
resultant and loaded height) and two whole pressure maps (at F_max and at rest). The archive
keeps exactly that, under ``/load``, so that ``slitflow report ARCHIVE`` gives the same
load-distribution columns and figures as the run folder::

    /load            attrs: bed, flags; datasets step, time, force, mesh_force, h_F, h
    /load/grid       datasets y, z (cell edges [m]), solid (bool); attr openings
    /load/peak       attrs: the LoadSnapshot's scalars; dataset pmap [Pa]
    /load/rest       the same for the last frame

The face grid is stored rather than rebuilt from case.json, so that a later change of the
grid's construction cannot change an archived case's numbers.
"""

from __future__ import annotations

import json

import h5py
import numpy as np

from slitflow.metrics.load_distribution import FaceGrid, LoadSnapshot
from slitflow.metrics.load_frames import LoadTable

__all__ = ["get_load", "put_load"]

GROUP = "load"
#: The per-frame columns of a LoadTable.
ROWS = ("step", "time", "force", "mesh_force", "h_F", "h")
#: The scalar fields of a LoadSnapshot (its pressure map is a dataset).
SCALARS = ("step", "time", "force", "h_F", "h", "misfit_triangular", "misfit_uniform",
           "edge_factor")


def put_load(h5: h5py.File, table: LoadTable | None, put) -> None:
    """Write ``table`` under ``/load`` of the open case file ``h5`` (nothing for None).

    Parameters
    ----------
    h5 : h5py.File
        The case file being written.
    table : LoadTable or None
        The case's barrier-load table.
    put : callable
        ``put(group, name, values, exact=False)``: the case file's dataset writer, so the
        columns follow the file's precision rule.
    """
    if table is None:
        return
    g = h5.create_group(GROUP)
    g.attrs["bed"] = float(table.bed)
    g.attrs["flags"] = json.dumps(list(table.flags))
    for k in ROWS:
        put(g, k, np.asarray(getattr(table, k)), exact=k in ("step", "time"))
    grid = g.create_group("grid")
    put(grid, "y", table.grid.y, exact=True)
    put(grid, "z", table.grid.z, exact=True)
    put(grid, "solid", np.asarray(table.grid.solid, bool))
    grid.attrs["openings"] = json.dumps([list(map(float, o)) for o in table.grid.openings])
    for when in ("peak", "rest"):
        s = getattr(table, when)
        if s is None:
            continue
        sg = g.create_group(when)
        for k in SCALARS:
            sg.attrs[k] = getattr(s, k)
        put(sg, "pmap", np.asarray(s.pmap, float))


def _snapshot(g: h5py.Group, get) -> LoadSnapshot:
    a = {k: g.attrs[k] for k in SCALARS}
    pmap = np.asarray(get(g["pmap"]), float)
    return LoadSnapshot(step=int(a["step"]), time=float(a["time"]), force=float(a["force"]),
                        h_F=float(a["h_F"]), h=float(a["h"]),
                        misfit_triangular=float(a["misfit_triangular"]),
                        misfit_uniform=float(a["misfit_uniform"]),
                        edge_factor=float(a["edge_factor"]), pmap=pmap)


def get_load(h5: h5py.File, get) -> LoadTable | None:
    """The case file's barrier-load table, None when it has none.

    Parameters
    ----------
    h5 : h5py.File
        The open case file.
    get : callable
        The case file's dataset reader (undoes its coding).

    Returns
    -------
    LoadTable or None

    Raises
    ------
    KeyError, ValueError, TypeError
        A damaged group; the caller turns it into a flag of the case.
    """
    if GROUP not in h5:
        return None
    g = h5[GROUP]
    rows = {k: np.asarray(get(g[k])) for k in ROWS}
    n = len(rows["step"])
    if any(len(v) != n for v in rows.values()):
        raise ValueError("load columns of different lengths")
    gg = g["grid"]
    y, z = np.asarray(get(gg["y"]), float), np.asarray(get(gg["z"]), float)
    solid = np.asarray(get(gg["solid"])).astype(bool)
    if solid.shape != (len(y) - 1, len(z) - 1):
        raise ValueError(f"load grid: solid is {solid.shape}, edges give "
                         f"{(len(y) - 1, len(z) - 1)}")
    openings = tuple(tuple(o) for o in json.loads(gg.attrs["openings"]))
    table = LoadTable(step=rows["step"].astype(np.int64), time=rows["time"].astype(float),
                      force=rows["force"].astype(float),
                      mesh_force=rows["mesh_force"].astype(float),
                      h_F=rows["h_F"].astype(float), h=rows["h"].astype(float),
                      grid=FaceGrid(y, z, solid, openings), bed=float(g.attrs["bed"]),
                      flags=list(json.loads(g.attrs.get("flags", "[]"))))
    for when in ("peak", "rest"):
        if when in g:
            snap = _snapshot(g[when], get)
            if snap.pmap.shape != solid.shape:
                raise ValueError(f"load {when}: pressure map {snap.pmap.shape}, grid "
                                 f"{solid.shape}")
            setattr(table, when, snap)
    return table
