"""Names and shapes of the ``case.h5`` layout, shared by its writer and its readers.

``docs/hdf5-layout.md`` describes the whole file; :mod:`slitflow.io.h5` summarises it.
"""

from __future__ import annotations

from collections.abc import Sequence

FORMAT = "slitflow-case"
VERSION = 1
#: Column triplets stored as one ``(N, 3)`` dataset.
VECTORS = {
    "position": ("x", "y", "z"),
    "velocity": ("vx", "vy", "vz"),
    "omega": ("omegax", "omegay", "omegaz"),
    "force": ("fx", "fy", "fz"),
    "torque": ("tqx", "tqy", "tqz"),
}
#: Rows buffered before they are written, and read back at a time.
FLUSH_ROWS = 1 << 20
#: Rows per HDF5 chunk of a ``/particles`` dataset.
CHUNK_ROWS = 1 << 16


def dataset_plan(names: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """Dataset name -> source columns, vectors first, then the remaining columns one by one."""
    plan: dict[str, tuple[str, ...]] = {}
    used: set[str] = set()
    for ds, cols in VECTORS.items():
        if all(c in names for c in cols):
            plan[ds] = cols
            used.update(cols)
    for c in names:
        if c not in used:
            plan[c.replace("/", "_")] = (c,)
    return plan
