"""Column names of a frame: repeated names, and positions from scaled or unwrapped coordinates.

Why here and not in the parser: the numeric block is parsed as written (every column, the fast
path needs the exact count); this module then decides what the caller sees, the same way for
every reader.

* A ``dump custom`` line may list a column twice (LIGGGHTS' own tutorials write
  ``id type type x y z ...``); LIGGGHTS then writes the same value twice. The first one is kept
  and the repeats are dropped, and the reader says so once (:func:`dedupe`).
* ``xs ys zs`` (``dump atom``'s default, box fractions), ``xu yu zu`` (unwrapped) and
  ``xsu ysu zsu`` become ``x y z`` with the frame's box (:func:`positions`), so every writer and
  metric finds positions under one name. The original columns stay.
"""

from __future__ import annotations

import numpy as np

__all__ = ["dedupe", "positions"]


def dedupe(names: list[str]) -> tuple[list[int], list[str]]:
    """Indices of the first occurrence of each name, and the names that were repeated."""
    seen: dict[str, int] = {}
    repeated: list[str] = []
    for j, n in enumerate(names):
        if n in seen:
            if n not in repeated:
                repeated.append(n)
        else:
            seen[n] = j
    return list(seen.values()), repeated


def _box_frame(box: np.ndarray, tilt: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Origin and edge lengths of the (possibly triclinic) box from a dump's bounding box."""
    lo, hi = box[:, 0].astype(float).copy(), box[:, 1].astype(float).copy()
    if tilt is not None:
        xy, xz, yz = (float(t) for t in tilt)
        lo[0] -= min(0.0, xy, xz, xy + xz)
        hi[0] -= max(0.0, xy, xz, xy + xz)
        lo[1] -= min(0.0, yz)
        hi[1] -= max(0.0, yz)
    return lo, hi - lo


def positions(cols: dict[str, np.ndarray], box: np.ndarray, tilt: np.ndarray | None
              ) -> dict[str, np.ndarray]:
    """``cols`` with ``x y z`` added from ``xu``/``xs``/``xsu`` when the file has no ``x y z``.

    Scaled coordinates need the box; a frame without ``BOX BOUNDS`` keeps only its ``xs``.
    """
    if all(c in cols for c in "xyz"):
        return cols
    out = dict(cols)
    if all(f"{c}u" in cols for c in "xyz"):
        for c in "xyz":
            out[c] = np.asarray(cols[f"{c}u"], dtype=float)
        return out
    for suffix in ("s", "su"):
        names = [f"{c}{suffix}" for c in "xyz"]
        if all(n in cols for n in names) and np.all(np.isfinite(box)):
            lo, length = _box_frame(box, tilt)
            s = [np.asarray(cols[n], dtype=float) for n in names]
            x = lo[0] + s[0] * length[0]
            y = lo[1] + s[1] * length[1]
            z = lo[2] + s[2] * length[2]
            if tilt is not None:
                x = x + s[1] * float(tilt[0]) + s[2] * float(tilt[1])
                y = y + s[2] * float(tilt[2])
            out.update(x=x, y=y, z=z)
            return out
    return out
