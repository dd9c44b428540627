"""Barrier geometry: a wall across the channel with zero, one or several vertical slits.

The barrier spans the full channel width and the full domain height (the paper's Fig. 1); its
slits are vertical and open over the whole height, placed symmetrically about the channel
centre. It is written as a triangle mesh (ASCII STL, through meshio) because LIGGGHTS reads
meshes for ``fix mesh/surface/stress``, which is what reports the force and torque on it. A
thin plate is one surface (LIGGGHTS meshes are two-sided for contact); a thick barrier is a
closed box per panel.

A barrier may instead be given by its openings, rectangles in y and z (:attr:`Barrier.openings`):
the plate is then meshed with those holes by :func:`slitflow.prepare.plate.plate_mesh`. The
slit barrier keeps its own mesher, so its STL stays byte for byte what it always was.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import meshio
import numpy as np


@dataclass(frozen=True)
class Barrier:
    """A slit barrier in the channel frame (x down the channel, y across, z normal to the bed)."""

    x: float  # upstream face [m]
    width: float  # channel width [m]
    height: float  # barrier height [m]
    thickness: float = 0.0
    slit_width: float = 0.0  # 0 = closed barrier
    slit_count: int = 1
    slit_spacing: float = 0.0  # centre-to-centre [m]
    #: Declared openings (y_low, y_high, z_low, z_high) [m]; when given they replace the slits.
    openings: tuple[tuple[float, float, float, float], ...] = ()
    #: The user's mesh file (barrier.mesh) the STL was read from, None when generated.
    mesh: str | None = None
    #: The closed reference of a barrier given by its openings: those openings, shut.
    shut: tuple[tuple[float, float, float, float], ...] = ()

    @property
    def closed(self) -> bool:
        return self.slit_width <= 0.0 and not self.openings

    def slits(self) -> list[tuple[float, float]]:
        """(y_low, y_high) of each slit (or opening), left to right."""
        if self.openings:
            return [(o[0], o[1]) for o in self.openings]
        if self.closed:
            return []
        c0 = 0.5 * self.width
        half = 0.5 * self.slit_width
        out = []
        for k in range(self.slit_count):
            c = c0 + (k - 0.5 * (self.slit_count - 1)) * self.slit_spacing
            out.append((c - half, c + half))
        return out

    def panels(self) -> list[tuple[float, float]]:
        """(y_low, y_high) of the solid parts between and beside the slits."""
        edges = [0.0]
        for lo, hi in self.slits():
            edges += [lo, hi]
        edges.append(self.width)
        return [(edges[i], edges[i + 1]) for i in range(0, len(edges), 2)
                if edges[i + 1] - edges[i] > 0.0]

    def reference_point(self) -> tuple[float, float, float]:
        """Torque reference: centre of the barrier's base line on its upstream face. Torque about
        it has the overturning moment about the base line as its y component."""
        return (self.x, 0.5 * self.width, 0.0)

    def describe(self) -> dict:
        d = asdict(self)
        del d["openings"], d["mesh"], d["shut"]
        d["slits"] = self.slits()
        if self.openings:
            d["openings"] = [list(o) for o in self.openings]
            d["mesh"] = self.mesh
        else:
            d["panels"] = self.panels()
        if self.shut:
            d["mesh"] = self.mesh
            d["shut_openings"] = [list(o) for o in self.shut]
        d["reference_point"] = list(self.reference_point())
        return d


def _rectangle_x(x: float, y0: float, y1: float, z0: float, z1: float, flip: bool = False):
    """Two triangles of the rectangle at constant x, normal -x (upstream), or +x when flipped."""
    pts = [(x, y0, z0), (x, y1, z0), (x, y1, z1), (x, y0, z1)]
    tris = [(0, 2, 1), (0, 3, 2)] if not flip else [(0, 1, 2), (0, 2, 3)]
    return pts, tris


def _box(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float):
    """Closed box with outward normals (12 triangles)."""
    p = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    t = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
         (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return p, t


def barrier_mesh(b: Barrier) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n x 3) and triangles (m x 3) of the barrier's solid panels (or of its plate
    with the openings as holes)."""
    if b.openings:
        from slitflow.prepare.plate import plate_mesh

        return plate_mesh(b.x, b.thickness, b.width, b.height, b.openings)
    points: list[tuple[float, float, float]] = []
    tris: list[tuple[int, int, int]] = []
    for y0, y1 in b.panels():
        if b.thickness > 0.0:
            p, t = _box(b.x, b.x + b.thickness, y0, y1, 0.0, b.height)
        else:
            p, t = _rectangle_x(b.x, y0, y1, 0.0, b.height)
        off = len(points)
        points += p
        tris += [(i + off, j + off, k + off) for i, j, k in t]
    return np.asarray(points, dtype=float), np.asarray(tris, dtype=np.int64)


def plane_mesh(x: float, width: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """A full-section plane at ``x`` (the passed-mass gauge)."""
    p, t = _rectangle_x(x, 0.0, width, 0.0, height)
    return np.asarray(p, dtype=float), np.asarray(t, dtype=np.int64)


def write_stl(path: Path, points: np.ndarray, triangles: np.ndarray) -> None:
    """ASCII STL through meshio, written to a temporary name then renamed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp.stl")
    meshio.write_points_cells(str(tmp), points, [("triangle", triangles)],
                              file_format="stl", binary=False)
    tmp.replace(path)


def measured_slit_widths(points: np.ndarray, b: Barrier) -> list[float]:
    """Slit widths read back from mesh vertices: the gaps between the y extents of the panels."""
    ys = np.unique(np.round(points[:, 1], 12))
    widths = []
    for lo, hi in b.slits():
        left = ys[ys <= lo + 1e-12].max()
        right = ys[ys >= hi - 1e-12].min()
        widths.append(float(right - left))
    return widths
