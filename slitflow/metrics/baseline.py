"""A study's cases beside the cases of a baseline study with the same open width.

The paper closes by asking whether several outlets behave as one of the same total width. A
study of two slits of width S/2 answers it only against the one-slit study's case of width S at
the same slope, contact law and packing: same released grains, same open area, another
layout. :func:`baseline_comparison` pairs each finished open-barrier case of a study with that
baseline case and sets the metrics side by side (``comparison.csv`` of ``slitflow report
--baseline``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: What a baseline case must share with the case (besides the open width).
PAIR_KEY = ("slope", "model", "rolling", "seed")
#: Metrics written side by side: ``m`` (this study) and ``m_baseline``.
SIDE_BY_SIDE = ("pct_not_retained", "jammed", "arch_height_over_Hbar", "F_max_N",
                "F_max_N_avg", "F_over_F0", "M_max_over", "t_lag")
#: Columns of the comparison table, in order.
COMPARISON_COLUMNS = (["case", "baseline_case", "slope", "seed", "open_width", "open_over_r",
                       "slit_count", "slit_spacing", "baseline_slit_count"]
                      + [c for m in SIDE_BY_SIDE for c in (m, f"{m}_baseline")]
                      + ["F_max_ratio", "pct_not_retained_diff"])
#: Relative tolerance on the open width (float round-off of count x width).
RTOL = 1e-6


def _open_done(df: pd.DataFrame) -> pd.DataFrame:
    return df[(df["state"] == "done") & ~df["closed"].astype(bool)]


def baseline_comparison(df: pd.DataFrame, base: pd.DataFrame) -> pd.DataFrame:
    """Each finished open-barrier case beside the case of another study with the same opening.

    Parameters
    ----------
    df : pandas.DataFrame
        Metrics of the study (:func:`slitflow.metrics.compute_study`).
    base : pandas.DataFrame
        Metrics of the baseline study.

    Returns
    -------
    pandas.DataFrame
        ``comparison.csv``, :data:`COMPARISON_COLUMNS` order: one row per case of ``df`` with a
        finished partner in ``base`` of the same slope, model, rolling, packing seed and open
        width (summed slit width [m], within :data:`RTOL`). ``open_over_r`` is that width over
        the grain radius, ``F_max_ratio`` is F_max^N / F_max^N(baseline) and
        ``pct_not_retained_diff`` the difference of %nr in percentage points. A case without
        a partner is left out.

    Examples
    --------
    >>> import pandas as pd
    >>> two = pd.read_csv("docs/reproduction/multislit_sp05/metrics.csv")
    >>> one = pd.read_csv("docs/reproduction/paper/metrics.csv")
    >>> baseline_comparison(two, one)[["case", "baseline_case"]].head(2)
              case baseline_case
    0  theta30_Sr3   theta30_Sr6
    1  theta30_Sr4   theta30_Sr8
    """
    rows = []
    cand = _open_done(base)
    for _, r in _open_done(df).iterrows():
        same = np.ones(len(cand), bool)
        for k in PAIR_KEY:
            if k == "slope":
                same &= np.isclose(cand[k].astype(float), float(r[k]))
            else:
                same &= (cand[k] == r[k]).to_numpy()
        same &= np.isclose(cand["open_width"].astype(float), float(r["open_width"]),
                           rtol=RTOL, atol=0.0)
        hit = cand[same]
        if hit.empty:
            continue
        b = hit.iloc[0]
        radius = float(r["slit_width"]) / float(r["slit_over_r"])
        row = {"case": r["case"], "baseline_case": b["case"], "slope": r["slope"],
               "seed": r["seed"], "open_width": r["open_width"],
               "open_over_r": float(r["open_width"]) / radius,
               "slit_count": r["slit_count"], "slit_spacing": r["slit_spacing"],
               "baseline_slit_count": b["slit_count"]}
        for m in SIDE_BY_SIDE:
            row[m], row[f"{m}_baseline"] = r[m], b[m]
        fb = float(b["F_max_N"])
        row["F_max_ratio"] = float(r["F_max_N"]) / fb if fb > 0 else np.nan
        row["pct_not_retained_diff"] = float(r["pct_not_retained"]) - float(
            b["pct_not_retained"])
        rows.append(row)
    return pd.DataFrame(rows, columns=COMPARISON_COLUMNS)
