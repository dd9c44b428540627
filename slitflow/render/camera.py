"""The one camera of every 3-D picture, and the two cameras of a study's pictures.

:class:`Camera` is a perspective camera as VTK defines it (position, focal point, view up,
vertical view angle). The report's pictures (:mod:`slitflow.render.picture`, VTK through
pyvista) and the ParaView state (:mod:`slitflow.render.paraview.state`) both place it, and it
converts to and from each renderer's form (:meth:`Camera.to_pyvista`,
:meth:`Camera.to_paraview` / :meth:`Camera.from_paraview`), so a caller knows where every
point lands in a picture either renderer drew (:meth:`Camera.project`, used by the tests).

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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from slitflow.physics import GRAVITY
from slitflow.render.scene import CaseScene

__all__ = ["VIEW_ANGLE", "Camera", "StudyCameras", "study_cameras"]

#: Vertical view angle [deg] of every camera (ParaView's and VTK's default).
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

#: ParaView's render-view properties of a camera, by :class:`Camera` field.
_PARAVIEW = {"position": "CameraPosition", "focal_point": "CameraFocalPoint",
             "view_up": "CameraViewUp", "view_angle": "CameraViewAngle"}


def _vec(v) -> tuple[float, float, float]:
    x, y, z = (float(c) for c in v)
    return (x, y, z)


@dataclass(frozen=True)
class Camera:
    """A perspective camera as VTK and ParaView define it.

    Parameters
    ----------
    position : tuple of float
        The eye [m], in the case's frame (x down the channel, y across, z normal to the bed).
    focal_point : tuple of float
        The point looked at [m]; it lands at the picture's centre.
    view_up : tuple of float
        The direction that points up in the picture (need not be orthogonal to the view).
    view_angle : float
        Vertical view angle [deg].

    Notes
    -----
    One class for both renderers, so that a ParaView screenshot and a report picture of the
    same camera put every point at the same pixel, and a test can check a picture pixel by
    pixel against the points it should show.

    Examples
    --------
    >>> cam = Camera((0.0, 0.0, 10.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    >>> px, depth = cam.project([(0.0, 0.0, 0.0)], 200, 100)
    >>> px.tolist(), depth.tolist()
    ([[100.0, 50.0]], [10.0])
    >>> Camera.from_paraview(cam.to_paraview()) == cam
    True
    """

    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    view_up: tuple[float, float, float]
    view_angle: float = VIEW_ANGLE

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit vectors right, up (``view_up`` made orthogonal to the view) and forward."""
        fwd = np.subtract(self.focal_point, self.position, dtype=float)
        fwd /= np.linalg.norm(fwd)
        up = np.asarray(self.view_up, dtype=float)
        up = up - fwd * (up @ fwd)
        up /= np.linalg.norm(up)
        return np.cross(fwd, up), up, fwd

    def project(self, points, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """Where points land in a picture of ``width`` x ``height`` pixels.

        Parameters
        ----------
        points : array_like, shape (n, 3)
            World points [m].
        width, height : int
            Picture size [px].

        Returns
        -------
        px : ndarray, shape (n, 2)
            Pixel column and row of each point (row 0 at the top).
        depth : ndarray, shape (n,)
            Distance of each point in front of the camera along the view [m].
        """
        right, up, fwd = self.axes()
        rel = np.atleast_2d(np.asarray(points, dtype=float)) - np.asarray(self.position)
        depth = rel @ fwd
        t = math.tan(math.radians(self.view_angle) / 2)
        ndc_x = (rel @ right) / (depth * t * width / height)
        ndc_y = (rel @ up) / (depth * t)
        px = np.column_stack([(ndc_x + 1) * width / 2, (1 - ndc_y) * height / 2])
        return px, depth

    def pixel_radius(self, radius, depth, height: int) -> np.ndarray:
        """On-screen radius [px] of spheres of ``radius`` [m] at ``depth`` [m] in a picture
        ``height`` pixels high."""
        t = math.tan(math.radians(self.view_angle) / 2)
        return np.asarray(radius, dtype=float) / (np.asarray(depth) * t) * height / 2

    @classmethod
    def fit(cls, points, focal, direction, up, aspect: float, *,
            view_angle: float = VIEW_ANGLE, fill: float = 1.0, margin: float = 0.0) -> Camera:
        """The camera on the ray ``focal + s * direction`` that looks at ``focal`` and holds
        every one of ``points`` in its picture.

        Parameters
        ----------
        points : array_like, shape (n, 3)
            What must be seen [m] (e.g. the corners of a box).
        focal : array_like, shape (3,)
            The point looked at [m].
        direction : array_like, shape (3,)
            From the focal point towards the camera (any length).
        up : array_like, shape (3,)
            Up in the picture; the camera's ``view_up`` is it made orthogonal to the view.
        aspect : float
            Picture width / height.
        view_angle : float
            Vertical view angle [deg].
        fill : float
            The points land within this fraction of the picture's half-sizes.
        margin : float
            The distance found is lengthened by this fraction (room around the points).

        Returns
        -------
        Camera
            At the smallest distance ``s`` that holds every point, times ``1 + margin``.

        Examples
        --------
        >>> box = [(x, y, 0.0) for x in (-1.0, 1.0) for y in (-1.0, 1.0)]
        >>> cam = Camera.fit(box, (0, 0, 0), (0, 0, 1), (0, 1, 0), 1.0)
        >>> px, _ = cam.project(box, 100, 100)
        >>> float(px.min()), float(px.max())
        (0.0, 100.0)
        """
        focal = np.asarray(focal, dtype=float)
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        forward = -d
        u = np.asarray(up, dtype=float)
        u = u - np.dot(u, forward) * forward
        u /= np.linalg.norm(u)
        right = np.cross(forward, u)
        rel = np.asarray(points, dtype=float) - focal
        depth = rel @ forward
        t = math.tan(math.radians(view_angle) / 2) * fill
        need = np.maximum(np.abs(rel @ u) / t, np.abs(rel @ right) / (aspect * t)) - depth
        dist = float(need.max()) * (1 + margin)
        return cls(_vec(focal + dist * d), _vec(focal), _vec(u), float(view_angle))

    def to_pyvista(self) -> list[tuple[float, float, float]]:
        """pyvista's ``camera_position``: ``[position, focal_point, view_up]`` (the view
        angle is set on ``plotter.camera.view_angle``)."""
        return [self.position, self.focal_point, self.view_up]

    def to_paraview(self) -> dict:
        """The camera as ParaView's render-view properties (``CameraPosition``, ...), plain
        lists and floats, for a state to apply with ``setattr(view, name, value)``."""
        out: dict = {"CameraParallelProjection": 0}
        out.update({_PARAVIEW[k]: [float(v) for v in getattr(self, k)]
                    for k in ("position", "focal_point", "view_up")})
        out["CameraViewAngle"] = float(self.view_angle)
        return out

    @classmethod
    def from_paraview(cls, props: Mapping) -> Camera:
        """The camera of ParaView's render-view properties (a view, or the mapping
        :meth:`to_paraview` and the screenshot script write); a parallel projection is a
        ``ValueError``, because :meth:`project` is a perspective projection."""
        get = props.get if isinstance(props, Mapping) else lambda k, d=None: getattr(props, k, d)
        if get("CameraParallelProjection", 0):
            raise ValueError("a parallel-projection ParaView camera is not a perspective Camera")
        return cls(_vec(get("CameraPosition")), _vec(get("CameraFocalPoint")),
                   _vec(get("CameraViewUp")), float(get("CameraViewAngle", VIEW_ANGLE)))


@dataclass(frozen=True)
class StudyCameras:
    """The two cameras and the colour scale every picture of one study shares."""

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


def _speed_scale(scenes: Sequence[CaseScene]) -> float:
    """Top of the colour scale [m/s]: the frictionless speed of the block's centre at the
    barrier on the steepest slope, sqrt(2 g drop), rounded up."""
    v = 0.0
    for s in scenes:
        centre = 0.5 * (s.block_back + s.block_front)
        drop = max(0.0, s.barrier_x - centre) * math.sin(math.radians(s.slope))
        v = max(v, math.sqrt(2 * GRAVITY * drop))
    return _nice_ceiling(v)


def study_cameras(scenes: Sequence[CaseScene], aspect: float) -> StudyCameras:
    """The cameras of a study.

    Parameters
    ----------
    scenes : sequence of CaseScene
        The study's cases (:func:`slitflow.render.scene.case_scene`).
    aspect : float
        Picture width / height.

    Returns
    -------
    StudyCameras
        The oblique and the slit camera, the speed scale [m/s] and the x limits of the slit
        view [m].
    """
    if not scenes:
        raise ValueError("no case to place a camera for")
    x_lo = min(s.block_back for s in scenes)
    x_bar = min(s.barrier_x for s in scenes)
    x_end = max(s.barrier_end for s in scenes)
    width = max(s.width for s in scenes)
    height = max(s.height for s in scenes)
    x_hi = min(max(s.length for s in scenes), x_end + 0.15 * (x_end - x_lo))
    up = (0.0, 0.0, 1.0)

    box = np.array([(x, y, z) for x in (x_lo, x_hi) for y in (0, width) for z in (0, height)],
                   float)
    oblique = Camera.fit(box, box.mean(axis=0), OBLIQUE_DIRECTION, up, aspect, margin=MARGIN)
    face = np.array([(x_bar, y, z) for y in (0, width) for z in (0, height)], float)
    slit = Camera.fit(face, (x_bar, width / 2, height / 2), (1.0, 0.0, 0.0), up, aspect,
                      margin=SLIT_MARGIN)
    return StudyCameras(oblique, slit, _speed_scale(scenes), x_end, x_bar)
