"""The walls a kernel must not reach through: the domain's box and the barrier with its openings.

Why mirror and then normalise: a grain next to the bed, a side wall or the barrier would put
part of its kernel outside the flow. MercuryCG and Weinhart et al. (2012) let it leak (the
fields then halve at a wall); renormalising each grain's kernel over the flow keeps the mass
but not a uniform field (a uniform packing reads ln 2 = 69 % of itself at a wall under a
renormalised Gaussian, and more than itself a kernel width further in). The image method
reflects what would leave back in: a uniform field stays uniform up to the wall and the mass
stays in. So
:mod:`slitflow.fields.spread` mirrors each kernel in the box's walls (images of images in the
corners) and in the barrier's face on the grain's side (:meth:`Domain.barrier_image`, only
where the reflected line meets solid barrier), hides the cells the barrier stands in front of
(:meth:`Domain.visible`), and then normalises each grain's weights on the grid, which takes up
what the images miss (a slit's edges, the cells' discreteness) (``docs/fields.md``).

The barrier is a slab ``x0 <= x <= x1`` (``x1 = x0`` for a thin plate) over the channel's
width and height with rectangular openings (slits run the full height). A segment from a grain
to a cell is blocked when it crosses the slab's mid-plane outside every opening. On an averaged
axis the segment keeps the grain's coordinate (the grid cannot tell where across that axis the
cell is), so with ``--dims xz`` a grain passes its kernel through a slit exactly when its own y
lies inside the slit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slitflow.folders.derived import BarrierRecord

__all__ = ["Barrier", "Domain", "barrier_from_case"]


@dataclass(frozen=True)
class Barrier:
    """The barrier's slab and its openings ``(y_low, y_high, z_low, z_high)`` [m]."""

    x0: float
    x1: float
    openings: tuple[tuple[float, float, float, float], ...] = ()

    @property
    def mid(self) -> float:
        return 0.5 * (self.x0 + self.x1)

    def in_opening(self, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        ok = np.zeros(np.broadcast_shapes(np.shape(y), np.shape(z)), dtype=bool)
        for y0, y1, z0, z1 in self.openings:
            ok |= (y >= y0) & (y <= y1) & (z >= z0) & (z <= z1)
        return ok


def barrier_from_case(derived_barrier: BarrierRecord | None, height: float) -> Barrier | None:
    """The barrier of ``case.json: derived.barrier`` (slits span the full ``height``); None
    for a case.json without one."""
    if derived_barrier is None or derived_barrier.x is None:
        return None
    x0 = float(derived_barrier.x)
    x1 = x0 + float(derived_barrier.thickness or 0.0)
    if derived_barrier.openings:
        ops = tuple(tuple(float(v) for v in o) for o in derived_barrier.openings)
    else:
        ops = tuple((float(a), float(b), 0.0, float(height)) for a, b in derived_barrier.slits)
    return Barrier(x0, x1, ops)


@dataclass(frozen=True)
class Domain:
    """The space the grains may occupy: the box ``lo..hi`` less the barrier's solid."""

    lo: np.ndarray
    hi: np.ndarray
    barrier: Barrier | None = None

    def inside(self, p: np.ndarray) -> np.ndarray:
        """Which points ``(..., 3)`` lie in the domain (box, not in the barrier's solid)."""
        ok = np.all((p >= self.lo) & (p <= self.hi), axis=-1)
        b = self.barrier
        if b is not None and b.x1 > b.x0:
            solid = (p[..., 0] > b.x0) & (p[..., 0] < b.x1)
            ok &= ~solid | b.in_opening(p[..., 1], p[..., 2])
        return ok

    def near_barrier(self, x: np.ndarray, reach: float) -> np.ndarray:
        """Which x lie within ``reach`` of the barrier's slab (their kernel may cross it)."""
        b = self.barrier
        if b is None:
            return np.zeros(np.shape(x), dtype=bool)
        return (x > b.x0 - reach) & (x < b.x1 + reach)

    def barrier_image(self, p: np.ndarray, cx: np.ndarray, cy: np.ndarray, cz: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """The point's mirror image in the barrier face on its side, and where it counts.

        A point upstream of the slab's middle is mirrored in the upstream face ``x0``, one
        downstream in ``x1``. The image's kernel reaches a cell on the point's side where the
        straight line from the image to the cell meets the face on solid barrier (where it
        meets an opening, the point's own kernel passes through instead). Returns the image's
        x ``(C, 1, 1, 1)`` and the mask, broadcast like :meth:`visible`.
        """
        bar = self.barrier
        px, py, pz = (p[:, k].reshape(-1, 1, 1, 1) for k in range(3))
        up = px < bar.mid
        face = np.where(up, bar.x0, bar.x1)
        ix = 2.0 * face - px
        side = np.where(up, cx <= bar.x0, cx >= bar.x1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(cx != ix, (face - ix) / (cx - ix), 0.0)
        y = py + t * (cy - py)
        z = pz + t * (cz - pz)
        return ix, side & ~bar.in_opening(y, z)

    def visible(self, p: np.ndarray, cx: np.ndarray, cy: np.ndarray, cz: np.ndarray
                ) -> np.ndarray:
        """Which cells a point sees past the barrier: not in its solid, and not behind it
        except through an opening.

        ``p`` is ``(C, 3)``; ``cx, cy, cz`` are the cell-centre coordinates broadcastable to
        ``(C, mx, my, mz)`` (``(C, mx, 1, 1)``, ``(C, 1, my, 1)``, ...), so the test never
        builds a ``(C, cells, 3)`` array. The segment from the point to a cell crosses the
        slab's mid-plane at ``t = (xm - px) / (cx - px)``; it is blocked there unless the
        crossing point lies in an opening.
        """
        bar = self.barrier
        shape = np.broadcast_shapes(cx.shape, cy.shape, cz.shape)
        if bar is None:
            return np.ones(shape, dtype=bool)
        px, py, pz = (p[:, k].reshape(-1, 1, 1, 1) for k in range(3))
        ok = np.ones(shape, dtype=bool)
        if bar.x1 > bar.x0:
            ok &= ~((cx > bar.x0) & (cx < bar.x1)) | bar.in_opening(cy, cz)
        xm = bar.mid
        da, db = px - xm, cx - xm
        cross = (da * db) < 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(cross, da / (da - db), 0.0)
        y = py + t * (cy - py)
        z = pz + t * (cz - pz)
        return ok & ~(cross & ~bar.in_opening(y, z))
