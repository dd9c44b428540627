"""The designer's flow in a report: alpha, kappa, where the load acts and what the slit lets
through, against the Froude number of the free-field flow at the barrier's position.

A study whose barrier cases have free-field companions (``sweep.free_field``; an inflow
release gives the flow a controlled Fr) gets one figure of six panels and one section:

* alpha_ff = F_max / (rho v^2 h w) and kappa_ff of the companion's flow against its Fr_ff, per
  barrier (closed, each S/D), beside the published relations of
  :mod:`slitflow.metrics.impact_models` and the momentum-balance fit of the closed cases;
  kappa_deposit, with the deposit's own density, beside the earth-pressure coefficients;
* the resultant's height over the loaded height at F_max (1/3 for the triangular, 1/2 for the
  uniform distribution the guidelines assume) and the edge factor at the openings;
* %nr and the time to clog of the open barriers.

Only finished barrier cases whose companion is finished count (``alpha_ff`` finite).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.metrics.impact_models import (
    alpha_cui,
    alpha_hubl,
    alpha_momentum,
    earth_pressure,
    fit_momentum,
)
from slitflow.report.figures import _save, plt

__all__ = ["barrier_label", "fig_design_flow", "flow_cases", "markdown_section"]

#: Fewest barrier cases with a free-field companion for the figure and the section.
MIN_CASES = 3


def barrier_label(row) -> str:
    """``closed`` or ``S/D = x`` of a metrics row."""
    if bool(row["closed"]):
        return "closed"
    return f"S/D = {float(row['slit_over_r']) / 2:g}"


def flow_cases(metrics: pd.DataFrame) -> pd.DataFrame:
    """The finished barrier cases with a finished companion, labelled by barrier and sorted by
    Fr_ff; empty when the study has none."""
    if "alpha_ff" not in metrics:
        return metrics.iloc[0:0]
    d = metrics[(metrics["state"] == "done") & metrics["alpha_ff"].notna()
                & metrics["ff_froude"].notna()].copy()
    if d.empty:
        return d
    d["barrier"] = [barrier_label(r) for _, r in d.iterrows()]
    d["_closed_first"] = d["barrier"] != "closed"
    d = d.sort_values(["_closed_first", "barrier", "ff_froude"])
    return d.drop(columns="_closed_first").reset_index(drop=True)


def _order(d: pd.DataFrame) -> list[str]:
    """The barriers in the order :func:`flow_cases` sorts them (closed first)."""
    return list(dict.fromkeys(d["barrier"]))


def _by_barrier(ax, d: pd.DataFrame, col: str, colours: dict, hollow: bool = False,
                suffix: str = "") -> None:
    for label in _order(d):
        g = d[d["barrier"] == label].dropna(subset=[col])
        if len(g):
            ax.plot(g["ff_froude"], g[col], "o--" if hollow else "o-", color=colours[label],
                    lw=0.8, ms=5, mfc="none" if hollow else colours[label],
                    label=label + suffix)


def _kappa_panel(ax, d: pd.DataFrame, colours: dict) -> None:
    """kappa_ff (the flow's density) and kappa_deposit (the deposit's own) beside the
    hydrostatic 1 and the earth-pressure coefficients at the grains' friction angle: only the
    deposit's density makes kappa an earth-pressure coefficient."""
    mu = d["mu_b"].dropna() if "mu_b" in d else pd.Series(dtype=float)
    if len(mu):
        phi = float(np.degrees(np.arctan(mu.median())))
        k = earth_pressure(phi)
        for key, ls, name in (("K_p", "--", "Rankine passive"), ("K_0", ":", "Jaky at rest"),
                              ("K_a", "-.", "Rankine active")):
            ax.axhline(k[key], color="k", ls=ls, lw=1,
                       label=f"{name} {key} = {k[key]:.2f} (φ = {phi:.0f}°)")
    ax.axhline(1.0, color="0.5", ls="-", lw=1, label="hydrostatic: 1")
    _by_barrier(ax, d, "kappa_ff", colours, suffix=": κ_ff")
    if "kappa_deposit" in d:
        _by_barrier(ax, d, "kappa_deposit", colours, hollow=True, suffix=": κ_deposit")
    ax.set_yscale("log")
    ax.set_ylim(0.03, None)  # room below the coefficients' lines for the legend
    ax.legend(fontsize=5.5, ncol=2, loc="lower center")
    ax.set_ylabel(r"$\kappa_{ff}$ (filled), $\kappa_{deposit}$ (open) [-]")


def _alpha_panel(ax, d: pd.DataFrame, colours: dict, grid: np.ndarray, confidence: float):
    ax.axhspan(1.5, 5.0, color="0.6", alpha=0.15, label="1.5–5 (reviewed by Hübl et al. 2009)")
    ax.axhspan(2.4, 2.6, color="C3", alpha=0.2, label="GEO Report 270: 2.5")
    ax.plot(grid, alpha_cui(grid), "k:", lw=1, label="Cui et al. 2015: 5.3 Fr^-1.5")
    ax.plot(grid, alpha_hubl(grid), "k--", lw=1, label="Hübl et al. 2009: 5 Fr^-0.4")
    ax.plot(grid, alpha_momentum(grid), "k-.", lw=1, label="1 + 1/(2 Fr²)")
    closed = d[d["barrier"] == "closed"]
    fit = fit_momentum(closed["ff_froude"], closed["alpha_ff"], confidence)
    if fit is not None:  # over the fitted cases' range only: a fit says nothing beyond it
        span = np.linspace(float(closed["ff_froude"].min()), float(closed["ff_froude"].max()),
                           100)
        ax.plot(span, fit.predict(span), "-", color=colours["closed"], lw=2, alpha=0.4,
                label=f"fit, closed: {fit.a:.2f} + {fit.k:.2f}/(2 Fr²)")
    _by_barrier(ax, d, "alpha_ff", colours)
    ax.set_yscale("log")
    ax.set_ylabel(r"$\alpha_{ff}$ [-]")


def fig_design_flow(metrics: pd.DataFrame, out: Path, confidence: float = 0.95) -> list[Path]:
    """The six panels of the module text, against Fr_ff; [png, svg]."""
    d = flow_cases(metrics)
    colours = {label: f"C{i}" for i, label in enumerate(_order(d))}
    lo, hi = 0.8 * float(d["ff_froude"].min()), 1.15 * float(d["ff_froude"].max())
    grid = np.linspace(lo, hi, 200)
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5))
    (a_alpha, a_kappa, a_hf), (a_edge, a_nr, a_clog) = axes
    _alpha_panel(a_alpha, d, colours, grid, confidence)
    _kappa_panel(a_kappa, d, colours)
    a_hf.axhline(1 / 3, color="k", ls="--", lw=1, label="triangular: 1/3")
    a_hf.axhline(0.5, color="k", ls=":", lw=1, label="uniform: 1/2")
    _by_barrier(a_hf, d, "hF_over_h_peak", colours)
    a_hf.set_ylabel(r"$h_F / h$ at $F_{max}$ [-]")
    slits = d[d["barrier"] != "closed"]
    a_edge.axhline(2.0, color="k", ls="--", lw=1, label="≈ 2 (flume and DEM, slit edges)")
    _by_barrier(a_edge, slits, "edge_factor_peak", colours)
    a_edge.set_ylabel("edge factor at $F_{max}$ [-]")
    _by_barrier(a_nr, slits, "pct_not_retained", colours)
    a_nr.set_ylabel("%nr [%]")
    clogged = slits[slits["jammed"].astype(bool)] if "jammed" in slits else slits.iloc[0:0]
    _by_barrier(a_clog, clogged, "t_clog", colours)
    a_clog.set_ylabel(r"$t_{clog}$ [s] (clogged runs)")
    for ax in axes.flat:
        ax.set_xlim(lo, hi)
        ax.set_xlabel(r"$Fr_{ff}$ at the barrier's position [-]")
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend() is None and ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6.5)
    fig.tight_layout()
    return _save(fig, out, "design_flow_vs_froude")


def _fmt(v, spec=".2f") -> str:
    return "–" if v is None or not np.isfinite(v) else format(float(v), spec)


def markdown_section(metrics: pd.DataFrame, confidence: float = 0.95) -> list[str]:
    """The section's lines: one row per barrier case, and the momentum fit per barrier."""
    d = flow_cases(metrics)
    if len(d) < MIN_CASES:
        return []
    out = ["## The designer's flow (free-field companions)", "",
           "Each barrier case beside its barrier-less companion: the undisturbed flow at the "
           "barrier's position (depth h_ff, velocity v_ff, Fr_ff) and the coefficients it "
           "gives, alpha_ff = F_max / (rho v_ff² h_ff w), kappa_ff; where the load acts at "
           "F_max (h_F / h: 1/3 triangular, 1/2 uniform) and the slit edges' factor. "
           "Figure: `design_flow_vs_froude.png`.", "",
           "| barrier | Fr_ff | v_ff [m/s] | h_ff [m] | F_max [kN] | alpha_ff | kappa_ff | "
           "h_F/h at F_max | edge factor | %nr |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in d.iterrows():
        out.append(f"| {r['barrier']} | {_fmt(r['ff_froude'])} | {_fmt(r['ff_velocity'])} | "
                   f"{_fmt(r['ff_depth'])} | {_fmt(r['F_max_N'] / 1e3, '.1f')} | "
                   f"{_fmt(r['alpha_ff'])} | {_fmt(r['kappa_ff'])} | "
                   f"{_fmt(r.get('hF_over_h_peak'))} | {_fmt(r.get('edge_factor_peak'))} | "
                   f"{_fmt(r['pct_not_retained'], '.1f')} |")
    out += ["", f"Momentum-balance fit alpha_ff = a + k / (2 Fr_ff²) (least squares, "
            f"{confidence:.0%} intervals):", ""]
    for label in _order(d):
        g = d[d["barrier"] == label]
        fit = fit_momentum(g["ff_froude"], g["alpha_ff"], confidence)
        if fit is None:
            out.append(f"- {label}: fewer than 3 cases, no fit")
            continue
        out.append(f"- {label} (n = {fit.n}): a = {fit.a:.2f} ({fit.a_ci[0]:.2f} to "
                   f"{fit.a_ci[1]:.2f}), k = {fit.k:.2f} ({fit.k_ci[0]:.2f} to "
                   f"{fit.k_ci[1]:.2f}), R² = {fit.r2:.2f}")
    return out + [""]
