"""Study-level metrics: F_max^N / F_0^N across cases, replicate statistics, clogging probability.

F_0^N (paper Sec. 3, Fig. 6A) is the peak normal force of the *closed* barrier of the same slope
and contact settings (model, rolling); with several closed replicates the one of the same
replicate number is used, else their mean. A study without its own closed barrier can take
F_0 from a reference study's (:func:`fill_f0`). Replicates (same slope, S/r, slit count and
spacing, closed, model, rolling, different packing seed) give the mean and standard deviation
of every metric and the clogging probability k/n with a Wilson interval.

A study that sweeps fields (``[sweep.fields]``) has one column per swept field, named by its
dotted name (``contact.friction``; no metric column has a dot), after ``rolling``. Those columns
are part of the replicate group and of the closed case F0 is taken from: cases of another
friction are another point of the study, not replicates of this one.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.folders import StudyFolder, load_manifest
from slitflow.metrics import core, free_field
from slitflow.metrics.case import (
    COLUMNS,
    CaseResult,
    failed_result,
    metrics_from_tables,
    share_arrival,
)
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.tables import CaseReadError, read_case_folder

GROUP = ["slope", "slit_over_r", "slit_count", "slit_spacing", "closed", "model", "rolling"]
#: Metrics averaged over replicates.
NUMERIC = ["t0", "arch_height_over_Hbar", "pct_not_retained", "F_max_N", "F_max_N_avg",
           "F_max_N_ma", "M_max_x", "M_max_over", "M_max_over_avg", "F_over_F0", "F_over_Fst",
           "F_st_N", "t_lag", "t_lag_ma", "t_clog", "approach_depth", "approach_velocity",
           "front_velocity", "froude"]


#: Columns that describe a replicate group's outlet in the study's own measure (one value per
#: group): S/D50 and S/D_max of a grain-size distribution, the summed width and open area
#: ratio of a barrier given by its openings.
DESCRIBE = ["S_over_D50", "S_over_Dmax", "open_width", "open_area_ratio"]


def axis_columns(df: pd.DataFrame) -> list[str]:
    """The swept-field columns of a metrics table (their names are dotted field names)."""
    return [c for c in df.columns if "." in str(c)]


def group_columns(df: pd.DataFrame) -> list[str]:
    """What makes two rows replicates: :data:`GROUP` and every swept field."""
    return GROUP + axis_columns(df)


def _with_axes(study: dict, rows: list[dict]) -> list[str]:
    """Put each case's swept-field values (study.json ``axes`` and case ``axes``) into its row;
    returns the columns in :data:`COLUMNS` order with the swept fields after ``rolling``."""
    axes = [a for a in study.get("axes", []) if isinstance(a, dict)]
    entries = {c["id"]: c.get("axes") or {} for c in study["cases"]}
    for row in rows:
        values = entries.get(row["case"], {})
        for a in axes:
            row[a["field"]] = values.get(a["name"], math.nan)
    at = COLUMNS.index("rolling") + 1
    return COLUMNS[:at] + [a["field"] for a in axes] + COLUMNS[at:]


def table_source(study_dir: Path, cfg: MetricsConfig):
    """``load(entry) -> CaseTables`` for a study folder, or for an archive (``archive.json``).

    Why one function: ``report`` treats both the same from here on; only stage (a) differs
    (parse the dumps of a run folder, or read the stored tables of an archive).
    """
    from slitflow.archive.layout import is_archive

    if is_archive(study_dir):
        from slitflow.archive.read import ArchiveReader
        return ArchiveReader(study_dir, cfg).load

    def load(entry: dict):
        return read_case_folder(StudyFolder(study_dir).folder(entry).path, cfg)
    return load


def compute_study(study_dir: str | Path, cfg: MetricsConfig = DEFAULT,
                  progress=None) -> tuple[pd.DataFrame, dict[str, CaseResult]]:
    """The paper's metrics of every case of a study or archive, one row each.

    Parameters
    ----------
    study_dir : path
        A run study folder (its dumps are parsed) or an archive (its stored tables are read).
    cfg : MetricsConfig
        The metric settings (``docs/metrics.md``; the ``slitflow report`` options).
    progress : callable, optional
        Called with each case id before the case is computed.

    Returns
    -------
    metrics : pandas.DataFrame
        ``metrics.csv``: one row per case in :data:`COLUMNS` order (SI: N, N m, kg, s), F/F0
        filled in from the closed barrier of the same slope.
    results : dict of str to CaseResult
        Per case id: the row, the arch, the series and the flags.

    Notes
    -----
    A case whose inputs are missing or unusable gets a row with the reason rather than
    stopping the study: one damaged case never hides the others.

    Examples
    --------
    >>> metrics, results = compute_study("docs/reproduction/multislit_sp05")  # doctest: +SKIP
    >>> metrics[["case", "slit_count", "pct_not_retained"]]  # doctest: +SKIP
    """
    study_dir = Path(study_dir)
    study = load_manifest(study_dir)
    load = table_source(study_dir, cfg)
    results: dict[str, CaseResult] = {}
    for entry in study["cases"]:
        if progress:
            progress(entry["id"])
        try:
            results[entry["id"]] = metrics_from_tables(load(entry), cfg)
        except CaseReadError as exc:
            results[entry["id"]] = failed_result(entry["id"], entry, exc.state, str(exc))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            # data that passed the readers but not the definitions: flag, go on
            results[entry["id"]] = failed_result(entry["id"], entry, "invalid",
                                                 f"metrics failed: {type(exc).__name__}: {exc}")
    rows = [r.row for r in results.values()]
    columns = _with_axes(study, rows)
    extra = [k for r in rows for k in r if k not in columns]  # the per-opening columns
    df = pd.DataFrame(rows, columns=columns + list(dict.fromkeys(extra)))
    fill_f0(df)
    share_arrival(df, results, cfg)
    free_field.pair_free_field(df)
    return df, results


def _closed_cases(df: pd.DataFrame) -> pd.DataFrame:
    ok = df["state"] == "done"
    return df[ok & df["closed"].astype(bool) & df["F_max_N"].notna()]


def fill_f0(df: pd.DataFrame, reference: pd.DataFrame | None = None) -> list[str]:
    """F0_N and F_over_F0 in place, from the closed case of the same slope/model/rolling.

    Where ``df`` has no such closed case, the one of ``reference`` (another study's metrics,
    e.g. the single-slit study a several-slit study is compared with) is used. Returns the
    cases whose F0 came from ``reference``.
    """
    own = _closed_cases(df)
    other = _closed_cases(reference) if reference is not None else own.iloc[0:0]
    borrowed = []

    axes = axis_columns(df)

    def matching(closed: pd.DataFrame, r) -> pd.DataFrame:
        same = (np.isclose(closed["slope"].astype(float), float(r["slope"]))
                & (closed["model"] == r["model"]) & (closed["rolling"] == r["rolling"]))
        for c in axes:  # the closed barrier of the same swept-field point
            same &= (closed[c] == r[c]) if c in closed else False
        return closed[same]

    for i, r in df.iterrows():
        if isinstance(r.get("free_field"), (bool, np.bool_)) and r["free_field"]:
            continue  # a barrier-less companion has no F0
        same = matching(own, r)
        if same.empty:
            same = matching(other, r)
            if same.empty:
                continue
            borrowed.append(str(r["case"]))
        rep = same[same["replicate"] == r["replicate"]]
        f0 = float((rep if not rep.empty else same)["F_max_N"].mean())
        df.at[i, "F0_N"] = f0
        if bool(r["closed"]):
            df.at[i, "F_over_F0"] = 1.0
        elif f0 > 0 and not math.isnan(float(r["F_max_N"])):
            df.at[i, "F_over_F0"] = float(r["F_max_N"]) / f0
    return borrowed


#: The barrier layout of a table written before it had one: a single slit.
ONE_SLIT = {"slit_count": 1, "slit_spacing": 0.0}


def _with_layout(df: pd.DataFrame) -> pd.DataFrame:
    missing = {k: v for k, v in ONE_SLIT.items() if k not in df}
    return df.assign(**missing) if missing else df


def replicate_keys(df: pd.DataFrame) -> list[tuple]:
    """The replicate group (:func:`group_columns`) of each row, S/r rounded as the summary
    rounds it; a swept field is part of the key as (name, value)."""
    df = _with_layout(df)
    axes = {c: [(c, v) for v in df[c]] for c in axis_columns(df)}
    keyed = df[GROUP].assign(**axes).assign(
        slit_over_r=df["slit_over_r"].astype(float).round(6),
        slit_spacing=df["slit_spacing"].astype(float).round(6))
    return [tuple(r) for r in keyed.itertuples(index=False)]


def replicate_summary(df: pd.DataFrame, cfg: MetricsConfig = DEFAULT) -> pd.DataFrame:
    """The replicates of a study pooled: one row per set of cases that differ only in the seed.

    Parameters
    ----------
    df : pandas.DataFrame
        Metrics rows (:func:`compute_study`, or ``metrics.csv`` read back).
    cfg : MetricsConfig
        The settings (its ``confidence`` is the Wilson interval's).

    Returns
    -------
    pandas.DataFrame
        ``replicates.csv``: per (slope, S/r, slit layout, closed, model, rolling, swept
        fields): ``n``, ``<metric>_mean`` and ``<metric>_std``, and for open barriers the
        clogging probability (jammed / finished replicates) with its Wilson interval.

    Examples
    --------
    >>> import pandas as pd
    >>> summary = replicate_summary(pd.read_csv("docs/reproduction/paper/metrics.csv"))
    >>> len(summary), int(summary["n"].max())
    (50, 1)
    """
    done = df[df["state"] == "done"]
    if "free_field" in done:  # a barrier-less companion is no replicate of a barrier case
        done = done[~free_field.companion_mask(done["free_field"])]
    done = _with_layout(done.copy())
    if done.empty:
        return pd.DataFrame()
    done["slit_over_r"] = done["slit_over_r"].astype(float).round(6)
    done["slit_spacing"] = done["slit_spacing"].astype(float).round(6)
    rows = []
    group = group_columns(done)
    for key, g in done.groupby(group, dropna=False, sort=True):
        r = dict(zip(group, key, strict=True))
        r.update({c: g[c].iloc[0] for c in DESCRIBE if c in g})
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
