"""Stage (a) of the load-distribution metrics: a run folder's barrier-load output -> a
:class:`LoadTable`, and stage (b): the table -> the metrics row's columns.

The frames are those of ``output.barrier_pressure`` (``case.json: derived.barrier_pressure``,
:mod:`slitflow.io.barrier_load`). Two are kept whole: *at F_max*, the load frame nearest the
series row of ``F_max^N`` (the same step when the load interval is a whole multiple of the
series interval), and *at rest*, the last. The definitions are in
:mod:`slitflow.metrics.load_distribution`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.folders import Derived
from slitflow.io.barrier_load import load_paths, read_barrier_contacts, read_mesh_load
from slitflow.io.errors import DumpFormatError
from slitflow.metrics.load_distribution import FaceGrid, LoadSnapshot, face_grid, snapshot

__all__ = ["LOAD_COLUMNS", "LoadTable", "barrier_face", "load_columns", "read_load"]

#: The metrics row's load-distribution columns: at F_max (``_peak``) and at rest (``_rest``).
LOAD_COLUMNS = [f"{name}_{when}" for when in ("peak", "rest")
                for name in ("load_t", "load_F", "hF", "h_load", "hF_over_h",
                             "misfit_triangular", "misfit_uniform", "edge_factor")]


@dataclass
class LoadTable:
    """One row per barrier-load frame, and the two frames the metrics use.

    Attributes
    ----------
    step, time : ndarray
        The frames' steps and times [s].
    force : ndarray
        ``F_x`` of the frame's contacts [N].
    mesh_force : ndarray
        ``F_x`` of the per-triangle output (force per area times area) [N]; NaN without it.
    h_F, h : ndarray
        Resultant and loaded height above the bed [m].
    grid : FaceGrid
        The barrier face's cells.
    peak, rest : LoadSnapshot or None
        The frame at F_max and the last frame.
    bed : float
        Height of the bed's top [m] the heights are measured from.
    flags : list of str
        What could not be read.
    """

    step: np.ndarray
    time: np.ndarray
    force: np.ndarray
    mesh_force: np.ndarray
    h_F: np.ndarray
    h: np.ndarray
    grid: FaceGrid
    peak: LoadSnapshot | None = None
    rest: LoadSnapshot | None = None
    bed: float = 0.0  #: height of the bed's top [m]
    flags: list[str] = field(default_factory=list)


def barrier_face(cj: dict, cell: float) -> FaceGrid:
    """The face of a case's barrier (``derived.barrier``): its openings, the slits as
    full-height openings, none for a closed barrier or a closed reference."""
    b = Derived.of(cj).barrier
    if cj["case"].get("closed") or b.shut_openings:
        openings: list = []
    elif b.openings:
        openings = [list(o) for o in b.openings]
    else:
        openings = [[lo, hi, 0.0, float(b.height)] for lo, hi in b.slits]
    return face_grid(float(b.width), float(b.height), openings, cell)


def _peak_step(series: pd.DataFrame | None) -> int | None:
    if series is None or not len(series):
        return None
    return int(series["step"].to_numpy()[int(np.argmax(series["fx"].to_numpy(float)))])


def _mesh_forces(case_dir: Path, pattern: str, steps: np.ndarray, flags: list[str]) -> np.ndarray:
    out = np.full(len(steps), np.nan)
    where = {s: k for k, s in enumerate(steps)}
    for step, path in load_paths(case_dir, pattern):
        if step not in where:
            continue
        try:
            out[where[step]] = read_mesh_load(path).total[0]
        except DumpFormatError as exc:
            flags.append(f"barrier load: {exc}")
    return out


def read_load(case_dir: str | Path, cj: dict, series: pd.DataFrame | None,
              diameter: float) -> LoadTable | None:
    """The barrier-load frames of a run folder; ``None`` when the case has no
    ``derived.barrier_pressure``, or its table with no frames and a flag when the files are
    missing or unreadable.

    Parameters
    ----------
    case_dir : path
        The run folder.
    cj : dict
        Its ``case.json``.
    series : DataFrame or None
        Its series (for the step of F_max).
    diameter : float
        Grain size D [m]: the face's cell size and the edge band.

    Returns
    -------
    LoadTable or None
    """
    d = Derived.of(cj)
    record = d.barrier_pressure
    if not record:
        return None
    case_dir = Path(case_dir)
    grid = barrier_face(cj, diameter)
    flags: list[str] = []
    snaps: list[LoadSnapshot] = []
    for step, path in load_paths(case_dir, record["contacts"]):
        try:
            c = read_barrier_contacts(path)
        except DumpFormatError as exc:
            flags.append(f"barrier load: {exc}")
            continue
        snaps.append(snapshot(grid, c.point, c.centre, c.force[:, 0], step=step,
                              time=step * float(d.timestep), diameter=diameter,
                              bed=d.bed_lift))
    if not snaps:
        flags.append("barrier load: no post/barrier_contacts_*.dump")
    steps = np.array([s.step for s in snaps], np.int64)
    table = LoadTable(
        step=steps, time=np.array([s.time for s in snaps]),
        force=np.array([s.force for s in snaps]),
        mesh_force=_mesh_forces(case_dir, record["mesh"], steps, flags),
        h_F=np.array([s.h_F for s in snaps]), h=np.array([s.h for s in snaps]),
        grid=grid, bed=d.bed_lift, flags=flags)
    if snaps:
        peak = _peak_step(series)
        k = len(snaps) - 1 if peak is None else int(np.argmin(np.abs(steps - peak)))
        table.peak, table.rest = snaps[k], snaps[-1]
    return table


def _snapshot_columns(s: LoadSnapshot | None, when: str) -> dict:
    if s is None:
        return {f"{n}_{when}": math.nan for n in ("load_t", "load_F", "hF", "h_load",
                                                   "hF_over_h", "misfit_triangular",
                                                   "misfit_uniform", "edge_factor")}
    return {f"load_t_{when}": s.time, f"load_F_{when}": s.force, f"hF_{when}": s.h_F,
            f"h_load_{when}": s.h, f"hF_over_h_{when}": s.h_F_over_h,
            f"misfit_triangular_{when}": s.misfit_triangular,
            f"misfit_uniform_{when}": s.misfit_uniform, f"edge_factor_{when}": s.edge_factor}


def load_columns(table: LoadTable | None) -> dict:
    """The :data:`LOAD_COLUMNS` of a case (NaN where there is no frame).

    Parameters
    ----------
    table : LoadTable or None
        :func:`read_load`'s table.

    Returns
    -------
    dict
        Column name -> value (SI).
    """
    peak = table.peak if table is not None else None
    rest = table.rest if table is not None else None
    cols = {**_snapshot_columns(peak, "peak"), **_snapshot_columns(rest, "rest")}
    return {k: cols[k] for k in LOAD_COLUMNS}
