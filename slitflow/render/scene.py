"""What a picture draws, as meshes in the channel frame: the bed, the channel's outline, the
barrier and the grains.

The frame is the case's (x down the channel, y across, z normal to the bed, the bed at z = 0);
the picture is drawn in that frame, so the slope shows in the gravity of the flow, not in the
tilt of the picture. Grains (atom types 1..K) are spheres of their own radius, coloured by
speed |v| while they move, by height or size class in a deposit; the fixed grains of a rough
bed (the walls' type K + 1) are not drawn (the bed plane stands for them). The barrier is the
case folder's ``meshes/barrier.stl``; an archive holds no mesh, so there the barrier is rebuilt
from ``derived.barrier`` of case.json by the same builder ``prepare`` uses
(:func:`slitflow.prepare.barrier.barrier_mesh`), except a user's CAD barrier (``barrier.mesh``),
which is not archived and is then left out with a note.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from slitflow.folders.derived import BarrierRecord, Derived

__all__ = ["CaseScene", "case_scene", "grain_classes", "grain_points", "grains_cloud"]

@dataclass
class CaseScene:
    """The fixed part of one case's pictures (geometry, barrier) and what the caption says."""

    case_id: str
    length: float
    width: float
    height: float
    barrier_x: float
    barrier_thickness: float
    block_back: float  # upstream end of the released block [m]
    block_front: float  # downstream end of the released block [m]
    slope: float  # [deg]
    slit_over_r: float
    closed: bool
    timestep: float
    n_types: int
    barrier_points: np.ndarray | None = None
    barrier_triangles: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def barrier_end(self) -> float:
        """x of the barrier's downstream face."""
        return self.barrier_x + self.barrier_thickness


def _barrier_from_derived(b: BarrierRecord):
    from slitflow.prepare.barrier import Barrier, barrier_mesh

    barrier = Barrier(
        x=float(b.x), width=float(b.width), height=float(b.height),
        thickness=float(b.thickness), slit_width=float(b.slit_width),
        slit_count=int(b.slit_count), slit_spacing=float(b.slit_spacing),
        openings=tuple(tuple(float(v) for v in o) for o in b.openings))
    return barrier_mesh(barrier)


def _read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    from slitflow.stl import read_triangles

    return read_triangles(path)


def case_scene(cj: dict, stl: Path | None = None) -> CaseScene:
    """The scene of a case from its case.json and, for a run folder, its barrier STL."""
    from slitflow.metrics.tables import grain_types

    p, d, c = cj["parameters"], Derived.of(cj), cj["case"]
    g = p["geometry"]
    front = float(g.get("block_front", 0.0))
    scene = CaseScene(
        case_id=str(c["id"]), length=float(g["length"]), width=float(g["width"]),
        height=float(g["height"]), barrier_x=float(g["barrier_x"]),
        barrier_thickness=float(g.get("barrier_thickness", 0.0)),
        block_back=max(0.0, front - float(g.get("block_length", front))), block_front=front,
        slope=float(c["slope"]), slit_over_r=float(c.get("slit_over_r") or 0.0),
        closed=bool(c.get("closed")), timestep=float(d.timestep), n_types=grain_types(cj))
    b = d.barrier
    if d.free_field is not None:  # a barrier-less companion: nothing stands at barrier_x
        scene.notes.append("no barrier: the free-field companion")
    elif stl is not None and stl.is_file():
        scene.barrier_points, scene.barrier_triangles = _read_stl(stl)
    elif b.mesh:
        scene.notes.append(f"barrier not drawn: the user's mesh {Path(b.mesh).name} is not "
                           "in the archive")
    else:
        scene.barrier_points, scene.barrier_triangles = _barrier_from_derived(b)
    return scene


def grain_points(columns: dict, n_types: int, x_min: float = -math.inf,
                 x_max: float = math.inf) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions (n, 3), radii, speeds) of the grains of a frame (types 1..``n_types``) that
    reach into ``x_min < x < x_max`` (x + r > x_min and x - r < x_max)."""
    x = np.asarray(columns["x"], float)
    rad = np.asarray(columns["radius"], float)
    keep = (x - rad < x_max) & (x + rad > x_min)
    if "type" in columns:
        keep &= np.asarray(columns["type"]) <= n_types
    pos = np.column_stack([x[keep], np.asarray(columns["y"], float)[keep],
                           np.asarray(columns["z"], float)[keep]])
    r = np.asarray(columns["radius"], float)[keep]
    v = [np.asarray(columns[k], float)[keep] if k in columns else np.zeros(len(r))
         for k in ("vx", "vy", "vz")]
    speed = np.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    return pos, r, speed


def grain_classes(columns: dict, n_types: int, x_min: float = -math.inf,
                  x_max: float = math.inf) -> np.ndarray:
    """The size class (atom type 1..``n_types``) of the grains :func:`grain_points` keeps, in
    its order (all 1 without a type column)."""
    x = np.asarray(columns["x"], float)
    rad = np.asarray(columns["radius"], float)
    keep = (x - rad < x_max) & (x + rad > x_min)
    if "type" not in columns:
        return np.ones(int(keep.sum()), float)
    types = np.asarray(columns["type"])
    keep &= types <= n_types
    return types[keep].astype(float)


def grains_cloud(pos: np.ndarray, radius: np.ndarray, speed: np.ndarray,
                 classes: np.ndarray | None = None):
    """The grains as points with the arrays ``radius``, ``speed``, ``height`` (z of the
    centre) and ``class`` (size class, 1 without ``classes``); the painter draws each as a
    sphere of its radius, coloured by one of the last three
    (:class:`slitflow.render.picture.Painter`)."""
    import pyvista as pv

    pos = np.ascontiguousarray(pos, float).reshape(-1, 3)
    cloud = pv.PolyData(pos)
    cloud.point_data["radius"] = np.asarray(radius, float)
    cloud.point_data["speed"] = np.asarray(speed, float)
    cloud.point_data["height"] = pos[:, 2].copy()
    cloud.point_data["class"] = (np.ones(len(pos)) if classes is None
                                 else np.asarray(classes, float))
    return cloud


def _quad(corners):
    import pyvista as pv

    return pv.PolyData(np.asarray(corners, float), np.array([4, 0, 1, 2, 3]))


def bed_mesh(scene: CaseScene):
    """The bed, z = 0."""
    L, W = scene.length, scene.width
    return _quad([(0, 0, 0), (L, 0, 0), (L, W, 0), (0, W, 0)])


def far_wall_mesh(scene: CaseScene):
    """The side wall at y = width, the one the oblique view looks at."""
    L, W, H = scene.length, scene.width, scene.height
    return _quad([(0, W, 0), (L, W, 0), (L, W, H), (0, W, H)])


def outline_mesh(scene: CaseScene):
    import pyvista as pv

    box = pv.Box(bounds=(0.0, scene.length, 0.0, scene.width, 0.0, scene.height))
    return box.extract_all_edges()


def barrier_polydata(scene: CaseScene):
    import pyvista as pv

    if scene.barrier_points is None:
        return None
    tris = np.asarray(scene.barrier_triangles, np.int64)
    faces = np.column_stack([np.full(len(tris), 3, np.int64), tris]).ravel()
    return pv.PolyData(np.asarray(scene.barrier_points, float), faces)
