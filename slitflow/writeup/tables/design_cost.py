"""What the design-flow campaign's cases cost, from their case files, for ``docs/performance.md``.

Each case file of the design_flow, design_volume, design_stiff and the two replicate archives
keeps the runner's record (``status_json``): the wall time over every attempt, the simulated
time and step it ended at and why (quiescent, end time). The table and the ranges the text
quotes are read from there, so they follow the archives as cases are added.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.markdown import markdown_table

#: The archives of the designer's flow, in the order the table lists them.
ARCHIVES = ("design_flow", "design_volume", "design_stiff", "design_flow_reps",
            "design_flow_reps5")
#: How a halt reason reads in the table.
HALTS = {"quiescent": "quiescent", "end_time": "end time"}


def _barrier(row: pd.Series) -> str:
    if str(row["free_field"]) == "True":
        return "free field"
    if str(row["closed"]) == "True":
        return "closed"
    return f"S/D {float(row['slit_over_r']) / 2:g}"


def _case(A: Archives, name: str, row: pd.Series) -> dict:
    folder = A.folder(name)
    status = json.loads(folder.attr(str(row["case"]), "status_json"))
    params = json.loads(folder.attr(str(row["case"]), "case_json"))["parameters"]
    return dict(archive=name, case=str(row["case"]), barrier=_barrier(row),
                froude=float(params["release"]["froude"]),
                mass=float(row["released_mass"]), kn=float(params["contact"]["kn"]),
                sim=float(status["sim_time"]), halt=HALTS.get(status["reason"],
                                                              str(status["reason"])),
                steps=int(status["step"]), wall=float(status["wall_time_s"]),
                attempts=len(status.get("attempts", [])) or 1)


def cases(A: Archives) -> pd.DataFrame:
    """One row per finished case of the design archives: archive, barrier, inlet Fr, released
    mass, kn, simulated time and halt, steps, wall time [s] and attempts."""
    rows = []
    for name in ARCHIVES:
        if name not in A.names:
            continue
        m = A.folder(name).metrics.frame
        rows += [_case(A, name, r) for _, r in m[m["state"] == "done"].iterrows()]
    d = pd.DataFrame(rows)
    if d.empty:
        return d
    order = {"closed": 0, "free field": 9}
    d["_b"] = [order.get(b, 1) for b in d["barrier"]]
    d["_a"] = [ARCHIVES.index(a) for a in d["archive"]]
    d = d.sort_values(["_a", "_b", "barrier", "froude", "mass"])
    return d.drop(columns=["_a", "_b"]).reset_index(drop=True)


def table(A: Archives) -> str:
    """The cost table: a row per case."""
    rows = [[f"`{r['archive']}`", r["barrier"], fmt(r["froude"], "g"), fmt(r["mass"], ".0f"),
             fmt(r["kn"], ".0e"), f"{r['sim']:.1f} ({r['halt']})", f"{r['steps']:,}"
             .replace(",", " "), fmt(r["wall"], ".0f"), str(r["attempts"])]
            for _, r in cases(A).iterrows()]
    return markdown_table(["archive", "barrier", "inlet Fr", "mass [kg]", "kn [N/m]",
                           "simulated [s] (halt)", "steps", "wall [s]", "runs"], rows)


def _select(A: Archives, barrier: str, archive: str = "design_flow", froude_low: float = 0.0,
            froude_high: float = np.inf) -> pd.DataFrame:
    d = cases(A)
    if d.empty:
        return d
    return d[(d["archive"] == archive) & (d["barrier"] == barrier)
             & (d["froude"] >= froude_low) & (d["froude"] <= froude_high)]


def wall_range(A: Archives, barrier: str, archive: str = "design_flow",
               froude_low: float = 0.0, froude_high: float = np.inf) -> tuple[float, float]:
    """Shortest and longest wall time [min] of ``barrier``'s cases in ``archive`` whose
    inlet Fr lies in ``[froude_low, froude_high]``."""
    w = _select(A, barrier, archive, froude_low, froude_high)["wall"] / 60.0
    return (float(w.min()), float(w.max())) if len(w) else (np.nan, np.nan)


def sim_range(A: Archives, barrier: str, archive: str = "design_flow") -> tuple[float, float]:
    """Shortest and longest simulated time [s] of ``barrier``'s cases in ``archive``."""
    s = _select(A, barrier, archive)["sim"]
    return (float(s.min()), float(s.max())) if len(s) else (np.nan, np.nan)


def steps_per_second(A: Archives, barrier: str,
                     archive: str = "design_flow") -> tuple[float, float]:
    """Slowest and fastest mean speed [steps / wall second] of ``barrier``'s cases."""
    d = _select(A, barrier, archive)
    v = d["steps"] / d["wall"]
    return (float(v.min()), float(v.max())) if len(v) else (np.nan, np.nan)


def ratio_range(A: Archives, barrier: str, froude_low: float = 0.0) -> tuple[float, float]:
    """Smallest and largest wall time of ``barrier``'s design_flow cases over the closed
    barrier's at the same inlet Fr, for inlet Fr >= ``froude_low``."""
    a = _select(A, barrier, froude_low=froude_low).set_index("froude")["wall"]
    c = _select(A, "closed", froude_low=froude_low).set_index("froude")["wall"]
    r = (a / c).dropna()
    return (float(r.min()), float(r.max())) if len(r) else (np.nan, np.nan)


def total_hours(A: Archives, barrier: str, archive: str = "design_flow") -> float:
    """Wall time [h] of ``barrier``'s cases in ``archive``, summed."""
    return float(_select(A, barrier, archive)["wall"].sum() / 3600.0)


def count(A: Archives, barrier: str, archive: str = "design_flow") -> int:
    """Finished cases of ``barrier`` in ``archive``."""
    return len(_select(A, barrier, archive))
