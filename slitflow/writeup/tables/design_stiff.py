"""Numbers of the contact-stiffness sensitivity run for ``docs/design.md``: the design_stiff
archive's closed barrier and S/D 5 slit at inlet Fr 14 with kn ten times Table 1's, beside the
design_flow archive's Table-1 cases at the same inlet.

The two archives share the deck but for kn and the timestep it sets (dt = t_c / 35), so each
pair of cases says how much of the fastest runs' load and passage is the spring's.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.design_flow import cases_at
from slitflow.writeup.tables.markdown import markdown_table

STIFF = "design_stiff"
TABLE1 = "design_flow"
#: The inlet Froude number of the sensitivity run (design_stiff.toml).
INLET_FROUDE = 14.0
#: The barriers the sensitivity run holds, in the order the table lists them.
BARRIERS = ("closed", "S/D = 5")


def _case(A: Archives, name: str, barrier: str) -> pd.Series | None:
    """The finished ``barrier`` case at inlet Fr 14 with a finished companion, with its kn and
    timestep from its case file; None when there is none."""
    d = cases_at(A, name, INLET_FROUDE, barrier)
    if not len(d):
        return None
    row = d.iloc[0].copy()
    return _with_contact(row, json.loads(A.folder(name).attr(str(row["case"]), "case_json")))


def _with_contact(row: pd.Series, cj: dict) -> pd.Series:
    """``row`` with its case's kn and timestep."""
    row["kn"] = float(cj["parameters"]["contact"]["kn"])
    row["dt"] = float(cj["derived"]["timestep"])
    return row


def pair(A: Archives, barrier: str = "closed") -> list[pd.Series]:
    """The Table-1 ``barrier`` case and the stiff one, in that order (those archived)."""
    if STIFF not in A.names:
        return []
    return [r for r in (_case(A, TABLE1, barrier), _case(A, STIFF, barrier)) if r is not None]


def pairs(A: Archives) -> list[pd.Series]:
    """Every barrier's complete pair, barrier by barrier (Table 1 first in each)."""
    return [r for b in BARRIERS if len(p := pair(A, b)) == 2 for r in p]


def table(A: Archives) -> str:
    """One row per barrier and stiffness: the free-field flow, the peak (5 ms series and its
    0.05 s moving average) and the force of the load frame nearest it, alpha_ff, where the load
    acts, the force at rest, the slit's edge factor and %nr."""
    rows = [[r["barrier"], fmt(r["kn"], ".0e"), fmt(r["dt"], ".2e"), fmt(r["ff_froude"]),
             fmt(r["ff_velocity"], ".1f"), fmt(r["ff_depth"]),
             fmt(r["F_max_N"] / 1e3, ".1f"), fmt(r["F_max_N_ma"] / 1e3, ".1f"),
             fmt(r["load_F_peak"] / 1e3, ".1f"), fmt(r["alpha_ff"]),
             fmt(r["hF_over_h_peak"]), fmt(r["F_st_N"] / 1e3, ".1f"),
             fmt(r["edge_factor_peak"]), fmt(r["pct_not_retained"], ".1f"),
             f"`{r['archive']}`"] for r in pairs(A)]
    return markdown_table(["barrier", "kn [N/m]", "dt [s]", "Fr_ff", "v_ff [m/s]", "h_ff [m]",
                           "F_max [kN]", "F_max, 0.05 s mean [kN]", "F of the load frame [kN]",
                           "α_ff", "h_F/h at that frame", "F_st [kN]", "edge factor", "%nr",
                           "archive"], rows)


def ratio(A: Archives, column: str, barrier: str = "closed") -> float:
    """``column`` of the stiff ``barrier`` case over the Table-1 one (NaN without the pair)."""
    p = pair(A, barrier)
    if len(p) < 2:
        return np.nan
    return float(p[1][column]) / float(p[0][column])
