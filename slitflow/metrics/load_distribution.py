"""Where the load on the barrier acts: the resultant's height, the pressure profile and map, the
concentration at the openings' edges (``output.barrier_pressure``, ``docs/metrics.md``).

The input is one step's grain contacts on the barrier (:class:`slitflow.io.barrier_load.
BarrierContacts`): contact points and the barrier-normal force ``F_x`` of each (x is the
barrier normal, as for ``F^N``). Everything here is a sum of those forces, so it adds up to
the frame's ``F_x`` exactly:

* Resultant height above the bed, ``h_F = sum (z_c - z_b) F_x,c / sum F_x,c`` -- the
  overturning moment about the barrier's base line over the normal force (``M_y / F_x`` of
  ``f_barrier`` for a thin plate, whose contacts all lie in ``x = x_b``).
* Loaded height ``h``: the top of the highest grain touching the barrier (centre plus its
  distance to the contact point), above the bed: the flow or deposit height at the face.
* Pressure map ``p_ij = sum_{c in cell} F_x,c / A_ij`` on the face's cells (:class:`FaceGrid`:
  about one D square, aligned with the openings' edges so that each cell is solid or open);
  profile ``p(z)``: the same over the solid width of each row of cells.
* The two distributions design guidelines assume, each carrying the same ``F_x`` over
  ``0 <= z - z_b <= h``: hydrostatic (triangular), ``p = p_0 (1 - (z - z_b)/h)``, resultant at
  ``h/3``; uniform, resultant at ``h/2`` (e.g. Kwan 2012, GEO Report 270, for the triangular
  static and uniform dynamic load; Ng et al. 2021 for the resultant heights of granular impact).
  The misfit is the relative L2 distance ``||p - p_model|| / ||p||`` of the profile ``p(z)``,
  each row weighted by its solid area.
* Edge factor: the peak cell pressure within 1 D of an opening's edge over the panel's mean
  pressure, ``F_x`` over the solid area below ``h`` (flume and DEM studies of slit barriers
  report about 2 at the slit edges).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["FaceGrid", "LoadSnapshot", "edge_factor", "face_grid", "loaded_height",
           "pressure_map", "profile", "resultant_height", "shape_misfit", "snapshot"]


@dataclass(frozen=True)
class FaceGrid:
    """Cells of the barrier's upstream face in y and z, each solid or open.

    Attributes
    ----------
    y, z : ndarray
        Cell edges [m] (``ny + 1`` and ``nz + 1``).
    solid : ndarray
        ``(ny, nz)`` bool, the cell is part of the barrier.
    openings : tuple
        The openings ``(y_low, y_high, z_low, z_high)`` [m] the grid was built around.
    """

    y: np.ndarray
    z: np.ndarray
    solid: np.ndarray
    openings: tuple

    @property
    def area(self) -> np.ndarray:
        """``(ny, nz)`` cell areas [m^2], 0 for open cells."""
        return np.outer(np.diff(self.y), np.diff(self.z)) * self.solid

    @property
    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        return 0.5 * (self.y[1:] + self.y[:-1]), 0.5 * (self.z[1:] + self.z[:-1])


def _edges(lo: float, hi: float, breaks: Sequence[float], cell: float) -> np.ndarray:
    """Edges from ``lo`` to ``hi`` through every break, each piece in cells of about ``cell``."""
    b = np.unique(np.round([lo, hi, *[v for v in breaks if lo < v < hi]], 12))
    out = [b[:1]]
    for a, c in zip(b[:-1], b[1:], strict=True):
        n = max(1, int(round((c - a) / cell)))
        out.append(np.linspace(a, c, n + 1)[1:])
    return np.concatenate(out)


def face_grid(width: float, height: float, openings: Sequence[Sequence[float]],
              cell: float) -> FaceGrid:
    """The face ``0 <= y <= width``, ``0 <= z <= height`` in cells of about ``cell`` [m] whose
    edges include every opening edge; a cell whose centre lies in an opening is open."""
    ops = tuple(tuple(float(v) for v in o) for o in openings)
    y = _edges(0.0, width, [v for o in ops for v in o[:2]], cell)
    z = _edges(0.0, height, [v for o in ops for v in o[2:]], cell)
    yc, zc = 0.5 * (y[1:] + y[:-1]), 0.5 * (z[1:] + z[:-1])
    solid = np.ones((len(yc), len(zc)), bool)
    for y0, y1, z0, z1 in ops:
        solid &= ~(((yc > y0) & (yc < y1))[:, None] & ((zc > z0) & (zc < z1))[None, :])
    return FaceGrid(y, z, solid, ops)


def _cells_of(grid: FaceGrid, y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cell of each point; a point in an open cell (on a slit's side face or edge) goes to the
    solid cell whose centre is nearest."""
    i = np.clip(np.searchsorted(grid.y, y, side="right") - 1, 0, len(grid.y) - 2)
    j = np.clip(np.searchsorted(grid.z, z, side="right") - 1, 0, len(grid.z) - 2)
    off = ~grid.solid[i, j]
    if off.any() and grid.solid.any():
        yc, zc = grid.centres
        si, sj = np.nonzero(grid.solid)
        d = np.hypot(y[off, None] - yc[si][None, :], z[off, None] - zc[sj][None, :])
        k = np.argmin(d, axis=1)
        i[off], j[off] = si[k], sj[k]
    return i, j


def pressure_map(grid: FaceGrid, point: np.ndarray, fx: np.ndarray) -> np.ndarray:
    """``(ny, nz)`` barrier-normal force per area of each solid cell [Pa]; NaN for open ones.

    Parameters
    ----------
    grid : FaceGrid
        The face's cells.
    point : ndarray
        ``(n, 3)`` contact points [m].
    fx : ndarray
        ``(n,)`` barrier-normal force of each contact on the barrier [N].

    Returns
    -------
    ndarray
        The summed force of each cell's contacts over the cell's area.
    """
    point = np.asarray(point, float).reshape(-1, 3)
    force = np.zeros(grid.solid.shape)
    if len(point):
        i, j = _cells_of(grid, point[:, 1], point[:, 2])
        np.add.at(force, (i, j), np.asarray(fx, float))
    area = grid.area
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(grid.solid, force / np.where(area > 0, area, 1.0), np.nan)


def profile(grid: FaceGrid, pmap: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(z centres, p(z))``: each row's force over its solid area [Pa] (NaN for a row with no
    solid cell), the map averaged over y weighted by area."""
    area = grid.area
    width_area = area.sum(axis=0)
    force = np.nansum(np.where(grid.solid, pmap, 0.0) * area, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.where(width_area > 0, force / np.where(width_area > 0, width_area, 1.0), np.nan)
    return grid.centres[1], p


def resultant_height(z: np.ndarray, fx: np.ndarray, bed: float = 0.0) -> float:
    """``h_F = sum (z - bed) F_x / sum F_x`` [m]; NaN when the forces sum to zero or less."""
    fx = np.asarray(fx, float)
    total = fx.sum()
    if not len(fx) or total <= 0.0:
        return math.nan
    return float(((np.asarray(z, float) - bed) * fx).sum() / total)


def loaded_height(point: np.ndarray, centre: np.ndarray, bed: float = 0.0) -> float:
    """Top of the highest grain touching the barrier, above the bed [m]: ``max(z_i + |x_i -
    c_i|) - bed`` (the centre's distance to its contact point is the grain's radius less half
    the overlap); NaN without contacts."""
    point = np.asarray(point, float).reshape(-1, 3)
    centre = np.asarray(centre, float).reshape(-1, 3)
    if not len(point):
        return math.nan
    top = centre[:, 2] + np.linalg.norm(centre - point, axis=1)
    return float(top.max() - bed)


def _model_rows(grid: FaceGrid, h: float, bed: float, shape: str) -> np.ndarray:
    """Each row's mean of the unit-peak shape over ``bed <= z <= bed + h``: the exact integral
    of ``1`` (uniform) or of ``1 - (z - bed)/h`` (triangular) over the row, over its height."""
    lo = np.clip(grid.z[:-1] - bed, 0.0, h)
    hi = np.clip(grid.z[1:] - bed, 0.0, h)
    if shape == "uniform":
        integral = hi - lo
    else:
        integral = (hi - lo) - (hi**2 - lo**2) / (2.0 * h)
    return integral / np.diff(grid.z)


def shape_misfit(grid: FaceGrid, pmap: np.ndarray, h: float, shape: str,
                 bed: float = 0.0) -> float:
    """Relative L2 misfit ``||p - m|| / ||p||`` of the profile ``p(z)`` (:func:`profile`),
    each row weighted by its solid area, to ``shape`` (``"triangular"`` or ``"uniform"`` in z
    over the loaded height ``h``) carrying the same force; NaN without load or height."""
    area = grid.area.sum(axis=0)  # solid area of each row [m^2]
    _, p = profile(grid, pmap)
    p = np.where(area > 0, np.nan_to_num(p), 0.0)
    total = (p * area).sum()
    if not (h > 0.0) or total <= 0.0:
        return math.nan
    rows = _model_rows(grid, h, bed, shape)
    unit = (area * rows).sum()
    if unit <= 0.0:
        return math.nan
    model = rows * total / unit
    return float(math.sqrt(((p - model) ** 2 * area).sum() / (p**2 * area).sum()))


def _near_edges(grid: FaceGrid, distance: float) -> np.ndarray:
    """Solid cells whose centre lies within ``distance`` of an opening (rectangle distance)."""
    yc, zc = grid.centres
    near = np.zeros(grid.solid.shape, bool)
    for y0, y1, z0, z1 in grid.openings:
        dy = np.maximum(np.maximum(y0 - yc, yc - y1), 0.0)
        dz = np.maximum(np.maximum(z0 - zc, zc - z1), 0.0)
        near |= np.hypot(dy[:, None], dz[None, :]) <= distance
    return near & grid.solid


def edge_factor(grid: FaceGrid, pmap: np.ndarray, h: float, diameter: float,
                bed: float = 0.0) -> float:
    """Peak pressure of the solid cells within one ``diameter`` of an opening's edge over the
    mean pressure of the solid face below ``bed + h``; NaN without openings, load or height."""
    near = _near_edges(grid, diameter)
    if not near.any() or not (h > 0.0):
        return math.nan
    zc = grid.centres[1]
    loaded = grid.solid & ((zc - bed) < h)[None, :]
    area = grid.area * loaded
    p = np.where(grid.solid, np.nan_to_num(pmap), 0.0)
    if area.sum() <= 0.0:
        return math.nan
    mean = (p * area).sum() / area.sum()
    near &= loaded
    if mean <= 0.0 or not near.any():
        return math.nan
    return float(p[near].max() / mean)


@dataclass(frozen=True)
class LoadSnapshot:
    """The load distribution of one step (the metrics of :func:`snapshot`; SI)."""

    step: int
    time: float
    force: float  #: F_x of the contacts [N]
    h_F: float  #: resultant height above the bed [m]
    h: float  #: loaded height above the bed [m]
    misfit_triangular: float
    misfit_uniform: float
    edge_factor: float
    pmap: np.ndarray  #: (ny, nz) pressure [Pa]

    @property
    def h_F_over_h(self) -> float:
        return self.h_F / self.h if self.h > 0 else math.nan


def snapshot(grid: FaceGrid, point: np.ndarray, centre: np.ndarray, fx: np.ndarray, *,
             step: int, time: float, diameter: float, bed: float = 0.0) -> LoadSnapshot:
    """Every load-distribution metric of one step's contacts (see the module text).

    Parameters
    ----------
    grid : FaceGrid
        The barrier face's cells.
    point, centre : ndarray
        ``(n, 3)`` contact points and grain centres [m].
    fx : ndarray
        ``(n,)`` barrier-normal force on the barrier [N].
    step, time : int, float
        The step and its time [s].
    diameter : float
        Grain size D [m] of the edge band.
    bed : float
        Height of the bed's top [m] (0 for the flat floor).

    Returns
    -------
    LoadSnapshot
        The metrics and the pressure map.
    """
    pmap = pressure_map(grid, point, fx)
    h = loaded_height(point, centre, bed)
    return LoadSnapshot(
        step=int(step), time=float(time), force=float(np.sum(fx)),
        h_F=resultant_height(np.asarray(point).reshape(-1, 3)[:, 2], fx, bed), h=h,
        misfit_triangular=shape_misfit(grid, pmap, h, "triangular", bed),
        misfit_uniform=shape_misfit(grid, pmap, h, "uniform", bed),
        edge_factor=edge_factor(grid, pmap, h, diameter, bed), pmap=pmap)
