"""The numbers of ``docs/design.md`` that no committed table holds, from the case files.

``docs/design.md`` argues for its definitions with numbers the CSV files do not carry: the
approach flow under the earlier definition (the gauge rows before t0, the "front"), the grains
in the gauge at the design instant, and the wall time of the runs that reached the end time.
Each is computed here from the archive's case files: the few series columns it needs, decoded
by the archive's own reader of one dataset (``slitflow.archive.layout.decode_column``: the
compact coding's delta and quantum undone; reading the whole case, frames included, would
make a render slow), so the write-up quotes the archive; the per-slope tables of the design
coefficients and of the static load come from ``metrics.csv`` / ``design.csv`` columns.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from slitflow.archive.layout import decode_column
from slitflow.metrics.tables import reference_sizes
from slitflow.study.derive import APPROACH_GAUGE_HALF_LENGTH_D
from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives, Column, SourceError, Table
from slitflow.writeup.tables.markdown import markdown_table

#: the series columns these numbers need
_SERIES = ("time", "ap_count", "ap_depth")


@lru_cache(maxsize=256)
def _case(path: str, case: str) -> tuple[pd.DataFrame, dict]:
    """(series columns of :data:`_SERIES`, case.json) of one archived case."""
    file = Path(path) / "cases" / f"{case}.h5"
    if not file.is_file():
        raise SourceError(f"{file}: no such case file")
    with h5py.File(file, "r") as h5:
        series = pd.DataFrame({c: decode_column(h5["series"][c]) for c in _SERIES})
        return series, json.loads(h5.attrs["case_json"])


def _gauge(cj: dict) -> tuple[float, float, float]:
    """(grain volume V, gauge length L_g, channel width w) of a case with equal grains."""
    d = reference_sizes(cj)[0]
    return (math.pi * d ** 3 / 6.0, 2 * APPROACH_GAUGE_HALF_LENGTH_D * d,
            float(cj["parameters"]["geometry"]["width"]))


def front_flow(A: Archives, case: str, folder: str = "paper") -> tuple[float, float]:
    """(phi_front, alpha_front) of one case under the earlier definition of the approach flow:
    phi the mean over the gauge rows with a grain, t < t0 and a depth of ``n V / (L_g w h)``,
    and alpha = F_max / (phi rho_s v^2 h w) with the front's ``approach_velocity`` and
    ``approach_depth`` of ``metrics.csv``."""
    f = A.folder(folder)
    s, cj = _case(str(f.path), case)
    r = f.metrics[case]
    volume, length, width = _gauge(cj)
    rows = (s["ap_count"] >= 1) & (s["time"] < float(r["t0"])) & (s["ap_depth"] > 0)
    if not rows.any():
        return math.nan, math.nan
    phi = float(np.mean(s["ap_count"][rows] * volume / (length * width * s["ap_depth"][rows])))
    rho = float(cj["parameters"]["particles"]["density"])
    ref = phi * rho * float(r["approach_velocity"]) ** 2 * float(r["approach_depth"]) * width
    return phi, float(r["F_max_N"]) / ref


def front_columns(A: Archives, slopes=(20.0, 30.0, 35.0, 40.0), folder: str = "paper"
                  ) -> dict[str, Column]:
    """Over every case of ``folder`` at ``slopes``: the front's phi (``phi_front``), alpha
    (``alpha_front``) and the design flow's phi* over the front's (``phi_ratio``), as columns
    the write-up's filters print (``span``)."""
    m = A.folder(folder).metrics.where(slope=list(slopes))
    both = [front_flow(A, r["case"], folder) for r in m]
    phi = np.array([b[0] for b in both])
    alpha = np.array([b[1] for b in both])
    source = f"{m.source} and its case files"
    return {"phi_front": Column(phi, "phi_front", source),
            "alpha_front": Column(alpha, "alpha_front", source),
            "phi_ratio": Column(m.phi_approach.values.astype(float) / phi, "phi_ratio", source)}


def gauge_count(A: Archives, case: str, folder: str = "paper") -> int:
    """The grains in the approach gauge (``ap_count``) at the case's design instant t*
    (``design_time`` of ``metrics.csv``, one of the series' rows)."""
    f = A.folder(folder)
    s = _case(str(f.path), case)[0]
    k = int(np.argmin(np.abs(s["time"].to_numpy(float) - float(f.metrics[case]["design_time"]))))
    return int(round(float(s["ap_count"].iloc[k])))


def wall_minutes(A: Archives, rows: Table) -> Column:
    """The wall time [min] of each design.csv case row (its archive in ``source``), from the
    case file's ``status_json`` (``wall_time_s``: the whole run, restarts included)."""
    out = []
    for r in rows:
        status = json.loads(A.folder(str(r["source"])).attr(str(r["case"]), "status_json"))
        out.append(float(status["wall_time_s"]) / 60.0)
    return Column(np.array(out), "wall_time_min", f"{rows.source} (status_json)")


def coefficients(A: Archives, folder: str = "paper") -> str:
    """Per slope over every case of ``folder``: the range of phi*, Fr*, alpha, kappa and
    kappa_deposit, and the closed barrier's alpha with its t*, v*, h*."""
    m = A.folder(folder).metrics
    rows = []
    for slope in sorted(set(m.slope)):
        g = m.where(slope=slope)
        c = g.where(closed=True).rows[0]
        rows.append([f"{slope:g}", str(len(g))] +
                    [_span(g.col(k), spec) for k, spec in
                     (("phi_approach", ".2f"), ("design_froude", ".2f"), ("alpha", ".1f"),
                      ("kappa", ".1f"), ("kappa_deposit", ".1f"))] +
                    [f"{fmt(c['alpha'])} ({fmt(c['design_time'])} s, "
                     f"{fmt(c['design_velocity'])} m/s, {fmt(c['design_depth'])} m)"])
    return markdown_table(["θ [°]", "cases", "φ*", "Fr*", "α", "κ", "κ_deposit",
                           "α closed barrier (t*, v*, h*)"], rows)


def _span(col: Column, spec: str) -> str:
    lo, hi = fmt(col.min, spec), fmt(col.max, spec)
    return lo if lo == hi else f"{lo}–{hi}"


def _lid_cases(g: Table) -> str:
    n = g.count(deposit_at_lid=True)
    if not n:
        return "none"
    return f"{n} of {len(g)}: " + lid_listing(g.where(deposit_at_lid=True), slope=False)


def static_load(A: Archives, folder: str = "paper") -> str:
    """Per slope over every case of ``folder`` (``design.csv`` case rows): h_d, F_st over the
    downslope weight of the retained mass, F_st over the basal-friction limit (``-`` where the
    limit is <= 0 for every case), kappa_deposit, and the cases whose deposit reaches the lid."""
    d = A.folder(folder).design.where(level="case")
    rows = []
    for slope in sorted(set(d.slope)):
        g = d.where(slope=slope)
        limit = g.col("F_st_over_W_basal_limit")
        has_limit = np.isfinite(np.asarray(limit.values, float)).any()
        rows.append([f"{slope:g}", str(len(g)), _span(g.col("deposit_height"), ".2f"),
                     _span(g.col("F_st_over_W_downslope"), ".2f"),
                     _span(limit, ".0f" if limit.max > 100 else ".2f") if has_limit
                     else "– (limit ≤ 0)",
                     _span(g.col("kappa_deposit"), ".1f"), _lid_cases(g)])
    return markdown_table(["θ [°]", "cases", "h_d [m]", "F_st / (W sin θ)",
                           "F_st / W(sin θ − μ_b cos θ)", "κ_deposit", "deposit at the lid"],
                          rows)


def difference(table: Table, a: str, b: str) -> Column:
    """Column ``a`` minus column ``b`` over the rows of ``table`` (e.g. ``design_time`` -
    ``t0``: how long after first contact the design instant comes)."""
    return Column(table.col(a).values.astype(float) - table.col(b).values.astype(float),
                  f"{a}-{b}", table.source)


def friction_angle(mu: float) -> float:
    """The friction angle atan(mu) [deg]: the slope above which a Coulomb bed of friction
    ``mu`` cannot hold a block alone."""
    return math.degrees(math.atan(float(mu)))


def lid_listing(rows: Table, slope: bool = True) -> str:
    """The cases of ``rows`` as "35° closed, S/r 2, 3, 4; 40° closed, ..." (by slope; without
    the slope for the rows of one slope)."""
    parts = []
    for th in sorted(set(rows.slope)):
        g = rows.where(slope=th).sorted("slit_over_r")
        names = ["closed" if str(r["closed"]) == "True" else f"{r['slit_over_r']:g}" for r in g]
        closed = [n for n in names if n == "closed"]
        slits = [n for n in names if n != "closed"]
        text = ", ".join(closed + ([f"S/r {', '.join(slits)}"] if slits else []))
        parts.append(f"{th:g}° {text}" if slope else text)
    return "; ".join(parts)


def spearman(table: Table, a: str, b: str) -> tuple[float, float]:
    """(rho, two-sided p) of Spearman's rank correlation of columns ``a`` and ``b`` over the
    rows of ``table`` (scipy.stats.spearmanr): whether one falls as the other rises, without
    assuming a form."""
    from scipy.stats import spearmanr

    r = spearmanr(table.col(a).values.astype(float), table.col(b).values.astype(float))
    return float(r.statistic), float(r.pvalue)
