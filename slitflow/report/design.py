"""The report's design part: ``design.csv`` and the "Design" section of ``report.md``.

Everything comes from the metrics table (``metrics.csv`` columns, so from an archive alone):
the clogging fits and survival curves of :mod:`slitflow.metrics.clogging` and the per-case
design numbers of :mod:`slitflow.metrics.design` (``docs/design.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd

from slitflow.metrics import clogging, design, free_field
from slitflow.metrics.config import MetricsConfig
from slitflow.report.tables import (
    ANGLE,
    COUNT,
    MISSING,
    RATIO,
    STATISTIC,
    format_column,
    format_value,
    markdown,
)

#: Per-case columns of design.csv (level "case").
CASE_COLUMNS = ["source", "case", "seed", "slope", "slit_over_r", "S_over_D", "closed", "state",
                "jammed", "t_clog", "t_end", "pct_not_retained", "arch_height_over_Hbar",
                "froude", "approach_velocity", "approach_depth", "F_max_N", "F_st_N",
                *design.COLUMNS, *free_field.COLUMNS]


#: Per-slope columns of design.csv (level "slope"), present whether or not a fit succeeded.
FIT_COLUMNS = ["slope", "model", "fit_slope_min", "fit_slope_max", "n", "n_clogged",
               "status",
               *(f"Sc_over_D_{t}{e}" for t in ("50", "90")
                 for e in ("", "_low", "_high", "_set")),
               "bracket_low", "bracket_high", "deviance", "null_deviance", "aic", "mcfadden_r2",
               "b_const", "b_S_over_D", "b_covariate", "b_covariate_low", "b_covariate_high",
               "b_covariate_p_lr"]


def case_table(metrics: pd.DataFrame) -> pd.DataFrame:
    """The design numbers of every finished case."""
    d = metrics[metrics["state"] == "done"]
    d = d.assign(S_over_D=d["slit_over_r"].astype(float) / 2)
    return d[[c for c in CASE_COLUMNS if c in d]].reset_index(drop=True)


@dataclass
class DesignTables:
    """The design part of a report.

    Attributes
    ----------
    fits : pandas.DataFrame
        One row per slope and model: the "slope" rows of ``design.csv``.
    models : list of SlopeFit
        The fitted models behind those rows, which the design chart draws.
    cases : pandas.DataFrame
        The per-case design numbers.
    csv : pandas.DataFrame
        Both tables stacked with a ``level`` column, "slope" or "case": ``design.csv``.

    Examples
    --------
    >>> import pandas as pd
    >>> from slitflow.metrics.config import DEFAULT
    >>> t = design_table(pd.read_csv("docs/reproduction/paper/metrics.csv"), DEFAULT)
    >>> sorted(t.csv["level"].unique()), len(t.cases)
    (['case', 'slope'], 50)
    """

    fits: pd.DataFrame
    models: list[clogging.SlopeFit]
    cases: pd.DataFrame
    csv: pd.DataFrame


def design_table(metrics: pd.DataFrame, cfg: MetricsConfig) -> DesignTables:
    """The per-slope fits and the per-case numbers of a study, fitted once for the table, the
    report section and the design chart.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Metrics rows (``metrics.csv``, pooled with the ``--pool`` studies).
    cfg : MetricsConfig
        The settings (confidence, ``covariate_slopes``, ``clog_min_retained``).

    Returns
    -------
    DesignTables
        ``fits``, ``models``, ``cases`` and ``design.csv`` as ``csv``.

    Examples
    --------
    >>> import pandas as pd
    >>> from slitflow.metrics.config import DEFAULT
    >>> t = design_table(pd.read_csv("docs/reproduction/paper/metrics.csv"), DEFAULT)
    >>> len(t.models) == len(t.fits)
    True
    """
    models = clogging.slope_fits(metrics, cfg.confidence, cfg.covariate_slopes)
    fits = clogging.fits_table(models).reindex(columns=FIT_COLUMNS)
    cases = case_table(metrics)
    both = pd.concat([fits.assign(level="slope"), cases.assign(level="case")],
                     ignore_index=True)
    both = both[["level"] + [c for c in both.columns if c != "level"]]
    return DesignTables(fits, models, cases, both)


def _fmt(v, q=RATIO) -> str:
    return format_value(v, q)


def _critical(r, tag: str) -> str:
    """The estimate and its profile-likelihood set as ``design.csv`` writes it (pieces joined
    by ∪, open ends as inf)."""
    if r.get("status") != "fitted":
        return MISSING
    pieces = r.get(f"Sc_over_D_{tag}_set")
    if not isinstance(pieces, str) or not pieces:
        pieces = (f"[{_fmt(r.get(f'Sc_over_D_{tag}_low'))}, "
                  f"{_fmt(r.get(f'Sc_over_D_{tag}_high'))}]")
    return f"{_fmt(r.get(f'Sc_over_D_{tag}'))} {pieces}"


def _bracket(low, high) -> str:
    """The clogging bracket of a separated fit: between the largest always-clogging and the
    smallest never-clogging S/D; one side open where the data have no case on it."""
    lo, hi = (float(v) if v is not None else math.nan for v in (low, high))
    if math.isinf(lo) or math.isnan(lo):
        return MISSING if math.isinf(hi) or math.isnan(hi) else f"< {_fmt(hi)}"
    if math.isinf(hi) or math.isnan(hi):
        return f"> {_fmt(lo)}"
    return f"{_fmt(lo)}–{_fmt(hi)}"


def _model(r) -> str:
    """The model's name; for the slope-covariate fit, with the slopes whose cases it takes."""
    lo, hi = r.get("fit_slope_min"), r.get("fit_slope_max")
    if r["model"] != "slope covariate" or pd.isna(lo) or pd.isna(hi):
        return str(r["model"])
    return f"slope covariate ({format_value(lo, ANGLE)}–{format_value(hi, ANGLE)}°)"


def _range(s: pd.Series) -> str:
    s = pd.to_numeric(s, errors="coerce").dropna()
    return MISSING if s.empty else f"{_fmt(s.min())}–{_fmt(s.max())}"


def _at_lid(g: pd.DataFrame) -> str:
    """How many of the cases' deposits reach the barrier's top (``deposit_at_lid``), of those
    with a deposit height."""
    if "deposit_at_lid" not in g:
        return MISSING
    known = g["deposit_at_lid"].dropna()
    if known.empty:
        return MISSING
    return f"{int(known.astype(str).isin(['True', '1', '1.0']).sum())}/{len(known)}"


def markdown_section(fits: pd.DataFrame, cases: pd.DataFrame, cfg: MetricsConfig) -> list[str]:
    """The "Design" section of report.md (definitions: docs/design.md), its numbers in the
    formats of :mod:`slitflow.report.tables` (S/D, α, κ, φ, Fr and energy ratios to 0.01)."""
    conf = f"{cfg.confidence:.0%}"
    out = ["## Design", "",
           "Definitions, measurement and limits: docs/design.md. Per slope: a logistic fit of "
           "clogged against S/D over the finished open-barrier cases (statsmodels GLM, "
           f"Binomial/logit); S_c/D at P(clog) = 0.5 and 0.9 with their {conf} "
           "profile-likelihood sets (one interval, or disjoint pieces joined by ∪; inf: not "
           "bounded by the data). A fit whose outcomes are separated by one width is not "
           "fitted: the bracket is the largest always-clogging and the smallest "
           "never-clogging S/D. Full table: `design.csv`.", ""]
    if fits.empty:
        out += ["No open-barrier case with a clogging outcome.", ""]
    else:
        rows = []
        for slope, (_, r) in zip(format_column(fits["slope"], ANGLE), fits.iterrows(),
                                 strict=True):
            br = (_bracket(r.get("bracket_low"), r.get("bracket_high"))
                  if r.get("status") in ("separated", "one outcome") else MISSING)
            rows.append([slope, _model(r), _fmt(r["n"], COUNT),
                         _fmt(r["n_clogged"], COUNT), str(r["status"]), _critical(r, "50"),
                         _critical(r, "90"), br, _fmt(r.get("deviance"), STATISTIC),
                         _fmt(r.get("aic"), STATISTIC), _fmt(r.get("mcfadden_r2"))])
        out += markdown(["θ [°]", "model", "n", "clogged", "status", "S_c/D (P=0.5)",
                         "S_c/D (P=0.9)", "bracket", "deviance", "AIC", "McFadden R²"],
                        [True, False, True, True, False, True, True, True, True, True, True],
                        rows)
        out.append("")
    if not cases.empty:
        out += ["Per slope, the range over the finished cases of the impact coefficients "
                "(α hydrodynamic and κ hydrostatic with the bulk density of the approach flow "
                "at its peak momentum flux before F_max, κ_d with the deposit's), the solid "
                "fractions, the Froude number Fr* of that flow, F_st over the downslope weight "
                "of the retained mass, the cases whose deposit reaches the barrier's top within "
                "one grain and the energy ratios of the grains through the slit:", ""]
        groups = list(cases.groupby("slope", sort=True))
        rows = []
        for slope, (_, g) in zip(format_column([k for k, _ in groups], ANGLE), groups,
                                 strict=True):
            op = g[~g["closed"].astype(bool)]
            rows.append([slope, _fmt(len(g), COUNT), _range(g["phi_approach"]),
                         _range(g["design_froude"]), _range(g["phi_deposit"]),
                         _range(g["alpha"]), _range(g["kappa"]), _range(g["kappa_deposit"]),
                         _range(g.get("F_st_over_W_downslope", pd.Series(dtype=float))),
                         _at_lid(g), _range(op["E_pass_over_E_app"]),
                         _range(op["E_pass_over_KE_peak"])])
        out += markdown(["θ [°]", "cases", "φ* approach", "Fr*", "φ deposit", "α", "κ", "κ_d",
                         "F_st/(W sin θ)", "deposit at lid", "E_pass/E_app", "E_pass/KE_peak"],
                        [True] * 12, rows)
        out.append("")
    return out
