"""Quantities extracted from trajectories (LIGGGHTS dump or kernel frames, same layout)."""

from __future__ import annotations

import numpy as np


def overlap(traj, radius: float, pair: bool) -> np.ndarray:
    """Overlap of atoms 0-1 (``pair``) or of atom 0 with the floor z = 0."""
    x = traj["x"]
    if pair:
        return 2.0 * radius - np.linalg.norm(x[:, 0] - x[:, 1], axis=1)
    return radius - x[:, 0, 2]


def contact_window(t, ov):
    """Start and end times of the first contact (overlap > 0), linearly interpolated."""
    pos = ov > 0
    if not pos.any():
        return np.nan, np.nan
    k0 = int(np.argmax(pos))
    rest = np.nonzero(~pos[k0:])[0]
    if len(rest) == 0:
        return np.nan, np.nan
    k1 = k0 + int(rest[0])

    def cross(a, b):
        return t[a] + (t[b] - t[a]) * (0.0 - ov[a]) / (ov[b] - ov[a])

    t0 = cross(k0 - 1, k0) if k0 > 0 else t[0]
    return t0, cross(k1 - 1, k1)


def impact(traj, radius: float, pair: bool) -> dict[str, float]:
    """Max overlap, max contact force, contact duration and normal restitution of one impact."""
    ov = overlap(traj, radius, pair)
    t0, t1 = contact_window(traj["t"], ov)
    f = np.linalg.norm(traj["f"][:, 0], axis=1)
    if pair:
        n = traj["x"][0, 0] - traj["x"][0, 1]
        n = n / np.linalg.norm(n)
        vrel = (traj["v"][:, 0] - traj["v"][:, 1]) @ n
    else:
        vrel = traj["v"][:, 0, 2]
    return {"max_overlap": float(ov.max()), "max_force": float(f.max()),
            "contact_time": float(t1 - t0), "restitution": float(-vrel[-1] / vrel[0])}


def first_crossing(t, y, level=0.0) -> float:
    """First time ``y`` falls to ``level`` (linear interpolation); nan if never."""
    below = np.nonzero(y <= level)[0]
    if len(below) == 0:
        return np.nan
    k = int(below[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (y[k - 1] - level) / (y[k - 1] - y[k]))


def slope(t, y, t_from, t_to) -> float:
    """Least-squares slope of ``y(t)`` on ``[t_from, t_to]``."""
    m = (t >= t_from) & (t <= t_to)
    return float(np.polyfit(t[m], y[m], 1)[0])
