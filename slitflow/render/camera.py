"""The two cameras of a study's pictures, computed from the channel geometry alone.

Every case of a study is drawn with the same cameras and the same speed scale, so that pictures
of its cases compare side by side; nothing here looks at the grains.

* **oblique**: from upstream, from the side (y < 0) and above, looking at the stretch from the
  back of the released block to a little past the barrier; the whole stretch (bed to channel
  height) fits the picture.
* **slit**: from downstream on the channel's centre line at half the channel height, looking
  up the channel at the barrier, whose whole face fits the picture; the arch stands in the slit.

The speed scale runs from 0 to the frictionless speed reached at the barrier by the block's
centre on the steepest slope of the study, sqrt(2 g (x_bar - x_block) sin(theta)), rounded up
to 1, 2, 2.5 or 5 times a power of ten: no grain of a real flow exceeds it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from slitflow.render.scene import CaseScene

__all__ = ["Camera", "StudyCameras", "study_cameras"]

G = 9.81
#: Vertical view angle [deg] of both cameras.
VIEW_ANGLE = 30.0
#: Direction from the focal point to the oblique camera (upstream, y < 0, above).
OBLIQUE_DIRECTION = (-0.45, -1.0, 0.85)
#: Extra room around what a camera must hold (fraction of the fitting distance): the slit
#: view leaves room for the time label and the colour bar beside the barrier.
MARGIN = 0.04
SLIT_MARGIN = 0.3
#: The slit view draws the grains this many grain diameters upstream of the barrier and in
#: the slit (those farther upstream are hidden behind them).
SLIT_DEPTH_D = 4.0


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    view_up: tuple[float, float, float]
    view_angle: float = VIEW_ANGLE

    def as_pyvista(self) -> list[tuple[float, float, float]]:
        return [self.position, self.focal_point, self.view_up]


@dataclass(frozen=True)
class StudyCameras:
    oblique: Camera
    slit: Camera
    speed_max: float  # top of the colour scale [m/s]
    slit_x_max: float  # the slit view draws the grains that reach upstream of this x [m]
    barrier_x: float  # the upstream face of the first barrier of the study [m]


def _nice_ceiling(v: float) -> float:
    if not v > 0:
        return 1.0
    p = 10.0 ** math.floor(math.log10(v))
    return next(m * p for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * p >= v * (1 - 1e-12))


def fit_distance(corners: np.ndarray, focal: np.ndarray, direction: np.ndarray,
                 up: np.ndarray, aspect: float, view_angle: float = VIEW_ANGLE,
                 margin: float = MARGIN) -> float:
    """The distance from ``focal`` along ``direction`` at which a perspective camera looking at
    ``focal`` sees every point of ``corners`` inside its picture (``aspect`` = width/height)."""
    d = direction / np.linalg.norm(direction)
    forward = -d
    u = up - np.dot(up, forward) * forward
    u /= np.linalg.norm(u)
    right = np.cross(forward, u)
    rel = corners - focal
    depth = rel @ forward
    t = math.tan(math.radians(view_angle) / 2)
    need = np.maximum(np.abs(rel @ u) / t, np.abs(rel @ right) / (aspect * t)) - depth
    return float(need.max()) * (1 + margin)


def study_cameras(scenes: Sequence[CaseScene], aspect: float) -> StudyCameras:
    """The cameras of a study whose cases are ``scenes`` (pictures ``aspect`` = width/height)."""
    if not scenes:
        raise ValueError("no case to place a camera for")
    x_lo = min(s.block_back for s in scenes)
    x_bar = min(s.barrier_x for s in scenes)
    x_end = max(s.barrier_end for s in scenes)
    width = max(s.width for s in scenes)
    height = max(s.height for s in scenes)
    x_hi = min(max(s.length for s in scenes), x_end + 0.15 * (x_end - x_lo))
    up = np.array([0.0, 0.0, 1.0])

    box = np.array([(x, y, z) for x in (x_lo, x_hi) for y in (0, width) for z in (0, height)],
                   float)
    focal = box.mean(axis=0)
    d = np.asarray(OBLIQUE_DIRECTION, float)
    d /= np.linalg.norm(d)
    dist = fit_distance(box, focal, d, up, aspect)
    oblique = Camera(tuple(focal + dist * d), tuple(focal), tuple(up))

    face = np.array([(x_bar, y, z) for y in (0, width) for z in (0, height)], float)
    sfocal = np.array([x_bar, width / 2, height / 2])
    sd = np.array([1.0, 0.0, 0.0])
    sdist = fit_distance(face, sfocal, sd, up, aspect, margin=SLIT_MARGIN)
    slit = Camera(tuple(sfocal + sdist * sd), tuple(sfocal), tuple(up))

    v = 0.0
    for s in scenes:
        centre = 0.5 * (s.block_back + s.block_front)
        drop = max(0.0, s.barrier_x - centre) * math.sin(math.radians(s.slope))
        v = max(v, math.sqrt(2 * G * drop))
    return StudyCameras(oblique, slit, _nice_ceiling(v), x_end, x_bar)
