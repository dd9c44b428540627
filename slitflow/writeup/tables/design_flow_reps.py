"""Numbers of the inflow replicates for ``docs/design.md``: the design_flow_reps archive's
S/D 3 slit at inlet Fr 5 with two more insertion seeds, beside the design_flow archive's run
of the same inflow (seed 12345).

The three runs share the deck but for the seeds of the inflow's random insertion, so their
spread is what one run's jam, t_clog and %nr owe to where the grains happened to enter.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from slitflow.report.design_flow import flow_cases
from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.design_flow import inlet_froude
from slitflow.writeup.tables.markdown import markdown_table

REPS = "design_flow_reps"
TABLE1 = "design_flow"
#: The inlet Froude number and the barrier of the replicates (design_flow_reps.toml).
INLET_FROUDE = 5.0
BARRIER = "S/D = 3"


def _cases(A: Archives, name: str) -> pd.DataFrame:
    d = flow_cases(A.folder(name).metrics.frame)
    if not len(d):
        return d
    inlet = np.array([inlet_froude(A, name, str(c)) for c in d["case"]])
    d = d[np.isclose(inlet, INLET_FROUDE) & (d["barrier"] == BARRIER).to_numpy()].copy()
    d["archive"] = name
    return d


def runs(A: Archives) -> pd.DataFrame:
    """The finished S/D 3 runs at inlet Fr 5 with a finished companion, seed by seed; empty
    until a replicate is archived."""
    if REPS not in A.names:
        return pd.DataFrame()
    reps = _cases(A, REPS)
    if not len(reps):
        return reps
    return pd.concat([_cases(A, TABLE1), reps]).sort_values("seed").reset_index(drop=True)


def table(A: Archives) -> str:
    """One row per seed: the free-field flow, the peak, alpha_ff, where the load acts, the
    edge factor, %nr, the jam and when."""
    rows = [[str(int(r["seed"])), fmt(r["ff_froude"]), fmt(r["F_max_N"] / 1e3, ".1f"),
             fmt(r["alpha_ff"]), fmt(r["hF_over_h_peak"]), fmt(r["edge_factor_peak"]),
             fmt(r["pct_not_retained"], ".1f"),
             "yes" if str(r["jammed"]) == "True" else "no",
             fmt(r["t_clog"], ".1f") if str(r["jammed"]) == "True" else "–",
             fmt(r["t_end"], ".0f"), f"`{r['archive']}`"] for _, r in runs(A).iterrows()]
    return markdown_table(["seed", "Fr_ff", "F_max [kN]", "α_ff", "h_F/h at F_max",
                           "edge factor", "%nr", "jammed", "t_clog [s]", "run ended at [s]",
                           "archive"], rows)


def jams(A: Archives) -> tuple[int, int]:
    """(jammed runs, runs)."""
    d = runs(A)
    return (int((d["jammed"].astype(str) == "True").sum()), len(d)) if len(d) else (0, 0)


def spread(A: Archives, column: str) -> tuple[float, float]:
    """The least and largest ``column`` over the runs (NaN, NaN without any)."""
    v = runs(A)[column].astype(float).dropna() if len(runs(A)) else pd.Series(dtype=float)
    return (float(v.min()), float(v.max())) if len(v) else (np.nan, np.nan)
