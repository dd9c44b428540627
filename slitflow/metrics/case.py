"""Metrics of one case: stage (b), per-case tables -> one metrics row (paper Section 3).

The tables come from :func:`slitflow.metrics.tables.read_case_folder` (a run folder's real
LIGGGHTS output) or from an archive (:mod:`slitflow.archive`); this module does not know which,
so ``slitflow report`` gives the same row for both. The definitions are the pure functions of
:mod:`slitflow.metrics.core`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.folders import Derived
from slitflow.metrics import core, design, free_field
from slitflow.metrics.classes import class_rows
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.load_frames import LoadTable, load_columns
from slitflow.metrics.openings import opening_columns, opening_rows, openings_of
from slitflow.metrics.tables import (
    CaseTables,
    above_bed,
    case_geometry,
    read_case_folder,
    read_state,
    reference_sizes,
)

#: Order of the per-case columns in metrics.csv (the study-level ones are appended later).
COLUMNS = [
    "case", "slope", "slit_width", "slit_over_r", "S_over_D50", "S_over_Dmax", "slit_count",
    "slit_spacing", "open_width", "open_area_ratio", "closed", "replicate", "seed", "model",
    "rolling", "state", "reason", "t_end", "t0", "arch_height_over_Hbar", "pct_not_retained",
    "F_max_N", "F_max_N_avg", "F_max_N_ma", "M_max_x", "M_max_over", "M_max_over_avg",
    "F_over_F0", "F_over_Fst", "F_st_N", "F0_N", "t_lag", "t_lag_ma", "jammed", "t_clog",
    "passed_mass", "retained_mass", "released_mass", "mass_balance_error", "approach_depth",
    "approach_velocity", "front_velocity", "froude", "approach_source",
    *design.COLUMNS, *free_field.COLUMNS,
    "n_frames", "flags",
]

#: Flag prefixes that mark a case as flagged in report.md (a problem with its data, not a note).
PROBLEMS = ("corrupt", "series", "mass balance", "no dump", "case.h5", "case.json",
            "status.json", "no post/series.txt", "empty series", "dump lacks", "archive",
            "passed_particles.txt")


@dataclass
class CaseResult:
    """Everything the report needs of one case: the metrics row and the curves to plot."""

    row: dict
    ok: bool
    arch: core.ArchResult | None = None
    series: pd.DataFrame | None = None
    flags: list[str] = field(default_factory=list)
    #: Per opening of a barrier given by its openings (:mod:`slitflow.metrics.openings`);
    #: ``series`` then has the columns passed_mass_o<k>, the mass passed through each.
    openings: list[dict] = field(default_factory=list)
    #: Per size class of a grain-size distribution (:mod:`slitflow.metrics.classes`).
    classes: list[dict] = field(default_factory=list)
    #: The approach gauge's rows (time, count, vx, depth above the bed) with the grain size
    #: and slope, when the deck printed them: what :func:`share_arrival` measures again at
    #: the front's arrival time of the closed reference.
    gauge: dict | None = None
    #: The barrier-load frames of ``output.barrier_pressure``
    #: (:class:`slitflow.metrics.load_frames.LoadTable`), None without them.
    load: LoadTable | None = None

    @property
    def problems(self) -> list[str]:
        return [f for f in self.flags if f.startswith(PROBLEMS)]


def case_state(case_dir: Path) -> tuple[str, str | None]:
    """(state, reason) from ``status.json``; without one (a bare ``liggghts`` run) from the
    ``SLITFLOW_HALT`` line in ``log.liggghts``/``out.txt``; else ``("pending", None)``."""
    state, reason, _, _ = read_state(Path(case_dir))
    return state, reason


def blank_row(case_id: str, entry: dict | None = None) -> dict:
    """A metrics row of NaNs, with the study.json fields of the case when known."""
    row: dict = {k: math.nan for k in COLUMNS}
    row.update({k: (entry or {}).get(k) for k in ("slope", "slit_width", "slit_over_r",
                                                   "closed", "replicate", "seed", "model",
                                                   "rolling")})
    row.update(case=case_id, state="missing", reason=None, flags="", approach_source="",
               free_field=bool((entry or {}).get("free_field")))
    return row


def barrier_layout(cj: dict) -> dict:
    """slit_count, slit_spacing [m], open_width [m] (the summed width of the slits, 0 for a
    closed barrier) and open_area_ratio (the outlets' area over the barrier's, W H) of a case:
    what tells a one-slit barrier from a several-slit one of the same slit width, what makes
    barriers with different slit counts comparable, and what describes a barrier given by its
    openings (their count, summed width and area) better than its narrowest opening."""
    p = cj.get("parameters", {})
    b = p.get("barrier", {}) or {}
    g = p.get("geometry", {}) or {}
    c = cj["case"]
    closed = bool(c["closed"])
    face = float(g.get("width", math.nan)) * float(g.get("height", math.nan))
    has_derived = isinstance(cj.get("derived"), dict) and bool(cj["derived"])
    declared = openings_of(cj) if has_derived else []
    shut = Derived.of(cj).barrier.shut_openings
    if shut:  # the closed reference of a barrier given by its openings: the same, shut
        return {"slit_count": len(shut), "slit_spacing": 0.0, "open_width": 0.0,
                "open_area_ratio": 0.0}
    if declared:  # a barrier given by its openings: their count and summed width in y
        width = 0.0 if closed else sum(o[1] - o[0] for o in declared)
        area = 0.0 if closed else sum((o[1] - o[0]) * (o[3] - o[2]) for o in declared)
        return {"slit_count": len(declared), "slit_spacing": 0.0, "open_width": width,
                "open_area_ratio": area / face}
    count = int(b.get("slit_count", 1))
    spacing = float(b.get("slit_spacing", 0.0)) if count > 1 else 0.0
    width = 0.0 if closed else count * float(c["slit_width"])
    return {"slit_count": count, "slit_spacing": spacing, "open_width": width,
            "open_area_ratio": width / float(g.get("width", math.nan))}


def failed_result(case_id: str, entry: dict | None, state: str, reason: str) -> CaseResult:
    """A case that cannot be evaluated at all (unusable case.json, not in an archive, ...)."""
    row = blank_row(case_id, entry)
    row.update(state=state, flags=reason)
    return CaseResult(row, False, flags=[reason])


def _approach(t: CaseTables, s: pd.DataFrame, t0: float,
              cfg: MetricsConfig) -> tuple[core.ApproachFlow, str]:
    """From the series' gauge columns when the deck printed them, else from the frames: the
    last frame before t0 whose gauge section holds grains (else the last frame before t0)."""
    c = t.case_json["case"]
    _, diameter = case_geometry(t.case_json)
    if {"ap_count", "ap_vx", "ap_depth"} <= set(s.columns):
        return core.approach_from_series(s["time"], s["ap_count"], s["ap_vx"],
                                         above_bed(s["ap_depth"], t.case_json), t0,
                                         diameter=diameter, slope_deg=float(c["slope"]),
                                         cfg=cfg), "series"
    fr = t.frames
    out = core.ApproachFlow()
    if fr is None or math.isnan(t0):
        return out, "frames"
    before = np.flatnonzero(fr.time < t0)
    if not before.size:
        return out, "frames"
    depth = above_bed(fr.ap_depth, t.case_json)
    occupied = before[~np.isnan(depth[before])]
    k = int(occupied[-1] if occupied.size else before[-1])
    out.depth, out.gauge_velocity = float(depth[k]), float(fr.ap_vx[k])
    out.front_velocity = float(fr.front_vx[k])
    if out.depth > 0:
        out.froude = out.front_velocity / math.sqrt(
            core.G * out.depth * math.cos(math.radians(float(c["slope"]))))
    return out, "frames"


def metrics_from_tables(t: CaseTables, cfg: MetricsConfig = DEFAULT) -> CaseResult:
    """Stage (b): one case's metrics row from its tables.

    Parameters
    ----------
    t : CaseTables
        The case's tables (:func:`~slitflow.metrics.tables.read_case_folder`, or an archive's).
    cfg : MetricsConfig
        The metric settings (``docs/metrics.md``).

    Returns
    -------
    CaseResult
        The row (``COLUMNS``), the arch, the series with its derived columns, the flags, the
        rows per opening and per size class and the approach gauge's series; ``ok=False``
        for a case that is not done.

    Notes
    -----
    The steps, each filling its columns of the row: what the case is, the force and passed
    mass, the mass balance, the approach flow, the design numbers, the arch and the jam, per
    opening and per size class.
    """
    cj = t.case_json
    c, d = cj["case"], Derived.of(cj)
    row = _case_columns(t, cj)
    flags = list(t.flags)
    if t.state != "done" or t.series is None or len(t.series) == 0:
        if t.state == "done" and t.series is not None:
            flags.append("empty series")
        row["flags"] = "; ".join(flags)
        return CaseResult(row, False, flags=flags)
    s, fm = _force_columns(row, t.series, d, cfg)
    if t.reason != "quiescent":
        flags.append(f"not quiescent at the end (reason={t.reason}): F_st and %nr at end of run")
    _mass_balance_columns(row, t, s, d, flags)
    gauge = _approach_columns(row, t, s, fm.t0, cfg)
    _design_columns(row, t, flags)
    arch = _arch_columns(row, t, s, fm.t0, d, cfg, flags)
    per_opening, curves = [], None
    if openings_of(cj) and not c["closed"]:
        per_opening, curves = opening_rows(cj, t.passed, t.final, float(d.released_mass), cfg,
                                           s["time"].to_numpy(float))
        row.update(opening_columns(per_opening))
        if t.passed is None:
            flags.append("no passed_particles.txt: passed mass per opening is 0")
    per_class = class_rows(cj, t.passed, t.final)
    if t.load is not None:  # output.barrier_pressure: where the load acts on the face
        row.update(load_columns(t.load))
        flags += t.load.flags
    if free_field.is_companion(cj):  # no barrier: its own row reports the free-field flow
        depth = above_bed(s["ff_depth"], cj) if "ff_depth" in s else None
        flags[:] = [f for f in flags if not f.startswith("design:")]  # no barrier to design
        flags += free_field.companion_columns(row, s, cj, depth)
        arch = None
    row["flags"] = "; ".join(flags)
    if curves is not None:
        s = s.assign(**{f"passed_mass_o{k + 1}": curve for k, curve in enumerate(curves)})
    return CaseResult(row, True, arch=arch, series=s, flags=flags, openings=per_opening,
                      classes=per_class, gauge=gauge, load=t.load)


def _case_columns(t: CaseTables, cj: dict) -> dict:
    """The row's columns that say which case it is (slope, slit, barrier, replicate, ...)."""
    c = cj["case"]
    row = blank_row(c["id"])
    row.update(slope=c["slope"], slit_width=c["slit_width"], slit_over_r=c["slit_over_r"],
               **barrier_layout(cj), closed=bool(c["closed"]),
               replicate=c.get("replicate", 1), seed=c.get("seed"),
               model=c.get("model"), rolling=c.get("rolling"),
               free_field=bool(c.get("free_field")),
               released_mass=Derived.of(cj).released_mass, state=t.state, reason=t.reason)
    d50, d_max = reference_sizes(cj)
    row.update(S_over_D50=float(c["slit_width"]) / d50, S_over_Dmax=float(c["slit_width"]) / d_max)
    return row


def _force_columns(row: dict, s: pd.DataFrame, d: Derived, cfg: MetricsConfig
                   ) -> tuple[pd.DataFrame, core.ForceMetrics]:
    """The force, moment and passed-mass columns; returns the series with its moving average
    and %nr columns, and the force metrics."""
    tt = s["time"].to_numpy(float)
    fm = core.force_metrics(tt, s["fx"], s["fy"], s["fz"], s["mx"], s["my"], cfg)
    f_avg, m_avg = core.averaged_peaks(s["fx_avg"] if "fx_avg" in s else None,
                                       s["my_avg"] if "my_avg" in s else None)
    released = float(d.released_mass)
    pm = s["passed_mass"].to_numpy(float)
    s = s.assign(fx_ma=core.moving_average(tt, s["fx"].to_numpy(float), cfg.ma_window),
                 pct_not_retained=100.0 * pm / released)
    row.update(t_end=float(tt[-1]), t0=fm.t0, F_max_N=fm.F_max_N, F_max_N_ma=fm.F_max_N_ma,
               F_max_N_avg=f_avg, M_max_x=fm.M_max_x, M_max_over=fm.M_max_over,
               M_max_over_avg=m_avg, F_st_N=fm.F_st_N, F_over_Fst=fm.F_over_Fst,
               t_lag=fm.t_lag, t_lag_ma=fm.t_lag_ma, passed_mass=float(pm[-1]),
               pct_not_retained=100.0 * float(pm[-1]) / released)
    return s, fm


def _mass_balance_columns(row: dict, t: CaseTables, s: pd.DataFrame, d: Derived,
                          flags: list[str]) -> None:
    """Frames, retained mass and the mass balance at the last frame, flagged when it is off
    by more than one grain (with a distribution the largest, from the dump's masses)."""
    grain_mass = float(d.grain_mass)
    largest = grain_mass
    if d.grading is not None and t.final is not None and "mass" in t.final.columns:
        largest = max(grain_mass, float(np.max(t.final.columns["mass"], initial=0.0)))
    fr = t.frames
    n_frames = 0 if fr is None else len(fr)
    row["n_frames"] = n_frames
    if n_frames == 0:
        flags.append("no dump frames")
        return
    pm = s["passed_mass"].to_numpy(float)
    k = int(np.searchsorted(s["step"].to_numpy(), fr.step[-1], side="right")) - 1
    passed_then = float(pm[k]) if k >= 0 else 0.0
    row["retained_mass"] = float(fr.retained_mass[-1])
    row["mass_balance_error"] = float(d.released_mass) - row["retained_mass"] - passed_then
    if abs(row["mass_balance_error"]) > largest:
        flags.append(f"mass balance off by {row['mass_balance_error']:.3g} kg "
                     f"(> one grain, {largest:.3g} kg)")


def _approach_columns(row: dict, t: CaseTables, s: pd.DataFrame, t0: float,
                      cfg: MetricsConfig) -> dict | None:
    """The approach flow's columns (:func:`_approach`); returns the gauge's series when they
    came from it (what the report's approach figures draw), else None."""
    cj = t.case_json
    ap, source = _approach(t, s, t0, cfg)
    gauge = None
    if source == "series":
        gauge = {"t": s["time"].to_numpy(float), "count": s["ap_count"].to_numpy(float),
                 "vx": s["ap_vx"].to_numpy(float),
                 "depth": above_bed(s["ap_depth"], cj), "diameter": case_geometry(cj)[1],
                 "slope": float(cj["case"]["slope"])}
    row.update(approach_depth=ap.depth, approach_velocity=ap.gauge_velocity,
               front_velocity=ap.front_velocity, froude=ap.froude, approach_source=source)
    return gauge


def _design_columns(row: dict, t: CaseTables, flags: list[str]) -> None:
    """The design numbers (:mod:`slitflow.metrics.design`); an older case.json without what
    they need leaves them out with a flag, the metrics still count."""
    try:
        dn = design.design_numbers(t, row)
    except (KeyError, TypeError, ValueError) as exc:
        flags.append(f"design: not computed ({type(exc).__name__}: {exc})")
    else:
        row.update(dn.columns())
        flags += [f"design: {f}" for f in dn.flags]


def _arch_columns(row: dict, t: CaseTables, s: pd.DataFrame, t0: float, d: Derived,
                  cfg: MetricsConfig, flags: list[str]) -> core.ArchResult | None:
    """The arch height, jammed and t_clog of an open barrier (F/F0 = 1 for a closed one,
    which has no arch); returns the arch."""
    geom, _ = case_geometry(t.case_json)
    if not geom.slits or t.case_json["case"]["closed"]:
        row["F_over_F0"] = 1.0
        return None
    fr = t.frames
    if fr is None:
        fr_times, halted = np.zeros(0), np.zeros((0, cfg.n_intervals), bool)
    else:
        ke = fr.ke + fr.ke_rot if cfg.ke_rotational else fr.ke
        if cfg.ke_rotational and len(fr) and np.isnan(fr.ke_rot).all():
            flags.append("dump has no omega columns: --ke-rotational ignored")
            ke = fr.ke
        fr_times, halted = fr.time, core.halted_intervals(fr.count, ke, cfg)
    arch = core.arch_from_history(fr_times, halted.reshape(-1, cfg.n_intervals), t0, cfg)
    tt, pm = s["time"].to_numpy(float), s["passed_mass"].to_numpy(float)
    grain_mass, released = float(d.grain_mass), float(d.released_mass)
    row["arch_height_over_Hbar"] = arch.arch_height_over_Hbar
    row["jammed"] = core.is_jammed(tt, pm, grain_mass, arch.arch_height_over_Hbar, cfg,
                                   released_mass=released)
    if row["jammed"]:
        row["t_clog"] = core.clog_time(tt, pm, grain_mass, cfg)
    return arch


def case_metrics(case_dir: str | Path, cfg: MetricsConfig = DEFAULT) -> CaseResult:
    """Both stages on one run folder (a case.json that cannot be used gives a flagged row)."""
    from slitflow.metrics.tables import CaseReadError

    case_dir = Path(case_dir)
    try:
        tables = read_case_folder(case_dir, cfg)
    except CaseReadError as exc:
        return failed_result(case_dir.name, None, exc.state, str(exc))
    return metrics_from_tables(tables, cfg)


def share_arrival(df: pd.DataFrame, results: dict[str, CaseResult],
                  cfg: MetricsConfig = DEFAULT) -> list[str]:
    """The approach flow of each open case measured up to the front's arrival at the barrier
    plane, which its closed reference records, in place (``df`` and the results' rows).

    Why: the approach metrics end at t0, the first force on the barrier. For a closed barrier
    that is the moment the front reaches the barrier's plane; an open barrier feels nothing
    while the front's leading grains run into an opening, so its t0 comes later, and the front
    speed (the gauge distance over the travel time to t0) and Fr come out lower though the flow
    is the same: with the same packing, bed and deck upstream, an open case and its closed
    reference of the same slope, contact setting, swept-field point and packing seed run alike
    until the front arrives. The closed reference's t0 is that arrival; the open case's own t0
    (a paper metric) stays. Returns the cases whose approach was measured so."""
    done = df[df["state"] == "done"]
    keys = ["slope", "model", "rolling", "seed", *[c for c in df.columns if "." in str(c)]]
    closed = {tuple(r[k] for k in keys): r for _, r in done[done["closed"].astype(bool)]
              .iterrows()}
    changed = []
    for i, r in done[~done["closed"].astype(bool)].iterrows():
        ref = closed.get(tuple(r[k] for k in keys))
        res = results.get(r["case"])
        if ref is None or res is None or res.gauge is None or not ref["t0"] <= r["t0"]:
            continue
        g = res.gauge
        ap = core.approach_from_series(g["t"], g["count"], g["vx"], g["depth"],
                                       float(ref["t0"]), diameter=g["diameter"],
                                       slope_deg=g["slope"], cfg=cfg)
        values = {"approach_depth": ap.depth, "approach_velocity": ap.gauge_velocity,
                  "front_velocity": ap.front_velocity, "froude": ap.froude,
                  "approach_source": f"series to t0 of {ref['case']}"}
        for k, v in values.items():
            df.at[i, k] = v
        res.row.update(values)
        changed.append(str(r["case"]))
    return changed
