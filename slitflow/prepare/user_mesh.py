"""A barrier mesh from the user (``barrier.mesh``): read it, check it, hand it to the deck.

A CAD barrier comes as any triangle mesh in metres and in the channel frame (x down the
channel, y across, z normal to the bed); meshio reads ASCII and binary STL alike. Before a
case is written, :func:`check_user_mesh` makes sure that LIGGGHTS will see the barrier the
study describes: the mesh lies inside the domain, downstream of the released block and upstream
of the gauge plane (else the passed mass would count grains still at the barrier), and every
declared opening is really open. The case folder gets the mesh as ASCII STL (what ``fix
mesh/surface`` reads), so the copy is part of the case's input hash like a generated barrier.

The opening test is exact, not a vertex test: a triangle is in the way of an opening when it
intersects the opening's prism -- the opening's rectangle in y and z, over the mesh's whole x
span -- shrunk by :data:`TOLERANCE`, so that the faces bounding an opening (which touch the
prism's sides) do not count, while a triangle whose corners are all outside but which spans the
opening does. The intersection of a triangle with a box is the separating-axis test of
Akenine-Moeller (2001, "Fast 3D triangle-box overlap testing"): 13 axes, the box's three, the
triangle's normal and the nine cross products of their edges.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from slitflow.errors import SlitflowError

#: Slack [m] of the domain test and of the openings' prisms (CAD exports carry float noise;
#: binary STL is float32). Vertices this close outside the domain are moved onto its faces in
#: the case's copy, because LIGGGHTS refuses a mesh element outside its box.
TOLERANCE = 1e-6


class BarrierMeshError(SlitflowError):
    """A ``barrier.mesh`` that cannot be used; the message names the file and what is allowed."""


@functools.lru_cache(maxsize=8)
def _read(path: str, _mtime_ns: int, _size: int) -> tuple[np.ndarray, np.ndarray]:
    from slitflow.stl import read_mesh

    try:
        mesh = read_mesh(path)
    except Exception as exc:  # meshio raises many kinds; each means "not a mesh"
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise BarrierMeshError(f"barrier.mesh = {path!r}: cannot be read as a triangle mesh "
                               f"(ASCII or binary STL): {reason[:120]}") from None
    tris = [c.data for c in mesh.cells if c.type == "triangle"]
    if not tris or not sum(len(t) for t in tris):
        raise BarrierMeshError(f"barrier.mesh = {path!r}: holds no triangles; must be a "
                               f"triangle mesh (ASCII or binary STL)")
    points = np.asarray(mesh.points, float)[:, :3]
    triangles = np.concatenate(tris).astype(np.int64)
    if not np.isfinite(points).all():
        raise BarrierMeshError(f"barrier.mesh = {path!r}: has vertices that are not finite "
                               f"numbers")
    return points, triangles


def read_user_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n x 3) [m] and triangles (m x 3) of the file; :class:`BarrierMeshError` when
    it is missing or not a triangle mesh. Read once per file version for all cases."""
    path = str(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise BarrierMeshError(f"barrier.mesh = {path!r}: cannot be read ({exc.strerror}); "
                               f"must be an STL file") from None
    return _read(path, st.st_mtime_ns, st.st_size)


def _project(tri: np.ndarray, axis: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Separated along ``axis`` (per triangle): the triangle's projection misses the box's."""
    p = np.einsum("tkj,tj->tk", tri, axis)
    r = np.abs(axis) @ half
    return (p.min(axis=1) > r) | (p.max(axis=1) < -r)


def triangles_in_box(points: np.ndarray, triangles: np.ndarray, lo: Sequence[float],
                     hi: Sequence[float]) -> np.ndarray:
    """Mask of the triangles that intersect the open box ``lo < X < hi`` (separating axes)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    tri = points[triangles] - centre  # (t, 3, 3), box centred at the origin
    sep = np.zeros(len(tri), bool)
    for k in range(3):  # the box's face normals
        sep |= (tri[:, :, k].min(axis=1) > half[k]) | (tri[:, :, k].max(axis=1) < -half[k])
    edges = [tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 1], tri[:, 0] - tri[:, 2]]
    normal = np.cross(edges[0], edges[1])
    sep |= _project(tri, normal, half) & (np.linalg.norm(normal, axis=1) > 0)
    for e in edges:
        for k in range(3):
            axis = np.cross(e, np.eye(3)[k])
            ok = np.linalg.norm(axis, axis=1) > 1e-30  # a zero axis separates nothing
            sep |= _project(tri, axis, half) & ok
    return ~sep


def check_user_mesh(path: str, points: np.ndarray, triangles: np.ndarray, *,
                    length: float, width: float, height: float, block_front: float,
                    gauge_x: float, openings: Sequence[Sequence[float]],
                    barrier_x: float | None = None, thickness: float | None = None,
                    position_tolerance: float = TOLERANCE) -> tuple[float, float]:
    """The mesh's x span (x_min, x_max) [m] if it is a usable barrier, else
    :class:`BarrierMeshError` naming the file and the first problem found.

    With ``barrier_x`` and ``thickness`` (the study's ``geometry.barrier_x`` and
    ``geometry.barrier_thickness``), the mesh's upstream face x_min and its thickness
    x_max - x_min must agree with them within ``position_tolerance`` [m]: the gauge plane, the
    approach gauge, a rough bed's gap and the metrics' slit window are placed from those two
    fields, so a mesh elsewhere would be measured as a barrier where it is not."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    t = TOLERANCE
    if lo[1] < -t or hi[1] > width + t or lo[2] < -t or hi[2] > height + t or lo[0] < -t \
            or hi[0] > length + t:
        raise BarrierMeshError(
            f"barrier.mesh = {path!r}: spans x {lo[0]:g}..{hi[0]:g}, y {lo[1]:g}..{hi[1]:g}, "
            f"z {lo[2]:g}..{hi[2]:g} m; must lie inside the domain 0..{length:g} x 0..{width:g}"
            f" x 0..{height:g} m (metres, channel frame)")
    if barrier_x is not None and thickness is not None and (
            abs(lo[0] - barrier_x) > position_tolerance
            or abs((hi[0] - lo[0]) - thickness) > position_tolerance):
        raise BarrierMeshError(
            f"barrier.mesh = {path!r}: spans x {lo[0]:.6g}..{hi[0]:.6g} m (upstream face "
            f"{lo[0]:.6g} m, thickness {hi[0] - lo[0]:.6g} m), but geometry.barrier_x = "
            f"{barrier_x:g} and geometry.barrier_thickness = {thickness:g} m; set them to the "
            f"mesh's (within {position_tolerance:.3g} m) or move the mesh")
    if lo[0] <= block_front or hi[0] >= gauge_x:
        raise BarrierMeshError(
            f"barrier.mesh = {path!r}: spans x {lo[0]:g}..{hi[0]:g} m; must lie downstream of "
            f"the block (x > block_front {block_front:g} m) and upstream of the gauge plane "
            f"(x < {gauge_x:g} m)")
    for k, (y0, y1, z0, z1) in enumerate(openings, start=1):
        box_lo = (lo[0] - 1.0, y0 + t, z0 + t)
        box_hi = (hi[0] + 1.0, y1 - t, z1 - t)
        hit = np.flatnonzero(triangles_in_box(points, triangles, box_lo, box_hi))
        if hit.size:
            c = points[triangles[hit[0]]].mean(axis=0)
            raise BarrierMeshError(
                f"barrier.openings: opening {k} (y {y0:g}..{y1:g}, z {z0:g}..{z1:g} m) is "
                f"crossed by {hit.size} triangle(s) of {path!r} (one at x {c[0]:.4g}, "
                f"y {c[1]:.4g}, z {c[2]:.4g} m); an opening must be free of the mesh")
    return float(lo[0]), float(hi[0])


def _border_vertices(points: np.ndarray, face: np.ndarray, rect: Sequence[float],
                     tol: float) -> np.ndarray:
    """Indices of the face vertices on the border of the rectangle ``rect`` (y0, y1, z0, z1)."""
    y0, y1, z0, z1 = rect
    y, z = points[:, 1], points[:, 2]
    in_y = (y >= y0 - tol) & (y <= y1 + tol)
    in_z = (z >= z0 - tol) & (z <= z1 + tol)
    on_side = ((np.abs(y - y0) <= tol) | (np.abs(y - y1) <= tol)) & in_z
    on_sill = ((np.abs(z - z0) <= tol) | (np.abs(z - z1) <= tol)) & in_y
    return np.flatnonzero(face & (on_side | on_sill))


def shut_openings(points: np.ndarray, triangles: np.ndarray,
                  openings: Sequence[Sequence[float]]) -> tuple[np.ndarray, np.ndarray]:
    """The mesh with each opening shut: the closed reference of a user barrier.

    Each opening gets a lid in the plane of the mesh's upstream face (x = x_min), normal
    upstream: a fan of triangles from the opening's centre to its border, through every mesh
    vertex that lies on that border in that plane (and its four corners), so that the lid
    shares the mesh's vertices and edges there and the mesh stays conforming. The mesh's own
    triangles are kept as they are, so the closed barrier is the open one with its openings
    shut, at the same place and of the same thickness."""
    pts = [np.asarray(points, float)]
    tris = [np.asarray(triangles, np.int64)]
    n = len(pts[0])
    x = float(pts[0][:, 0].min())
    face = np.abs(pts[0][:, 0] - x) <= TOLERANCE
    for rect in openings:
        y0, y1, z0, z1 = (float(v) for v in rect)
        yc, zc = 0.5 * (y0 + y1), 0.5 * (z0 + z1)
        idx, border = [], []
        for i in _border_vertices(pts[0], face, rect, TOLERANCE):  # one per position
            p = tuple(pts[0][i, 1:])
            if not any(abs(b[0] - p[0]) <= TOLERANCE and abs(b[1] - p[1]) <= TOLERANCE
                       for b in border):
                idx.append(int(i))
                border.append(p)
        new = []
        for corner in ((y0, z0), (y1, z0), (y1, z1), (y0, z1)):
            if not any(abs(b[0] - corner[0]) <= TOLERANCE and abs(b[1] - corner[1]) <= TOLERANCE
                       for b in border):
                new.append((x, *corner))
                idx.append(n + len(new) - 1)
                border.append(corner)
        new.append((x, yc, zc))
        centre = n + len(new) - 1
        pts.append(np.asarray(new, float))
        n += len(new)
        angle = [np.arctan2(b[1] - zc, b[0] - yc) for b in border]
        ring = [idx[k] for k in np.argsort(angle, kind="stable")]
        # counter-clockwise in (y, z) is a normal along +x: (centre, next, this) faces -x
        tris.append(np.asarray([(centre, ring[(k + 1) % len(ring)], ring[k])
                                for k in range(len(ring))], np.int64))
    return np.concatenate(pts), np.concatenate(tris)
