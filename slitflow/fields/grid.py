"""The regular grid the fields live on: resolved axes with cells, averaged axes with one slab.

A grid resolves some of x, y, z (``dims``, e.g. ``"xz"``) into cells of equal size and averages
over the others: the fields are then means over the averaging range of those axes (by default
the channel's whole extent), as in MercuryCG's ``XZ`` coarse-graining. Cells tile the chosen
range exactly: ``n`` cells of size ``range / n`` per resolved axis (``--n``), or as many as
needed for cells no larger than ``--cell``.

Arrays on the grid are indexed ``[ix, iy, iz]`` with length 1 on an averaged axis; the writers
reorder them to CF's ``(time, z, y, x)`` and drop the averaged axes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from slitflow.fields.errors import FieldsError

__all__ = ["AXES", "Grid", "make_grid", "parse_dims"]

AXES = "xyz"


def parse_dims(text: str) -> str:
    """``"xz"`` -> ``"xz"``; the resolved axes in x, y, z order, each at most once."""
    t = (text or "").strip().lower()
    if not t or any(c not in AXES for c in t) or len(set(t)) != len(t):
        raise FieldsError(f"--dims {text!r}: give the resolved axes, a non-empty subset of "
                          f"x, y, z (x, z, xz, xyz, ...)")
    return "".join(c for c in AXES if c in t)


@dataclass(frozen=True)
class Grid:
    """Cells on the resolved axes, one slab on the others.

    Attributes
    ----------
    dims:
        The resolved axes in x, y, z order.
    lo, hi:
        ``(3,)`` the grid's range per axis [m] (on an averaged axis: the averaging range).
    n:
        ``(3,)`` cells per axis (1 on an averaged axis).
    """

    dims: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    n: tuple[int, int, int]

    @property
    def resolved(self) -> list[int]:
        """Axis numbers (0, 1, 2) of the resolved axes."""
        return [AXES.index(c) for c in self.dims]

    @property
    def averaged(self) -> list[int]:
        return [a for a in range(3) if AXES[a] not in self.dims]

    @property
    def cell(self) -> np.ndarray:
        """``(3,)`` cell size per axis [m] (the averaging range on an averaged axis)."""
        return (np.asarray(self.hi) - np.asarray(self.lo)) / np.asarray(self.n)

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(self.n)

    @property
    def size(self) -> int:
        return int(np.prod(self.n))

    @property
    def cell_volume(self) -> float:
        """Volume of one cell, the averaged axes' ranges included [m^3]."""
        return float(np.prod(self.cell))

    @property
    def averaged_extent(self) -> float:
        """Product of the averaging ranges [m^(3-d)] (1 when every axis is resolved)."""
        return float(np.prod([self.cell[a] for a in self.averaged])) if self.averaged else 1.0

    def centres(self, axis: int) -> np.ndarray:
        """Cell centres along ``axis`` [m]."""
        return self.lo[axis] + (np.arange(self.n[axis]) + 0.5) * self.cell[axis]

    def edges(self, axis: int) -> np.ndarray:
        return self.lo[axis] + np.arange(self.n[axis] + 1) * self.cell[axis]

    def centre_points(self) -> np.ndarray:
        """``(size, 3)`` cell centres in ``[ix, iy, iz]`` order (averaged axes: the slab's
        middle)."""
        mesh = np.meshgrid(*(self.centres(a) for a in range(3)), indexing="ij")
        return np.column_stack([m.ravel() for m in mesh])


def _per_axis(values: Sequence[float] | None, dims: str, option: str) -> list[float] | None:
    if values is None:
        return None
    vals = list(values)
    if len(vals) == 1:
        vals = vals * len(dims)
    if len(vals) != len(dims):
        raise FieldsError(f"{option}: give one value, or one per resolved axis ({len(dims)} "
                          f"for --dims {dims}), not {len(values)}")
    return vals


def make_grid(dims: str, box: np.ndarray, *, cell: Sequence[float] | None = None,
              n: Sequence[int] | None = None,
              ranges: dict[str, tuple[float, float]] | None = None,
              default_cell: float) -> Grid:
    """The grid over ``box`` (``(3, 2)`` the domain's lo, hi per axis), clipped to ``ranges``.

    ``cell`` (one size or one per resolved axis) or ``n`` (one count or one per resolved axis)
    set the resolution; neither: cells of ``default_cell``. A range that leaves no part of the
    domain on an axis is a :class:`FieldsError` naming the option (``--x``, ``--y``, ``--z``).
    """
    if cell is not None and n is not None:
        raise FieldsError("--cell and --n: give one of them, not both")
    box = np.asarray(box, dtype=float)
    lo, hi = box[:, 0].copy(), box[:, 1].copy()
    for name, (a, b) in (ranges or {}).items():
        k = AXES.index(name)
        if not (math.isfinite(a) and math.isfinite(b)) or b <= a:
            raise FieldsError(f"--{name} {a:g} {b:g}: give LOW HIGH with LOW < HIGH [m]")
        lo_k, hi_k = max(lo[k], a), min(hi[k], b)
        if hi_k <= lo_k:
            raise FieldsError(f"--{name} {a:g} {b:g}: no cell in the domain, whose {name} "
                              f"runs from {box[k, 0]:g} to {box[k, 1]:g} m")
        lo[k], hi[k] = lo_k, hi_k
    counts = [1, 1, 1]
    cells = _per_axis(cell, dims, "--cell")
    ns = _per_axis(n, dims, "--n")
    for j, c in enumerate(dims):
        k = AXES.index(c)
        extent = hi[k] - lo[k]
        if ns is not None:
            if int(ns[j]) != ns[j] or ns[j] < 1:
                raise FieldsError(f"--n {ns[j]}: cells per axis must be a whole number >= 1")
            counts[k] = int(ns[j])
        else:
            size = default_cell if cells is None else float(cells[j])
            if not (math.isfinite(size) and size > 0.0):
                raise FieldsError(f"--cell {size:g}: a cell size must be > 0 [m]")
            counts[k] = max(1, math.ceil(extent / size - 1e-9))
    if int(np.prod(counts)) > 200_000_000:
        raise FieldsError(f"--cell/--n: {int(np.prod(counts))} cells; at most 2e8 are allowed")
    return Grid(dims, tuple(float(v) for v in lo), tuple(float(v) for v in hi), tuple(counts))
