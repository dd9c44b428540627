"""Numbers of the inflow replicates for ``docs/design.md``: a replicate archive's runs of one
design_flow barrier and inlet with more insertion seeds, beside the design_flow archive's run
of the same inflow (seed 12345).

The runs share the deck but for the seeds of the inflow's random insertion, so their spread is
what one run's jam, t_clog and %nr owe to where the grains happened to enter. Two archives:
``design_flow_reps`` (S/D 3, inlet Fr 5) and ``design_flow_reps5`` (S/D 5, inlet Fr 14).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.design_flow import cases_at
from slitflow.writeup.tables.markdown import markdown_table

TABLE1 = "design_flow"
#: replicate archive -> (inlet Froude number, barrier) of its runs (its study file's)
STUDIES = {"design_flow_reps": (5.0, "S/D = 3"), "design_flow_reps5": (14.0, "S/D = 5")}


def runs(A: Archives, name: str = "design_flow_reps") -> pd.DataFrame:
    """The finished runs of replicate archive ``name``'s barrier and inlet with a finished
    companion, design_flow's first, seed by seed; empty until a replicate is archived."""
    if name not in A.names:
        return pd.DataFrame()
    inlet_fr, barrier = STUDIES[name]
    reps = cases_at(A, name, inlet_fr, barrier)
    if not len(reps):
        return reps
    return pd.concat([cases_at(A, TABLE1, inlet_fr, barrier), reps]) \
        .sort_values("seed").reset_index(drop=True)


def table(A: Archives, name: str = "design_flow_reps") -> str:
    """One row per seed: the free-field flow, the peak, alpha_ff, where the load acts, the
    edge factor, %nr, the jam and when."""
    rows = [[str(int(r["seed"])), fmt(r["ff_froude"]), fmt(r["F_max_N"] / 1e3, ".1f"),
             fmt(r["alpha_ff"]), fmt(r["hF_over_h_peak"]), fmt(r["edge_factor_peak"]),
             fmt(r["pct_not_retained"], ".1f"),
             "yes" if str(r["jammed"]) == "True" else "no",
             fmt(r["t_clog"], ".1f") if str(r["jammed"]) == "True" else "–",
             fmt(r["t_end"], ".0f"), f"`{r['archive']}`"]
            for _, r in runs(A, name).iterrows()]
    return markdown_table(["seed", "Fr_ff", "F_max [kN]", "α_ff", "h_F/h at F_max",
                           "edge factor", "%nr", "jammed", "t_clog [s]", "run ended at [s]",
                           "archive"], rows)


def jams(A: Archives, name: str = "design_flow_reps") -> tuple[int, int]:
    """(jammed runs, runs)."""
    d = runs(A, name)
    return (int((d["jammed"].astype(str) == "True").sum()), len(d)) if len(d) else (0, 0)


def spread(A: Archives, column: str, name: str = "design_flow_reps") -> tuple[float, float]:
    """The least and largest ``column`` over the runs (NaN, NaN without any)."""
    d = runs(A, name)
    v = d[column].astype(float).dropna() if len(d) else pd.Series(dtype=float)
    return (float(v.min()), float(v.max())) if len(v) else (np.nan, np.nan)
