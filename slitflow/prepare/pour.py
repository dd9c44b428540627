"""The poured column of a graded packing: grains of the drawn diameters in random layers.

The monodisperse pour (:func:`slitflow.prepare.packing.poured_positions`) generalised to any
mix of sizes. Each layer is ``LAYER_PITCH`` times its own largest grain thick and every grain
of it lies inside, so grains of two layers never touch whatever their sizes. Within a layer,
disks of the grains' own diameters are placed by random sequential addition (a candidate is
kept when it is at least (D_i + D_j) / 2 from every placed centre and r_i inside the
footprint's faces), larger grains first, because small disks fill the gaps left by large ones
and not the other way round. The grains of a layer are the next ones of the drawn (random)
sequence, up to ``GRADED_FILL`` of the footprint's area (a mix of sizes, placed large first,
packs disks more densely than one size); a grain that finds no room in ``_TRIES`` attempts
moves to the next layer. The layers are thus a random sample of the mix, with no size
segregation beyond a layer.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import cKDTree

from slitflow.prepare.packing import LAYER_JITTER, LAYER_PITCH, footprint

GRADED_FILL = 0.55  # disk area per footprint area a layer is given (what finds no room moves on)

_TRIES = 24  # placement attempts of one grain in one layer
_BATCH = 128  # grains tried at once


def _layer(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray,
           d: np.ndarray) -> np.ndarray:
    """Random sequential addition of disks of diameters ``d`` (in this order) in the box
    lo..hi; returns the centres (nan where a disk found no room).

    Candidates are drawn ``_BATCH`` at a time. A candidate is rejected when it overlaps a disk
    placed before its batch, or an earlier candidate of its batch that was kept: the
    addition is sequential in the order of ``d``, tested a batch at a time with arrays.
    """
    r = 0.5 * d
    out = np.full((len(d), 2), np.nan)
    placed = np.zeros((0, 2))
    placed_r = np.zeros(0)
    pending = np.arange(len(d))
    tries = np.zeros(len(d), dtype=int)
    while len(pending):
        idx = pending[:_BATCH]
        ri = r[idx][:, None]
        cand = rng.uniform(lo + ri, np.maximum(hi - ri, lo + ri))
        ok = np.ones(len(idx), dtype=bool)
        if len(placed):
            near = cKDTree(placed).query_ball_point(cand, r[idx] + placed_r.max())
            counts = np.fromiter(map(len, near), dtype=int, count=len(near))
            if counts.sum():
                a = np.repeat(np.arange(len(idx)), counts)
                nb = np.fromiter(itertools.chain.from_iterable(near), dtype=int,
                                 count=int(counts.sum()))
                d2 = ((placed[nb] - cand[a]) ** 2).sum(axis=1)
                ok[a[d2 < (r[idx[a]] + placed_r[nb]) ** 2]] = False
        keep_arr = _sequential_keep(cand, r[idx], np.flatnonzero(ok))
        out[idx[keep_arr]] = cand[keep_arr]
        placed = np.vstack([placed, cand[keep_arr]])
        placed_r = np.concatenate([placed_r, r[idx[keep_arr]]])
        failed = np.setdiff1d(np.arange(len(idx)), keep_arr)
        tries[idx[failed]] += 1
        retry = idx[failed][tries[idx[failed]] < _TRIES]
        pending = np.concatenate([retry, pending[_BATCH:]])
    return out


def _sequential_keep(cand: np.ndarray, r: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """The candidates ``ok`` (ascending indices into ``cand``) that random sequential addition
    keeps: each unless it overlaps an earlier kept one. One not overlapping any earlier
    candidate is kept outright; the others are decided in order."""
    c, rr = cand[ok], r[ok]
    d2 = ((c[:, None, :] - c[None, :, :]) ** 2).sum(axis=2)
    earlier = np.tril(d2 < (rr[:, None] + rr[None, :]) ** 2, -1)
    kept = ~earlier.any(axis=1)
    for j in np.flatnonzero(~kept):
        kept[j] = not (earlier[j] & kept).any()
    return ok[kept]


def poured_graded(study: dict, seed: int, diameters: np.ndarray) -> tuple[np.ndarray,
                                                                           np.ndarray]:
    """Centres (n x 3) of the grains of ``diameters`` poured above the block's footprint, and
    the order they were placed in (indices into ``diameters``, for their types)."""
    d = np.asarray(diameters, float)
    x0, x1, y0, y1 = footprint(study)
    lo, hi = np.array([x0, y0]), np.array([x1, y1])
    area = (x1 - x0) * (y1 - y0)
    rng = np.random.default_rng(seed)
    queue = list(range(len(d)))
    positions, order = [], []
    bottom = 0.0
    while queue:
        take, cover = [], 0.0
        while queue and cover < GRADED_FILL * area:
            i = queue.pop(0)
            take.append(i)
            cover += 0.25 * np.pi * d[i] ** 2
        take_arr = np.asarray(take)[np.argsort(-d[take], kind="stable")]
        xy = _layer(rng, lo, hi, d[take_arr])
        ok = ~np.isnan(xy[:, 0])
        if not ok.any():
            raise ValueError("a layer of the graded pour holds no grain; the footprint is "
                             "too small for the largest grain")
        d_layer = d[take_arr[ok]]
        top = float(d_layer.max())
        # bottom + r + jitter: every grain between the layer's planes bottom and
        # bottom + LAYER_PITCH x its largest grain (LAYER_JITTER < LAYER_PITCH - 1)
        z = bottom + 0.5 * d_layer + rng.uniform(0.0, LAYER_JITTER * top, len(d_layer))
        positions.append(np.column_stack([xy[ok], z]))
        order.extend(take_arr[ok].tolist())
        queue = take_arr[~ok].tolist() + queue
        bottom += LAYER_PITCH * top
    return np.concatenate(positions), np.asarray(order, dtype=int)
