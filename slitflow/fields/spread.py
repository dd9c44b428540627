"""Kernel sums on the grid: every point's values spread over the cells it can see, normalised.

``spread(points, values, ...)`` returns, for every quantity ``q``, the field
``F_q(cell) = sum_i values[i, q] * psi_i(cell)`` with ``psi_i`` point ``i``'s kernel sampled at
the cell centres, mirrored in the walls, hidden behind the barrier and normalised over the
cells it can see (:mod:`slitflow.fields.boundary`): ``sum_cells psi_i * cell_volume = 1``.
The grid integral of every field therefore equals the sum of its values exactly (to
rounding), for every kernel, width and grid, next to any wall: this is what makes the mass and
momentum checks hold to 1e-15 rather than to a discretisation error (Goldhirsch 2010, Granular
Matter 12:239, on why the coarse-grained fields must conserve exactly). A point whose kernel
reaches no cell centre (a kernel narrower than the cells) puts its whole value into its own
cell.

How it is vectorised: each point sees a fixed window of ``m_a`` cells per resolved axis around
it (``m_a = floor(2 c / dx_a) + 1`` for a cutoff ``c``). The grid is padded by a window on every
side, so a point's window is its base cell plus a fixed list of offsets. Points are sorted by
base cell and taken in chunks; a chunk's normalised weights form a sparse matrix (one column
per point, its window's cells as rows: compressed sparse columns without any sorting), and one
sparse-times-dense product sums every quantity of the chunk into the grid
(``scipy.sparse``). The Gaussian is separable, so its weights are outer products of three
short 1-D factors. No Python loop runs over points or cells; the loop over chunks bounds the
memory (about ``chunk_entries`` window entries at a time).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy import sparse

from slitflow.fields.boundary import Domain
from slitflow.fields.grid import Grid
from slitflow.fields.kernels import Kernel

__all__ = ["spread"]


def _expand(a: np.ndarray, axis: int) -> np.ndarray:
    """``(C, m)`` -> ``(C, m, 1, 1)``, ``(C, 1, m, 1)`` or ``(C, 1, 1, m)`` for ``axis``."""
    shape = [a.shape[0], 1, 1, 1]
    shape[1 + axis] = a.shape[1]
    return a.reshape(shape)


class _Layout:
    """The padded grid and the window (one cell on an averaged axis): index arithmetic shared
    by every chunk."""

    def __init__(self, grid: Grid, kernel: Kernel, w: float) -> None:
        self.grid, self.kernel, self.w = grid, kernel, w
        self.res = grid.resolved
        self.cutoff = kernel.cutoff(w)
        self.window = [int(math.floor(2.0 * self.cutoff / grid.cell[a])) + 1
                       if a in self.res else 1 for a in range(3)]
        self.pad = [self.window[a] if a in self.res else 0 for a in range(3)]
        self.shape = tuple(grid.n[a] + 2 * self.pad[a] for a in range(3))
        self.strides = (self.shape[1] * self.shape[2], self.shape[2], 1)
        offs = sum(_expand(np.arange(self.window[a])[None, :] * self.strides[a], a)
                   for a in range(3))
        self.offsets = np.asarray(offs).reshape(-1)
        self.size = int(np.prod(self.shape))
        self.cell_area = float(np.prod(grid.cell[self.res]))  # the resolved cell's measure

    def first(self, p: np.ndarray, a: int) -> np.ndarray:
        """Index of the first window cell of each point along resolved axis ``a``."""
        g = self.grid
        return np.ceil((p[:, a] - g.lo[a]) / g.cell[a] - 0.5
                       - self.cutoff / g.cell[a]).astype(np.int64)

    def reachable(self, p: np.ndarray) -> np.ndarray:
        """Points whose window lies inside the padded grid (the others cannot reach it)."""
        ok = np.ones(len(p), dtype=bool)
        for a in self.res:
            j0 = self.first(p, a)
            ok &= (j0 >= -self.pad[a]) & (j0 + self.window[a] <= self.grid.n[a] + self.pad[a])
        return ok

    def base(self, p: np.ndarray) -> np.ndarray:
        """Padded flat index of each point's first window cell."""
        out = np.zeros(len(p), dtype=np.int64)
        for a in self.res:
            out += (self.first(p, a) + self.pad[a]) * self.strides[a]
        return out

    def own(self, p: np.ndarray) -> np.ndarray:
        """Padded flat index of the cell holding each point."""
        g = self.grid
        out = np.zeros(len(p), dtype=np.int64)
        for a in self.res:
            k = np.floor((p[:, a] - g.lo[a]) / g.cell[a]).astype(np.int64) + self.pad[a]
            out += np.clip(k, 0, self.shape[a] - 1) * self.strides[a]
        return out


def _options(x: np.ndarray, pa: np.ndarray, lo: float, hi: float, reach: float
             ) -> list[np.ndarray]:
    """Squared distances from the window's cells ``x`` ``(C, m)`` to the point and to its
    mirror images in the walls at ``lo`` and ``hi`` (an image only where the point is within
    ``reach`` of that wall; elsewhere its distance is set beyond any cutoff)."""
    far = np.inf
    out = [(x - pa) ** 2]
    for wall, near in ((lo, pa - lo < reach), (hi, hi - pa < reach)):
        out.append(np.where(near, (x + pa - 2.0 * wall) ** 2, far))
    return out


def _weights(p: np.ndarray, lay: _Layout, domain: Domain) -> np.ndarray:
    """``(C, window)`` kernel weights of each point on its window, normalised to
    ``sum * dV = 1`` (rows of points that see no cell stay zero).

    The kernel is mirrored in the box's walls and in the barrier's faces (the image method:
    what would leave the flow is reflected back, so a uniform field stays uniform up to the
    wall and the mass stays in), cut where the barrier hides a cell, and normalised again on
    the grid (which takes up the cells' discreteness and the corners images miss, such as a
    slit's edges). Arrays are kept as broadcast pieces ``(C, m, 1, 1)``, ... until the product
    that makes the ``(C, window)`` weights."""
    g, res, n = lay.grid, lay.res, len(p)
    w, k = lay.w, lay.kernel
    d, c = len(res), lay.cutoff
    coords, opts, inbox = [], {}, {}
    for a in range(3):
        if a not in res:
            coords.append(p[:, a].reshape(-1, 1, 1, 1))
            continue
        x = g.lo[a] + (lay.first(p, a)[:, None] + np.arange(lay.window[a])[None, :]
                       + 0.5) * g.cell[a]
        coords.append(_expand(x, a))
        opts[a] = _options(x, p[:, a:a + 1], domain.lo[a], domain.hi[a], c)
        inbox[a] = ((x >= domain.lo[a]) & (x <= domain.hi[a])).astype(float)
    full = (n, *lay.window)

    if k.separable:  # the images of a box factor: one mirrored 1-D factor per axis
        wgt = 1.0
        for a in res:
            wgt = wgt * _expand(sum(k.factor(o, w) for o in opts[a]) * inbox[a], a)
        wgt = wgt if np.shape(wgt) == full else np.array(np.broadcast_to(wgt, full))
    else:  # radial: each image, and the box's edge, on the rows near its walls only
        wgt = _profile_sub(k, w, d, res, {a: opts[a][0] for a in res})
        walled = np.zeros(n, dtype=bool)
        for combo in itertools.product(range(3), repeat=d):
            if not any(combo):
                continue
            rows = np.ones(n, dtype=bool)
            for a, i in zip(res, combo, strict=True):
                if i:
                    rows &= np.isfinite(opts[a][i][:, 0])
            walled |= rows
            rows = np.flatnonzero(rows)
            if rows.size:
                choice = {a: opts[a][i][rows] for a, i in zip(res, combo, strict=True)}
                wgt[rows] += _profile_sub(k, w, d, res, choice)
        rows = np.flatnonzero(walled)
        if rows.size:
            edge = 1.0
            for a in res:
                edge = edge * _expand(inbox[a][rows], a)
            wgt[rows] *= edge
    near = np.flatnonzero(domain.near_barrier(p[:, 0], c + float(g.cell[res].max())))
    if near.size:
        pn = p[near]
        cx, cy, cz = (q[near] if q.shape[0] == n else q for q in coords)
        wgt[near] *= domain.visible(pn, cx, cy, cz)
        if 0 in res:
            ix, mask = domain.barrier_image(pn, cx, cy, cz)
            sub = {a: [o[near] for o in opts[a]] for a in res}
            sub[0] = [(cx[:, :, 0, 0] - ix[:, :, 0, 0]) ** 2]
            img = 0.0
            for combo in itertools.product(*(range(len(sub[a])) for a in res)):
                img = img + np.broadcast_to(
                    _profile_sub(k, w, d, res, {a: sub[a][i] for a, i in zip(res, combo,
                                                                              strict=True)}),
                    (near.size, *lay.window))
            inb = 1.0
            for a in res:
                inb = inb * _expand(inbox[a][near], a)
            wgt[near] += img * mask * inb
    wgt = wgt.reshape(n, -1)
    total = wgt.sum(axis=1) * lay.cell_area
    wgt /= np.where(total > 0.0, total, 1.0)[:, None]
    return wgt


def _profile_sub(k: Kernel, w: float, d: int, res: list[int], choice: dict) -> np.ndarray:
    """The kernel of one image for a subset of rows (see ``profile`` in :func:`_weights`)."""
    if k.separable:
        out = 1.0
        for a in res:
            out = out * _expand(k.factor(choice[a], w), a)
        return out
    r2 = sum(_expand(choice[a], a) for a in res)
    return k(r2, w, d)


def spread(points: np.ndarray, values: np.ndarray, grid: Grid, kernel: Kernel, w: float,
           domain: Domain, *, chunk_entries: int = 2_000_000) -> np.ndarray:
    """Kernel-weighted sums of ``values`` on ``grid``.

    Parameters
    ----------
    points:
        ``(N, 3)`` positions [m].
    values:
        ``(N, Q)`` what each point carries (a mass, a momentum, a force times a length, ...).
    grid, kernel, w, domain:
        The grid, the kernel and its width [m], the walls (:class:`~slitflow.fields.boundary.
        Domain`).

    Returns
    -------
    numpy.ndarray
        ``(Q, nx, ny, nz)``: ``values`` per unit volume (per cell volume of the grid, the
        averaged axes' ranges included), so that ``field.sum() * grid.cell_volume`` is the
        sum of ``values`` over the points that lie within the averaged axes' ranges.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    values = np.asarray(values, dtype=float)
    values = values.reshape(len(points), values.shape[-1] if values.ndim > 1 else 1)
    nq = values.shape[1]
    lay = _Layout(grid, kernel, w)
    keep = lay.reachable(points)
    for a in grid.averaged:  # an averaged axis counts the points inside its range
        keep &= (points[:, a] >= grid.lo[a]) & (points[:, a] <= grid.hi[a])
    points, values = points[keep], values[keep]
    base = lay.base(points)
    order = np.argsort(base, kind="stable")
    out = np.zeros((lay.size, nq))
    step = max(1, chunk_entries // len(lay.offsets))
    lone = []
    for start in range(0, len(points), step):
        idx = order[start:start + step]
        wgt = _weights(points[idx], lay, domain)
        empty = ~(wgt > 0.0).any(axis=1)
        if empty.any():
            lone.append(idx[empty])
        b = base[idx]
        r0, r1 = int(b.min()), int(b.max()) + int(lay.offsets[-1]) + 1
        kind = np.int32 if max(r1 - r0, wgt.size) < 2**31 else np.int64
        rows = (b - r0).astype(kind)[:, None] + lay.offsets.astype(kind)[None, :]
        mat = sparse.csc_matrix(
            (wgt.ravel(), rows.ravel(), np.arange(0, wgt.size + 1, wgt.shape[1], dtype=kind)),
            shape=(r1 - r0, len(idx)))
        out[r0:r1] += mat @ values[idx]
    if lone:  # a kernel that reaches no cell centre: the whole value into the point's cell
        ids = np.concatenate(lone)
        cells = lay.own(points[ids])
        for q in range(nq):
            out[:, q] += np.bincount(cells, values[ids, q], minlength=lay.size) / float(
                lay.cell_area)
    out = out.T.reshape(nq, *lay.shape)
    crop = tuple(slice(lay.pad[a], lay.pad[a] + grid.n[a]) for a in range(3))
    return out[(slice(None), *crop)] / grid.averaged_extent
