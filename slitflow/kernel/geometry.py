"""Contact detection: spheres against spheres, planes and triangles.

Each function returns the vector ``delta`` from the nearest point of the other body to the
sphere centre; ``en = delta / |delta|`` points from the other body to the sphere (LIGGGHTS'
convention) and the overlap is ``r_i + r_j - |delta|`` or, for walls, ``r_i - |delta|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def sphere_pairs(x, radius):
    """Indices ``(i, j)`` (i < j) of every overlapping pair, by brute force (small systems).

    LIGGGHTS counts a pair as touching when ``|x_i - x_j| < r_i + r_j`` strictly."""
    x = np.asarray(x, float)
    n = len(x)
    i, j = np.triu_indices(n, k=1)
    d = x[i] - x[j]
    touch = np.einsum("ij,ij->i", d, d) < (radius[i] + radius[j]) ** 2
    return i[touch], j[touch]


@dataclass(frozen=True)
class Plane:
    """An infinite plane through ``point`` with unit ``normal`` (LIGGGHTS ``primitive ... zplane``
    and friends). Spheres on either side are repelled from it."""

    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def delta(self, x):
        n = np.asarray(self.normal, float)
        n = n / np.linalg.norm(n)
        s = (np.asarray(x, float) - np.asarray(self.point, float)) @ n
        return s[:, None] * n[None, :]


@dataclass(frozen=True)
class Triangle:
    """One STL facet with vertices ``a``, ``b``, ``c``; the nearest point may lie on its face,
    an edge or a vertex (Ericson 2005, *Real-Time Collision Detection*, Sect. 5.1.5)."""

    a: tuple[float, float, float]
    b: tuple[float, float, float]
    c: tuple[float, float, float]

    def delta(self, x):
        return np.asarray(x, float) - closest_point_on_triangle(x, self.a, self.b, self.c)


def closest_point_on_triangle(p, a, b, c):
    """Nearest point of triangle ``abc`` to each row of ``p`` (Voronoi-region test, Ericson)."""
    p = np.atleast_2d(np.asarray(p, float))
    a, b, c = (np.asarray(v, float) for v in (a, b, c))
    ab, ac = b - a, c - a
    ap = p - a
    d1, d2 = ap @ ab, ap @ ac
    bp = p - b
    d3, d4 = bp @ ab, bp @ ac
    cp = p - c
    d5, d6 = cp @ ab, cp @ ac
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    out = np.empty_like(p)
    done = np.zeros(len(p), bool)

    def put(mask, value):
        nonlocal done
        m = mask & ~done
        out[m] = value[m] if np.ndim(value) == 2 else value
        done |= m

    put((d1 <= 0) & (d2 <= 0), a)
    put((d3 >= 0) & (d4 <= d3), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = d1 / (d1 - d3)
        put((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + v[:, None] * ab)
        put((d6 >= 0) & (d5 <= d6), c)
        w = d2 / (d2 - d6)
        put((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + w[:, None] * ac)
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        put((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), b + w[:, None] * (c - b))
        denom = 1.0 / (va + vb + vc)
        v = vb * denom
        w = vc * denom
        put(np.ones(len(p), bool), a + v[:, None] * ab + w[:, None] * ac)
    return out
