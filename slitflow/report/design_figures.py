"""The design figures (``docs/design.md``): the design chart P(clog) vs S/D, alpha vs Froude
number with the ranges design guidelines and the literature give, the energy ratio through the
slit vs S/D, and the time-to-clog survival curves per cell.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.metrics import clogging, survival
from slitflow.metrics.core import wilson_interval
from slitflow.metrics.impact_models import alpha_hubl
from slitflow.report import design_flow
from slitflow.report.design import DesignTables
from slitflow.report.figures import _save, plt

#: Hydrodynamic coefficients alpha of design guidelines and the literature, drawn as shaded
#: bands over Fr: (label, alpha low, alpha high). The numbers are as commonly quoted from these
#: works; docs/design.md says which of them could be checked against the original.
ALPHA_BANDS = [
    ("Hungr et al. 1984 – Zhang 1993, reviewed by Hübl et al. 2009 / Proske et al.: "
     "1.5–5 (as quoted)", 1.5, 5.0),
    ("Kwan 2012 (GEO Report 270), rigid barrier: 2.5 (as quoted)", 2.4, 2.6),
]


def _legend(ax, **kw):
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, **kw)


def _draw_fit(ax, fit, xs, colour, confidence, style, label, at_extra=0.0) -> None:
    """A fitted logistic curve and its pointwise band over the tested S/D range."""
    grid = np.linspace(xs.min() - 0.5, xs.max() + 0.5, 200)
    p, lo, hi = clogging.predict_band(fit, grid, at_extra=at_extra, confidence=confidence)
    ax.plot(grid, p, style, color=colour, lw=1.2, label=label)
    ax.fill_between(grid, lo, hi, color=colour, alpha=0.12 if style == "-" else 0.06)


def fig_design_chart(metrics: pd.DataFrame, models: list[clogging.SlopeFit], confidence: float,
                     out: Path) -> list[Path]:
    """P(clog) vs S/D, one panel per slope: the cell proportions with their Wilson intervals
    and n; the per-slope logistic fit with its band and S_c/D at P = 0.5 with its profile
    set, each piece a bar (or, separated, the bracket shaded); and the fit with slope as a
    covariate, evaluated at the panel's slope, dashed. ``models`` are the fits of the design table
    (:func:`slitflow.metrics.clogging.slope_fits` of ``metrics``), drawn, not fitted again."""
    o = clogging.open_outcomes(metrics)
    per_slope = {m.slope: m.fit for m in models if m.model == "per slope"}
    pooled = {m.slope: m for m in models if m.model == "slope covariate"}
    slopes = sorted(o["slope"].unique()) or [float("nan")]
    ncol = min(len(slopes), 3)
    nrow = -(-len(slopes) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.0 * nrow), squeeze=False,
                             sharex=True, sharey=True)
    xs_all = o["S_over_D"].to_numpy(float) if len(o) else np.array([1.0])
    for i, slope in enumerate(slopes):
        ax = axes[i // ncol][i % ncol]
        c = f"C{i % 10}"
        _draw_cells(ax, o[o["slope"] == slope], c, confidence)
        _draw_slope_fit(ax, per_slope.get(slope, clogging.LogisticFit()), xs_all, c, confidence)
        if slope in pooled and pooled[slope].fit.status == "fitted":
            lo, hi = pooled[slope].slopes
            _draw_fit(ax, pooled[slope].fit, xs_all, "0.3", confidence, "--",
                      f"slope covariate ({lo:g}–{hi:g}°)")
        _panel_axes(ax, slope, i, ncol, nrow, len(slopes))
    for j in range(len(slopes), nrow * ncol):
        axes[j // ncol][j % ncol].set_visible(False)
    _shared_legend(fig, axes)
    fig.tight_layout(rect=(0, 0.07 if nrow > 1 else 0.12, 1, 1))
    return _save(fig, out, "design_chart")


def _draw_cells(ax, g: pd.DataFrame, c: str, confidence: float) -> None:
    """The clogged proportion of each S/D cell of one slope with its Wilson interval and n."""
    cells = g.groupby("S_over_D")["clogged"].agg(["sum", "count"])
    ci = np.array([wilson_interval(int(k), int(n), confidence)
                   for k, n in zip(cells["sum"], cells["count"], strict=True)]
                  ).reshape(-1, 3)
    xs = cells.index.to_numpy(float)
    ax.errorbar(xs, ci[:, 0], yerr=[ci[:, 0] - ci[:, 1], ci[:, 2] - ci[:, 0]], fmt="o",
                color=c, capsize=3, ms=4, label=f"cells, Wilson {confidence:.0%}")
    for x, pr, n in zip(xs, ci[:, 0], cells["count"], strict=True):
        ax.annotate(f"{int(n)}", (x, pr), textcoords="offset points", xytext=(3, 3),
                    fontsize=6, color=c)


def _draw_slope_fit(ax, fit: clogging.LogisticFit, xs_all: np.ndarray, c: str,
                    confidence: float) -> None:
    """The per-slope fit with its band and S_c/D at P = 0.5 with each piece of its profile
    set (cut at the plot's edge; an estimate beyond the tested widths a triangle at the edge,
    pointing out), or the bracket of a separated fit shaded."""
    if fit.status == "fitted":
        _draw_fit(ax, fit, xs_all, c, confidence, "-", "fit per slope")
        sc = fit.critical.get(0.5)
        if sc is not None and np.isfinite(sc.estimate):
            left, right = xs_all.min() - 0.5, xs_all.max() + 0.5
            for lo, hi in sc.set.pieces:
                if hi >= left and lo <= right:
                    ax.plot(np.clip([lo, hi], left, right), [0.5, 0.5], "-", color="k",
                            lw=2.5, alpha=0.6, label="S_c/D (P=0.5), profile set")
            at = float(np.clip(sc.estimate, left, right))
            mark = "D" if at == sc.estimate else (">" if sc.estimate > right else "<")
            ax.plot([at], [0.5], mark, color="k", ms=4 if mark == "D" else 6)
    elif fit.status in ("separated", "one outcome") and np.all(np.isfinite(fit.bracket)):
        ax.axvspan(*sorted(fit.bracket), color=c, alpha=0.15, label="bracket (separated)")


def _panel_axes(ax, slope: float, i: int, ncol: int, nrow: int, n: int) -> None:
    """Title, limits and grid of panel ``i``; labels on the left column and the bottom row."""
    ax.set_title(f"θ = {slope:g}°", fontsize=9)
    ax.set_ylim(-0.05, 1.05)
    ax.grid(alpha=0.3)
    if i % ncol == 0:
        ax.set_ylabel("P(clog) [-]")
    if i // ncol == nrow - 1 or i + ncol >= n:
        ax.set_xlabel("S/D [-]")
        ax.xaxis.set_tick_params(labelbottom=True)


def _shared_legend(fig, axes) -> None:
    """One legend below the panels, each label once."""
    handles = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    if handles:
        fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=4, fontsize=7,
                   bbox_to_anchor=(0.5, 0.0))


def fig_alpha_froude(cases: pd.DataFrame, out: Path) -> list[Path]:
    """alpha vs Fr* of the flow alpha refers to (``design_froude``: the approach gauge at its
    peak momentum flux before F_max), one colour per slope, over the guideline bands."""
    fig, ax = plt.subplots(figsize=(6, 4))
    d = cases.dropna(subset=["alpha", "design_froude"])
    fr = d["design_froude"].to_numpy(float)
    lo, hi = (min(0.5, fr.min() * 0.8), max(6.0, fr.max() * 1.2)) if len(fr) else (0.5, 6.0)
    for k, (label, a, b) in enumerate(ALPHA_BANDS):
        ax.axhspan(a, b, color=("0.6", "C3")[k % 2], alpha=0.18, label=label)
    grid = np.linspace(lo, hi, 100)
    ax.plot(grid, alpha_hubl(grid), "k--", lw=1,
            label="Hübl et al. 2009: α = 5 Fr^-0.4 (as quoted)")
    for i, (slope, g) in enumerate(d.groupby("slope", sort=True)):
        ax.plot(g["design_froude"], g["alpha"], "o", color=f"C{i}", label=f"θ = {slope:g}°")
    ax.set_xlim(lo, hi)
    top = max([6.0] + [float(d["alpha"].max()) * 1.3] if len(d) else [6.0])
    bottom = min([1.0] + [float(d["alpha"].min()) * 0.7] if len(d) else [1.0])
    ax.set_ylim(max(bottom, 1e-3), top)
    ax.set_yscale("log")
    ax.set_xlabel("Fr* [-] (approach gauge at peak momentum flux)")
    ax.set_ylabel(r"$\alpha = F_{max} / (\rho_b v_*^2 h_* w)$ [-]")
    ax.grid(alpha=0.3, which="both")
    _legend(ax, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    return _save(fig, out, "design_alpha_vs_froude")


def fig_alpha_froude_free_field(cases: pd.DataFrame, out: Path) -> list[Path]:
    """alpha vs Fr of both readings of each barrier case with a free-field companion: the
    approach gauge's (alpha, Fr*; open markers) and the undisturbed flow's at the barrier's
    position (alpha_ff, Fr_ff; filled), joined by a line, one colour per slope, over Hübl's
    curve (:mod:`slitflow.metrics.free_field`)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    d = cases.dropna(subset=["alpha_ff", "ff_froude"])
    for i, (slope, g) in enumerate(d.groupby("slope", sort=True)):
        c = f"C{i}"
        for _, r in g.iterrows():
            ax.plot([r["design_froude"], r["ff_froude"]], [r["alpha"], r["alpha_ff"]], "-",
                    color=c, lw=0.6, alpha=0.5)
        ax.plot(g["design_froude"], g["alpha"], "o", mfc="none", color=c,
                label=f"θ = {slope:g}°, approach gauge")
        ax.plot(g["ff_froude"], g["alpha_ff"], "o", color=c,
                label=f"θ = {slope:g}°, free field at the barrier")
    fr = pd.concat([d["design_froude"], d["ff_froude"]]).dropna().to_numpy(float)
    lo, hi = (min(0.5, fr.min() * 0.8), max(6.0, fr.max() * 1.2)) if len(fr) else (0.5, 6.0)
    grid = np.linspace(lo, hi, 100)
    ax.plot(grid, alpha_hubl(grid), "k--", lw=1, label="Hübl et al. 2009: α = 5 Fr^-0.4")
    ax.set_xlim(lo, hi)
    ax.set_yscale("log")
    ax.set_xlabel("Fr [-] (open: approach gauge Fr*; filled: free field Fr_ff)")
    ax.set_ylabel(r"$\alpha$, $\alpha_{ff}$ [-]")
    ax.grid(alpha=0.3, which="both")
    _legend(ax, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    return _save(fig, out, "design_alpha_vs_froude_free_field")


def fig_energy(cases: pd.DataFrame, out: Path) -> list[Path]:
    """E_pass / E_app and E_pass / KE_peak vs S/D per slope (open barriers)."""
    d = cases[~cases["closed"].astype(bool)]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    for i, (slope, g) in enumerate(d.groupby("slope", sort=True)):
        g = g.sort_values("S_over_D")
        a1.plot(g["S_over_D"], g["E_pass_over_E_app"], "o", color=f"C{i}",
                label=f"θ = {slope:g}°")
        a2.plot(g["S_over_D"], g["E_pass_over_KE_peak"], "o", color=f"C{i}",
                label=f"θ = {slope:g}°")
    for ax, lab in ((a1, r"$E_{pass} / E_{app}$ [-]"), (a2, r"$E_{pass} / KE_{peak}$ [-]")):
        ax.set_xlabel("S/D [-]")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        _legend(ax)
    fig.subplots_adjust(wspace=0.3)
    return _save(fig, out, "design_energy_vs_SD")


def fig_survival(metrics: pd.DataFrame, out: Path) -> list[Path]:
    """Kaplan-Meier P(not clogged at t) per (slope, S/D) cell; censored runs as ticks."""
    cells = survival.survival_per_cell(metrics)
    o = clogging.open_outcomes(metrics)
    slopes = sorted({s for s, _ in cells}) or [float("nan")]
    fig, axes = plt.subplots(1, len(slopes), figsize=(4.2 * len(slopes), 3.4), squeeze=False,
                             sharey=True)
    colour = {x: f"C{j % 10}" for j, x in enumerate(sorted({x for _, x in cells}))}
    for ax, slope in zip(axes[0], slopes, strict=True):
        for (s, x), km in sorted(cells.items()):
            if s != slope:
                continue
            t = np.concatenate([[0.0], km["time"].to_numpy(float)])
            p = np.concatenate([[1.0], km["survival"].to_numpy(float)])
            g = o[(o["slope"] == s) & (o["S_over_D"] == x)]
            t_last = float(g["t_end"].max())
            ax.step(np.append(t, t_last), np.append(p, p[-1]), where="post", color=colour[x],
                    label=f"S/D = {x:g} (n = {len(g)})")
            cens = g[~g["clogged"]]["t_end"].to_numpy(float)
            at = p[np.searchsorted(t, cens, side="right") - 1]
            ax.plot(cens, at, "|", color=colour[x], ms=10)
        ax.set_title(f"θ = {slope:g}°")
        ax.set_xlabel("time [s]")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        _legend(ax)
    axes[0][0].set_ylabel("P(not clogged) [-]")
    return _save(fig, out, "design_time_to_clog")


def design_figures(metrics: pd.DataFrame, design: DesignTables, confidence: float,
                   out: Path) -> dict[str, list[Path]]:
    """Every design figure of ``metrics`` and its :func:`~slitflow.report.design.design_table`;
    {title: [png, svg]} in report order."""
    figures = {
        "Design chart: P(clog) vs S/D (Wilson intervals, logistic fits)":
            fig_design_chart(metrics, design.models, confidence, out),
        "Hydrodynamic coefficient α vs Froude number": fig_alpha_froude(design.cases, out),
    }
    if "alpha_ff" in design.cases and design.cases["alpha_ff"].notna().any():
        figures["α vs Fr: approach gauge and free field at the barrier"] = \
            fig_alpha_froude_free_field(design.cases, out)
    if len(design_flow.flow_cases(metrics)) >= design_flow.MIN_CASES:
        figures["The designer's flow: α, κ, h_F/h, edge factor, %nr, t_clog vs Fr_ff"] = \
            design_flow.fig_design_flow(metrics, out, confidence)
    figures.update({
        "Energy through the slit vs S/D": fig_energy(design.cases, out),
        "Time to clog (Kaplan-Meier, censored at the end time)": fig_survival(metrics, out),
    })
    return figures
