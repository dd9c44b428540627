"""Numbers of the design-flow archive (``docs/reproduction/design_flow``) for ``docs/design.md``:
the free-field flow of each inlet Froude number, the barrier cases beside their companions,
and the momentum-balance fit of alpha_ff per barrier."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from slitflow.metrics.impact_models import (
    MomentumFit,
    alpha_cui,
    alpha_hubl,
    earth_pressure,
    fit_momentum,
)
from slitflow.metrics.trends import LogTrend, fit_log_trend
from slitflow.report.design_flow import flow_cases
from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.markdown import markdown_table

FOLDER = "design_flow"


def _metrics(A: Archives) -> pd.DataFrame:
    return A.folder(FOLDER).metrics.frame


def _inlet(d: pd.DataFrame, low: float, high: float) -> pd.DataFrame:
    fr = d["release.froude"].astype(float)
    return d[(fr >= low) & (fr <= high)]


def _companions(A: Archives, inlet_low: float = 0.0, inlet_high: float = np.inf):
    """The finished free-field companions whose inlet Fr lies in ``[inlet_low, inlet_high]``."""
    m = _metrics(A)
    free = m[(m["state"] == "done") & (m["free_field"].astype(str) == "True")]
    return _inlet(free, inlet_low, inlet_high)


def _barrier(A: Archives, barrier: str, inlet_low: float = 0.0,
             inlet_high: float = np.inf) -> pd.DataFrame:
    """The finished cases of ``barrier`` (``closed``, ``S/D = 3`` ...) with a finished
    companion whose inlet Fr lies in ``[inlet_low, inlet_high]`` (:func:`flow_cases`)."""
    d = flow_cases(_metrics(A))
    if not len(d):
        return d
    return _inlet(d[d["barrier"] == barrier], inlet_low, inlet_high)


def _span(values) -> tuple[float, float]:
    """Smallest and largest finite value (NaN, NaN when there is none)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return (float(v.min()), float(v.max())) if len(v) else (np.nan, np.nan)


def free_flows(A: Archives) -> str:
    """One row per finished companion: inlet Fr and velocity, and the flow at the barrier's
    position (Fr_ff, v_ff, h_ff, phi_ff)."""
    free = _companions(A).sort_values("release.froude")
    rows = [[fmt(r["release.froude"], "g"), fmt(r["ff_froude"]), fmt(r["ff_velocity"]),
             fmt(r["ff_depth"]), fmt(r["ff_phi"]), fmt(r["t_end"], ".1f")]
            for _, r in free.iterrows()]
    return markdown_table(["inlet Fr", "Fr_ff", "v_ff [m/s]", "h_ff [m]", "φ_ff",
                           "run ended at [s]"], rows)


def free_span(A: Archives) -> tuple[float, float, int]:
    """Smallest and largest Fr_ff over the finished companions, and their number."""
    fr = _companions(A)["ff_froude"].to_numpy(float)
    return (*_span(fr), int(np.isfinite(fr).sum()))


def free_range(A: Archives, column: str, inlet_low: float = 0.0,
               inlet_high: float = np.inf) -> tuple[float, float]:
    """Smallest and largest ``column`` over the finished companions whose inlet Froude number
    lies in ``[inlet_low, inlet_high]``."""
    return _span(_companions(A, inlet_low, inlet_high)[column])


def barrier_cases(A: Archives) -> str:
    """One row per finished barrier case with a finished companion."""
    d = flow_cases(_metrics(A))
    rows = [[r["barrier"], fmt(r["ff_froude"]), fmt(r["F_max_N"] / 1e3, ".1f"),
             fmt(r["alpha_ff"]), fmt(alpha_cui(r["ff_froude"])), fmt(alpha_hubl(r["ff_froude"])),
             fmt(r["kappa_ff"]), fmt(r["alpha"]), fmt(r.get("hF_over_h_peak", np.nan)),
             fmt(r.get("edge_factor_peak", np.nan)), fmt(r["pct_not_retained"], ".1f"),
             _clog_text(r)]
            for _, r in d.iterrows()]
    return markdown_table(["barrier", "Fr_ff", "F_max [kN]", "α_ff", "5.3 Fr^−1.5",
                           "5 Fr^−0.4", "κ_ff", "α (gauge)", "h_F/h at F_max", "edge factor",
                           "%nr", "t_clog [s]"], rows)


def _clog_text(row) -> str:
    """t_clog of a jammed open barrier, ``no`` for one that did not jam, ``–`` when closed."""
    if row["barrier"] == "closed":
        return "–"
    return fmt(row["t_clog"], ".1f") if str(row["jammed"]) == "True" else "no"


def _inlet_list(g: pd.DataFrame) -> str:
    """The inlet Froude numbers of the rows ``g``, ascending, as text ("2, 3, 10"; "none")."""
    return ", ".join(fmt(v, "g") for v in sorted(g["release.froude"].astype(float))) or "none"


def jam_inlets(A: Archives, barrier: str = "S/D = 3", jammed: bool = True) -> str:
    """The inlet Froude numbers of the cases of ``barrier`` that jammed (``jammed``) or did
    not, as text ("2, 3, 10"; "none")."""
    g = _barrier(A, barrier)
    if not len(g):
        return "none"
    return _inlet_list(g[(g["jammed"].astype(str) == "True") == jammed])


def inlets_above(A: Archives, column: str, value: float, barrier: str = "closed") -> str:
    """The inlet Froude numbers of the cases of ``barrier`` whose ``column`` exceeds
    ``value``, as text ("1, 2"; "none")."""
    g = _barrier(A, barrier)
    return _inlet_list(g[g[column].astype(float) > value]) if len(g) else "none"


def late_jam_inlets(A: Archives, barrier: str = "S/D = 3", within: float = 1.0) -> str:
    """The inlet Froude numbers of the jammed cases of ``barrier`` whose jam formed within
    ``within`` seconds of the run's end (t_end - t_clog): a jam the run did not outlast, so
    it may yet have let go; as text ("1"; "none")."""
    g = _barrier(A, barrier)
    if not len(g):
        return "none"
    late = (g["jammed"].astype(str) == "True") & \
        (g["t_end"].astype(float) - g["t_clog"].astype(float) < within)
    return _inlet_list(g[late])


def barrier_cases_left(A: Archives) -> int:
    """Barrier cases (closed, S/D 3 and 5 per companion's flow) not yet archived with a
    companion."""
    return 3 * free_span(A)[2] - len(flow_cases(_metrics(A)))


def count(A: Archives, barrier: str = "closed") -> int:
    """Finished cases of ``barrier`` (``closed``, ``S/D = 3`` ...) with a finished companion."""
    return len(_barrier(A, barrier))


def momentum(A: Archives, barrier: str = "closed") -> MomentumFit | None:
    """The fit alpha_ff = a + k / (2 Fr_ff^2) over the cases of ``barrier`` (95 % intervals)."""
    g = _barrier(A, barrier)
    return fit_momentum(g["ff_froude"], g["alpha_ff"], 0.95) if len(g) else None


def barrier_range(A: Archives, column: str, barrier: str = "closed", inlet_low: float = 0.0,
                  inlet_high: float = np.inf) -> tuple[float, float]:
    """Smallest and largest ``column`` over the cases of ``barrier`` with a finished
    companion whose inlet Froude number lies in ``[inlet_low, inlet_high]``."""
    g = _barrier(A, barrier, inlet_low, inlet_high)
    return _span(g[column]) if len(g) else (np.nan, np.nan)


def deposit_over_depth(A: Archives, barrier: str = "closed", inlet_low: float = 0.0,
                       inlet_high: float = np.inf) -> tuple[float, float]:
    """Smallest and largest deposit height over the free-field depth h_ff of the cases of
    ``barrier`` with a finished companion and an inlet Fr in ``[inlet_low, inlet_high]``."""
    g = _barrier(A, barrier, inlet_low, inlet_high)
    if not len(g):
        return (np.nan, np.nan)
    return _span(g["deposit_height"].astype(float) / g["ff_depth"].astype(float))


def lid_inlets(A: Archives, barrier: str = "closed") -> str:
    """The inlet Froude numbers of the cases of ``barrier`` whose deposit reaches the lid,
    as text ("4, 5, 7"; "none")."""
    g = _barrier(A, barrier)
    if not len(g):
        return "none"
    return _inlet_list(g[g["deposit_at_lid"].astype(str) == "True"])


def between_cui_and_hubl(A: Archives, barrier: str = "closed", inlet_low: float = 7.0) -> bool:
    """Whether every case of ``barrier`` with inlet Fr >= ``inlet_low`` has alpha_ff between
    5.3 Fr_ff^-1.5 and 5 Fr_ff^-0.4."""
    g = _barrier(A, barrier, inlet_low)
    fr, a = g["ff_froude"].astype(float), g["alpha_ff"].astype(float)
    return bool(len(g)) and bool(((a > alpha_cui(fr)) & (a < alpha_hubl(fr))).all())


def _case_json(A: Archives) -> dict:
    """The case record of the archive's first finished case (the study's shared parameters)."""
    d = _metrics(A)
    case = str(d[d["state"] == "done"]["case"].iloc[0])
    return json.loads(A.folder(FOLDER).attr(case, "case_json"))


def inlet_froude(A: Archives, name: str, case: str) -> float:
    """The inlet Froude number of ``case`` in archive ``name``, from its case record (a study
    that does not sweep ``release.froude`` has no metrics column of it)."""
    cj = json.loads(A.folder(name).attr(case, "case_json"))
    return float(cj["parameters"]["release"]["froude"])


def cases_at(A: Archives, name: str, inlet_fr: float, barrier: str) -> pd.DataFrame:
    """The finished ``barrier`` cases of archive ``name`` at inlet Froude number ``inlet_fr``
    with a finished companion (:func:`slitflow.report.design_flow.flow_cases`), each with the
    archive's name in column ``archive``."""
    d = flow_cases(A.folder(name).metrics.frame)
    if not len(d):
        return d
    inlet = np.array([inlet_froude(A, name, str(c)) for c in d["case"]])
    d = d[np.isclose(inlet, inlet_fr) & (d["barrier"] == barrier).to_numpy()].copy()
    d["archive"] = name
    return d


def friction_angle(A: Archives) -> float:
    """The grains' friction angle [deg], tan^-1 of Table 1's grain-grain friction."""
    return float(np.degrees(np.arctan(float(_case_json(A)["parameters"]["contact"]["friction"]))))


def earth_pressures(A: Archives) -> dict[str, float]:
    """Rankine's K_a, K_p and Jaky's K_0 at the grains' friction angle
    (:func:`slitflow.metrics.impact_models.earth_pressure`)."""
    return earth_pressure(friction_angle(A))


def overlap_over_d(A: Archives, velocity: float) -> float:
    """Peak overlap over D of a head-on grain-wall impact at ``velocity`` [m/s] under the
    archive's Hooke contact: ``delta = v sqrt(m / kn)`` (undamped linear spring, the upper
    bound; restitution 0.2 lowers it by a few per cent), with m and kn of its first case."""
    cj = _case_json(A)
    kn = float(cj["parameters"]["contact"]["kn"])
    m = float(cj["derived"]["grain_mass"])
    diameter = float(cj["parameters"]["particles"]["diameter"])
    return float(velocity) * np.sqrt(m / kn) / diameter


def inflow_seconds(A: Archives, inlet_froude: float) -> float:
    """How long the inflow of inlet Froude number ``inlet_froude`` lasts [s]: the released
    mass over the discharge (``release.discharge``) of its companion."""
    m = _metrics(A)
    r = m[(m["state"] == "done") & (m["release.froude"].astype(float) == inlet_froude)]
    r = r[r["released_mass"].notna()]
    if not len(r):
        return np.nan
    return float(r["released_mass"].iloc[0]) / float(r["release.discharge"].iloc[0])


def trend(A: Archives, column: str, barrier: str = "S/D = 3") -> LogTrend | None:
    """``column = c + b log2 Fr_ff`` over the cases of ``barrier`` (95 % interval of b)."""
    g = _barrier(A, barrier)
    return fit_log_trend(g["ff_froude"], g[column], 0.95) if len(g) else None


def jam_delay(A: Archives, barrier: str = "S/D = 3") -> float:
    """Shortest time [s] between the end of the inflow and the jam over the jammed cases of
    ``barrier`` (t_clog minus the event's mass over its discharge); NaN when none jammed."""
    g = _barrier(A, barrier)
    g = g[g["jammed"].astype(str) == "True"] if len(g) else g
    if not len(g):
        return np.nan
    inflow = g["released_mass"].astype(float) / g["release.discharge"].astype(float)
    return float((g["t_clog"].astype(float) - inflow).min())
