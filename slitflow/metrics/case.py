"""Metrics of one case folder (docs/case-folder.md) from its real LIGGGHTS output.

Reads ``case.json``, ``post/series.txt`` and the dump frames (streamed one frame at a time via
:func:`slitflow.io.iter_frames`, only the needed columns, so memory stays bounded) and applies
the pure definitions of :mod:`slitflow.metrics.core` (paper Section 3).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow import liggghts
from slitflow.metrics import core
from slitflow.metrics.config import DEFAULT, MetricsConfig

#: Order of the per-case columns in metrics.csv (the study-level ones are appended later).
COLUMNS = [
    "case", "slope", "slit_width", "slit_over_r", "closed", "replicate", "seed", "model",
    "rolling", "state", "reason", "t_end", "t0", "arch_height_over_Hbar", "pct_not_retained",
    "F_max_N", "F_max_N_ma", "M_max_x", "M_max_over", "F_over_F0", "F_over_Fst", "F_st_N",
    "F0_N", "t_lag", "t_lag_ma", "jammed", "passed_mass", "retained_mass", "released_mass",
    "mass_balance_error", "approach_depth", "approach_velocity", "front_velocity", "froude",
    "n_frames", "flags",
]

_NEED = ["type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass"]


@dataclass
class CaseResult:
    """Everything the report needs of one case: the metrics row and the curves to plot."""

    row: dict
    ok: bool
    arch: core.ArchResult | None = None
    series: pd.DataFrame | None = None
    flags: list[str] = field(default_factory=list)


def case_state(case_dir: Path) -> tuple[str, str | None]:
    """(state, reason) from ``status.json``; without one (a bare ``liggghts`` run) from the
    ``SLITFLOW_HALT`` line in ``log.liggghts``/``out.txt``; else ``("pending", None)``."""
    try:
        st = json.loads((case_dir / "status.json").read_text())
        if isinstance(st, dict) and "state" in st:
            return str(st.get("state")), st.get("reason")
    except (OSError, ValueError):
        pass
    for name in ("log.liggghts", "out.txt"):
        halt = liggghts.halt_line(liggghts.read_text(case_dir / name))
        if halt:
            return "done", halt["reason"]
    return "pending", None


def _frames(case_dir: Path, cols: list[str]):
    """Frames of the case, streamed; returns (reader, iterator). Private adapter around io."""
    from slitflow.io import iter_frames
    try:
        reader = iter_frames(str(case_dir / "post" / "particles_*.dump"), on_error="ignore",
                             columns=cols)
    except FileNotFoundError:
        return None
    return reader


def case_metrics(case_dir: str | Path, cfg: MetricsConfig = DEFAULT) -> CaseResult:
    """Compute one case's metrics row; a case that is not done comes back with ``ok=False``."""
    from slitflow.io.series import read_series

    case_dir = Path(case_dir)
    cj = json.loads((case_dir / "case.json").read_text())
    c, d = cj["case"], cj["derived"]
    row: dict = {k: math.nan for k in COLUMNS}
    row.update(case=c["id"], slope=c["slope"], slit_width=c["slit_width"],
               slit_over_r=c["slit_over_r"], closed=bool(c["closed"]),
               replicate=c.get("replicate", 1), seed=c.get("seed"), model=c.get("model"),
               rolling=c.get("rolling"), released_mass=d["released_mass"], flags="")
    state, reason = case_state(case_dir)
    row.update(state=state, reason=reason)
    flags: list[str] = []
    series_path = case_dir / "post" / "series.txt"
    if state != "done" or not series_path.exists():
        if state == "done":
            flags.append("no post/series.txt")
        row["flags"] = "; ".join(flags)
        return CaseResult(row, False, flags=flags)
    try:
        s = read_series(series_path, on_error="ignore")
    except Exception as exc:  # unreadable series: flag, never crash the report
        flags.append(f"series unreadable: {exc}")
        row["flags"] = "; ".join(flags)
        return CaseResult(row, False, flags=flags)
    if s.attrs.get("errors"):
        flags.append(f"series: {len(s.attrs['errors'])} bad line(s)")
    if len(s) == 0:
        flags.append("empty series")
        row["flags"] = "; ".join(flags)
        return CaseResult(row, False, flags=flags)

    t = s["time"].to_numpy(float)
    fm = core.force_metrics(t, s["fx"], s["fy"], s["fz"], s["mx"], s["my"], cfg)
    released = float(d["released_mass"])
    grain_mass = float(d["grain_mass"])
    pm = s["passed_mass"].to_numpy(float)
    s = s.assign(fx_ma=core.moving_average(t, s["fx"].to_numpy(float), cfg.ma_window),
                 pct_not_retained=100.0 * pm / released)
    row.update(t_end=float(t[-1]), t0=fm.t0, F_max_N=fm.F_max_N, F_max_N_ma=fm.F_max_N_ma,
               M_max_x=fm.M_max_x, M_max_over=fm.M_max_over, F_st_N=fm.F_st_N,
               F_over_Fst=fm.F_over_Fst, t_lag=fm.t_lag, t_lag_ma=fm.t_lag_ma,
               passed_mass=float(pm[-1]), pct_not_retained=100.0 * float(pm[-1]) / released)
    if reason != "quiescent":
        flags.append(f"not quiescent at the end (reason={reason}): F_st and %nr at end of run")

    # ---- frames: arch history, approach flow, mass balance (one frame in memory at a time)
    b = d["barrier"]
    diameter = 2.0 * float(d.get("contact", {}).get("radius", 0.0)) or \
        float(cj["parameters"]["particles"]["diameter"])
    geom = core.SlitGeometry(barrier_x=float(b["x"]), thickness=float(b["thickness"]),
                             height=float(b["height"]), slits=b.get("slits") or [],
                             diameter=diameter)
    cols = _NEED + (["omegax", "omegay", "omegaz"] if cfg.ke_rotational else [])
    dt = float(d["timestep"])
    times, history = [], []
    approach = core.ApproachFlow()
    last = None
    reader = _frames(case_dir, cols)
    n_frames = 0
    if reader is not None:
        for fr in reader:
            n_frames += 1
            tf = fr.timestep * dt
            g = fr["type"] == 1
            x, y, z = fr["x"][g], fr["y"][g], fr["z"][g]
            m = fr["mass"][g]
            v2 = fr["vx"][g] ** 2 + fr["vy"][g] ** 2 + fr["vz"][g] ** 2
            ke = 0.5 * m * v2
            if cfg.ke_rotational:
                w2 = fr["omegax"][g] ** 2 + fr["omegay"][g] ** 2 + fr["omegaz"][g] ** 2
                ke = ke + 0.5 * 0.4 * m * fr["radius"][g] ** 2 * w2
            if geom.slits:
                _, _, halted = core.interval_state(x, y, z, ke, geom, cfg)
                times.append(tf)
                history.append(halted)
            if not math.isnan(fm.t0) and tf < fm.t0:
                af = core.approach_from_frame(
                    x, z, fr["vx"][g], fr["radius"][g], barrier_x=geom.barrier_x,
                    diameter=diameter, slope_deg=float(c["slope"]), cfg=cfg)
                # keep the last frame before t0 whose gauge section holds grains
                if not math.isnan(af.depth) or math.isnan(approach.depth):
                    approach = af
            last = (fr.timestep, float(np.sum(m[x < float(d["gauge_x"])])))
        if reader.errors:
            flags.append(f"corrupt dump: {reader.errors[0]}"
                         + (f" (+{len(reader.errors) - 1} more)" if len(reader.errors) > 1
                            else ""))
    row["n_frames"] = n_frames
    if n_frames == 0:
        flags.append("no dump frames")
    if last is not None:
        step, retained = last
        k = int(np.searchsorted(s["step"].to_numpy(), step, side="right")) - 1
        passed_then = float(pm[k]) if k >= 0 else 0.0
        row["retained_mass"] = retained
        row["mass_balance_error"] = released - retained - passed_then
        if abs(row["mass_balance_error"]) > grain_mass:
            flags.append(f"mass balance off by {row['mass_balance_error']:.3g} kg "
                         f"(> one grain, {grain_mass:.3g} kg)")
    row.update(approach_depth=approach.depth, approach_velocity=approach.gauge_velocity,
               front_velocity=approach.front_velocity, froude=approach.froude)

    arch = None
    if geom.slits and not c["closed"]:
        arch = core.arch_from_history(np.array(times), np.array(history).reshape(-1,
                                      cfg.n_intervals), fm.t0, cfg)
        row["arch_height_over_Hbar"] = arch.arch_height_over_Hbar
        row["jammed"] = core.is_jammed(t, pm, grain_mass, arch.arch_height_over_Hbar, cfg)
    else:
        row["F_over_F0"] = 1.0
    row["flags"] = "; ".join(flags)
    return CaseResult(row, True, arch=arch, series=s, flags=flags)
