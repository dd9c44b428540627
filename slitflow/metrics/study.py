"""Study-level metrics: F_max^N / F_0^N across cases, replicate statistics, clogging probability.

F_0^N (paper Sec. 3, Fig. 6A) is the peak normal force of the *closed* barrier of the same slope
and contact settings (model, rolling); with several closed replicates the one of the same
replicate number is used, else their mean. Replicates (same slope, S/r, closed, model, rolling,
different packing seed) give the mean and standard deviation of every metric and the clogging
probability k/n with a Wilson interval.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.metrics import core
from slitflow.metrics.case import COLUMNS, CaseResult, case_metrics
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.study.manifest import load_manifest

GROUP = ["slope", "slit_over_r", "closed", "model", "rolling"]
#: Metrics averaged over replicates.
NUMERIC = ["t0", "arch_height_over_Hbar", "pct_not_retained", "F_max_N", "F_max_N_ma",
           "M_max_x", "M_max_over", "F_over_F0", "F_over_Fst", "F_st_N", "t_lag", "t_lag_ma",
           "approach_depth", "approach_velocity", "front_velocity", "froude"]


def compute_study(study_dir: str | Path, cfg: MetricsConfig = DEFAULT,
                  progress=None) -> tuple[pd.DataFrame, dict[str, CaseResult]]:
    """Metrics of every case of a study (one row each, ``COLUMNS`` order), F/F0 filled in."""
    study_dir = Path(study_dir)
    study = load_manifest(study_dir)
    results: dict[str, CaseResult] = {}
    for entry in study["cases"]:
        cdir = study_dir / entry["dir"]
        if progress:
            progress(entry["id"])
        if not (cdir / "case.json").exists():
            row = {k: math.nan for k in COLUMNS}
            row.update({k: entry.get(k) for k in ("slope", "slit_width", "slit_over_r", "closed",
                                                  "replicate", "seed", "model", "rolling")})
            row.update(case=entry["id"], state="missing", reason=None,
                       flags="case folder or case.json missing")
            results[entry["id"]] = CaseResult(row, False, flags=[row["flags"]])
            continue
        results[entry["id"]] = case_metrics(cdir, cfg)
    df = pd.DataFrame([r.row for r in results.values()], columns=COLUMNS)
    fill_f0(df)
    return df, results


def fill_f0(df: pd.DataFrame) -> None:
    """F0_N and F_over_F0 in place, from the closed case of the same slope/model/rolling."""
    ok = df["state"] == "done"
    closed = df[ok & df["closed"].astype(bool) & df["F_max_N"].notna()]
    for i, r in df.iterrows():
        same = closed[np.isclose(closed["slope"].astype(float), float(r["slope"]))
                      & (closed["model"] == r["model"]) & (closed["rolling"] == r["rolling"])]
        if same.empty:
            continue
        rep = same[same["replicate"] == r["replicate"]]
        f0 = float((rep if not rep.empty else same)["F_max_N"].mean())
        df.at[i, "F0_N"] = f0
        if bool(r["closed"]):
            df.at[i, "F_over_F0"] = 1.0
        elif f0 > 0 and not math.isnan(float(r["F_max_N"])):
            df.at[i, "F_over_F0"] = float(r["F_max_N"]) / f0


def replicate_summary(df: pd.DataFrame, cfg: MetricsConfig = DEFAULT) -> pd.DataFrame:
    """Per (slope, S/r, closed, model, rolling): n, mean/std of each metric, clogging probability
    (jammed replicates / finished replicates) with its Wilson interval (open barriers only)."""
    done = df[df["state"] == "done"].copy()
    if done.empty:
        return pd.DataFrame()
    done["slit_over_r"] = done["slit_over_r"].astype(float).round(6)
    rows = []
    for key, g in done.groupby(GROUP, dropna=False, sort=True):
        r = dict(zip(GROUP, key, strict=True))
        r["n"] = len(g)
        for m in NUMERIC:
            v = pd.to_numeric(g[m], errors="coerce") if m in g else pd.Series(dtype=float)
            r[f"{m}_mean"] = float(v.mean()) if v.notna().any() else math.nan
            r[f"{m}_std"] = float(v.std(ddof=1)) if v.notna().sum() > 1 else math.nan
        if not bool(r["closed"]):
            jam = g["jammed"].dropna().astype(bool)
            p, lo, hi = core.wilson_interval(int(jam.sum()), len(jam), cfg.confidence)
            r.update(n_jammed=int(jam.sum()), clog_probability=p, clog_ci_low=lo,
                     clog_ci_high=hi)
        else:
            r.update(n_jammed=math.nan, clog_probability=math.nan, clog_ci_low=math.nan,
                     clog_ci_high=math.nan)
        rows.append(r)
    return pd.DataFrame(rows)
