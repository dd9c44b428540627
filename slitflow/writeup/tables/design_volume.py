"""Numbers of the event-volume sweep for ``docs/design.md``: the design_volume archive's
inflows of a quarter and a half of the Table-1 mass beside the design_flow archive's full-mass
case at the same inlet (30 deg, inlet Fr 5), closed and S/D 3.

The two archives share the deck but for the number of grains inserted (``release.mass``), so
their cases at inlet Fr 5 form one sweep over the event's mass; each row names its archive.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from slitflow.metrics.trends import LogTrend, fit_log_trend
from slitflow.report.design_flow import flow_cases
from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.markdown import markdown_table

VOLUME = "design_volume"
FULL = "design_flow"
#: The inlet Froude number of the volume sweep (design_volume.toml).
INLET_FROUDE = 5.0
BARRIERS = ("closed", "S/D = 3")


def _archive_cases(A: Archives, name: str) -> pd.DataFrame:
    d = flow_cases(A.folder(name).metrics.frame)
    if not len(d):
        return d.assign(archive=name)
    if "release.froude" in d:  # a swept field in design_flow; one value in design_volume
        d = d[np.isclose(d["release.froude"].astype(float), INLET_FROUDE)]
    return d[d["barrier"].isin(BARRIERS)].assign(archive=name)


def cases(A: Archives) -> pd.DataFrame:
    """The finished closed and S/D 3 cases at inlet Fr 5 with a finished companion, of both
    archives, by barrier and released mass."""
    names = [n for n in (VOLUME, FULL) if n in A.names]
    d = pd.concat([_archive_cases(A, n) for n in names], ignore_index=True)
    d["_open"] = d["barrier"] != "closed"
    d = d.sort_values(["_open", "released_mass"])
    return d.drop(columns="_open").reset_index(drop=True)


def table(A: Archives) -> str:
    """One row per case: mass, barrier, the load and its coefficient, %nr and the clog."""
    rows = []
    for _, r in cases(A).iterrows():
        jam = str(r["jammed"]) == "True"
        rows.append([fmt(r["released_mass"], ".0f"), r["barrier"], fmt(r["ff_froude"]),
                     fmt(r["F_max_N"] / 1e3, ".1f"), fmt(r["alpha_ff"]),
                     fmt(r.get("hF_over_h_peak", np.nan)),
                     "–" if r["barrier"] == "closed" else fmt(r["pct_not_retained"], ".1f"),
                     "–" if r["barrier"] == "closed" else ("yes" if jam else "no"),
                     fmt(r["t_clog"], ".1f") if jam else "–", fmt(r["t_end"], ".0f"),
                     f"`{r['archive']}`"])
    return markdown_table(["released mass [kg]", "barrier", "Fr_ff", "F_max [kN]", "α_ff",
                           "h_F/h at F_max", "%nr", "jammed", "t_clog [s]", "run ended at [s]",
                           "archive"], rows)


def count(A: Archives, barrier: str = "S/D = 3") -> int:
    """Cases of ``barrier`` in the sweep (both archives)."""
    d = cases(A)
    return int((d["barrier"] == barrier).sum())


def column(A: Archives, name: str, barrier: str = "S/D = 3") -> list[float]:
    """``name`` of the cases of ``barrier``, in order of released mass."""
    d = cases(A)
    return [float(v) for v in d[d["barrier"] == barrier][name]]


def jammed(A: Archives, barrier: str = "S/D = 3") -> list[bool]:
    """Whether each case of ``barrier`` jammed, in order of released mass."""
    d = cases(A)
    return [str(v) == "True" for v in d[d["barrier"] == barrier]["jammed"]]


def series_text(A: Archives, name: str, spec: str = ".1f", barrier: str = "S/D = 3") -> str:
    """``name`` of the cases of ``barrier`` in order of released mass, as text
    ("46.4, 55.6 and 57.1"); a missing value reads ``–``."""
    parts = [fmt(v, spec) if np.isfinite(v) else "–" for v in column(A, name, barrier)]
    return " and ".join([", ".join(parts[:-1]), parts[-1]]) if len(parts) > 1 else "".join(parts)


def trend(A: Archives, name: str, barrier: str = "S/D = 3") -> LogTrend | None:
    """``name = c + b log2 M`` over the cases of ``barrier`` (M the released mass; b per
    doubling of the event, 95 % interval)."""
    d = cases(A)
    d = d[d["barrier"] == barrier]
    return fit_log_trend(d["released_mass"], d[name], 0.95) if len(d) else None
