"""Numbers of the contact-stiffness sensitivity run for ``docs/design.md``: the design_stiff
archive's closed barrier and free-field flow at inlet Fr 14 with kn ten times Table 1's, beside
the design_flow archive's Table-1 cases at the same inlet.

The two archives share the deck but for kn and the timestep it sets (dt = t_c / 35), so the
pair of closed cases says how much of the fastest run's load is the spring's.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from slitflow.report.design_flow import flow_cases
from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.markdown import markdown_table

STIFF = "design_stiff"
TABLE1 = "design_flow"
#: The inlet Froude number of the sensitivity run (design_stiff.toml).
INLET_FROUDE = 14.0


def _closed(A: Archives, name: str) -> pd.Series | None:
    """The finished closed case at inlet Fr 14 with a finished companion, with its kn and
    timestep from its case file; None when there is none."""
    d = flow_cases(A.folder(name).metrics.frame)
    if not len(d):
        return None
    d = d[np.isclose(d["release.froude"].astype(float), INLET_FROUDE)
          & (d["barrier"] == "closed")]
    if not len(d):
        return None
    row = d.iloc[0].copy()
    cj = json.loads(A.folder(name).attr(str(row["case"]), "case_json"))
    row["kn"] = float(cj["parameters"]["contact"]["kn"])
    row["dt"] = float(cj["derived"]["timestep"])
    row["archive"] = name
    return row


def pair(A: Archives) -> list[pd.Series]:
    """The Table-1 closed case and the stiff one, in that order (those archived)."""
    if STIFF not in A.names:
        return []
    return [r for r in (_closed(A, TABLE1), _closed(A, STIFF)) if r is not None]


def table(A: Archives) -> str:
    """One row per stiffness: the free-field flow, the peak (5 ms series and its 0.05 s moving
    average), alpha_ff, where the load acts and the force at rest."""
    rows = [[fmt(r["kn"], ".0e"), fmt(r["dt"], ".2e"), fmt(r["ff_froude"]),
             fmt(r["ff_velocity"], ".1f"), fmt(r["ff_depth"]), fmt(r["ff_phi"]),
             fmt(r["F_max_N"] / 1e3, ".1f"), fmt(r["F_max_N_ma"] / 1e3, ".1f"),
             fmt(r["alpha_ff"]), fmt(r["hF_over_h_peak"]), fmt(r["F_st_N"] / 1e3, ".1f"),
             f"`{r['archive']}`"] for r in pair(A)]
    return markdown_table(["kn [N/m]", "dt [s]", "Fr_ff", "v_ff [m/s]", "h_ff [m]", "φ_ff",
                           "F_max [kN]", "F_max, 0.05 s mean [kN]", "α_ff", "h_F/h at F_max",
                           "F_st [kN]", "archive"], rows)


def ratio(A: Archives, column: str) -> float:
    """``column`` of the stiff closed case over the Table-1 one (NaN without the pair)."""
    p = pair(A)
    if len(p) < 2:
        return np.nan
    return float(p[1][column]) / float(p[0][column])
