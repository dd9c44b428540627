"""Per size class of a graded case: how much of each class passed the slit, and where the
retained grains of each class lie in the deposit.

Why: with a grain-size distribution the question is not only how much passes but *which*
grains pass. Fines that pass less than coarse grains, or an inversely graded deposit, say how
a slit sorts the material (``docs/metrics.md``, "Per size class"). Everything comes from the
stored tables, so it is reproducible from an archive alone:

* released per class: ``derived.grading.classes`` of case.json (count and mass of the draw);
* passed per class: the passed-grain list, each grain given to the class of the nearest
  diameter (in log size: the class diameters are geometric) and weighed as a sphere of its
  listed diameter at ``particles.density``;
* retained per class, in the deposit: the grains of the last dump frame of atom type k
  within :data:`DEPOSIT_BAND_D` reference diameters (D50) upstream of the barrier's face, with
  their mean and maximum height of the centre above the bed (``derived.bed.lift``), so a
  closed barrier's deposit shows its vertical sorting. The band keeps the deposit against the
  barrier and leaves out grains strewn along the channel, whose low heights would say nothing
  about sorting in the deposit. A grain of the frame that the passed list records later (the
  frame is the last dump, the list runs to the end of the run) has passed, not stayed.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from slitflow.folders import Derived
from slitflow.metrics.openings import passed_masses
from slitflow.metrics.tables import bed_lift, case_geometry

#: Depth of the deposit band upstream of the barrier's face, in reference diameters.
DEPOSIT_BAND_D = 30.0

#: Keys of one per-class row (the columns of ``classes.csv`` after ``case``).
KEYS = ["size_class", "diameter", "released_count", "released_mass", "passed_count",
        "passed_mass", "pct_passed", "deposit_count", "deposit_mean_height",
        "deposit_max_height"]


def nearest_class(diameter, class_diameters) -> np.ndarray:
    """Index (0..K-1) of the class whose diameter is nearest in log size to each diameter."""
    d = np.log(np.asarray(diameter, float))[:, None]
    return np.abs(d - np.log(np.asarray(class_diameters, float))[None, :]).argmin(axis=1)


def class_rows(cj: dict, passed, final) -> list[dict]:
    """One dict per size class (:data:`KEYS`) of a graded case; [] for one grain size.
    ``passed`` is the passed-grain table (or None: nothing recorded, passed 0), ``final`` the
    last frame (:class:`~slitflow.metrics.tables.FinalFrame`, or None: deposit NaN)."""
    classes = Derived.of(cj).size_classes
    if not classes:
        return []
    diam = np.array([float(c.diameter) for c in classes])
    k = len(diam)
    n_passed, m_passed = np.zeros(k), np.zeros(k)
    if passed is not None and len(passed):
        idx = nearest_class(passed["diameter"], diam)
        n_passed = np.bincount(idx, minlength=k).astype(float)
        m_passed = np.bincount(idx, weights=passed_masses(cj, passed["diameter"]), minlength=k)
    heights: list[np.ndarray | None] = [None] * k
    if final is not None:
        cols = final.columns
        geom, d_ref = case_geometry(cj)
        x = np.asarray(cols["x"], float)
        up = (x < geom.barrier_x) & (x >= geom.barrier_x - DEPOSIT_BAND_D * d_ref)
        if passed is not None and len(passed) and "id" in cols and "id" in passed:
            # the last frame can be older than the last passed grain: those are not retained
            up &= ~np.isin(np.asarray(cols["id"]), np.asarray(passed["id"]))
        types = np.asarray(cols["type"], float).astype(int)
        z = np.asarray(cols["z"], float) - bed_lift(cj)
        heights = [z[up & (types == j + 1)] for j in range(k)]
    rows = []
    for j, c in enumerate(classes):
        h = heights[j]
        released = float(c.mass)
        rows.append({
            "size_class": int(c.type if c.type is not None else j + 1), "diameter": float(diam[j]),
            "released_count": int(c.count), "released_mass": released,
            "passed_count": int(n_passed[j]), "passed_mass": float(m_passed[j]),
            "pct_passed": 100.0 * float(m_passed[j]) / released if released > 0 else math.nan,
            "deposit_count": math.nan if h is None else int(h.size),
            "deposit_mean_height": float(h.mean()) if h is not None and h.size else math.nan,
            "deposit_max_height": float(h.max()) if h is not None and h.size else math.nan})
    return rows


def class_table(results: dict) -> pd.DataFrame:
    """``classes.csv``: the per-class rows of every finished case of ``results`` ({case id:
    :class:`~slitflow.metrics.case.CaseResult`}), a ``case`` column first; empty when no case
    has a distribution."""
    rows = [{"case": cid, **r} for cid, res in results.items()
            if res.row.get("state") == "done" for r in res.classes]
    return pd.DataFrame(rows, columns=["case", *KEYS])
