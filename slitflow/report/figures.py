"""The paper's figures (Figs. 2-7) and per-case time series, as PNG and SVG (matplotlib Agg).

Each study figure plots one metric of ``metrics.csv`` the way the paper does, one marker per
case, one line per slope (or outlet) and value of every swept field, against the study's own
outlet measure (:mod:`slitflow.report.language`: S/r, S/D50, or the open area ratio of a
barrier given by its openings), forces in kN and moments in kN m as in the tables, so a reader
can put ours next to the paper's.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from slitflow.atomic import atomic_write  # noqa: E402
from slitflow.metrics.case import CaseResult  # noqa: E402
from slitflow.metrics.study import axis_columns  # noqa: E402
from slitflow.report.language import (  # noqa: E402
    OPENINGS,
    SLITS,
    Outlet,
    outlet_of,
    outlet_series,
    series,
    value_text,
)

FORMATS = ("png", "svg")
# The same figure gives the same bytes (no date, fixed element ids), so a report regenerated
# from unchanged data changes no file: archives under version control stay small.
plt.rcParams["svg.hashsalt"] = "slitflow"
_METADATA = {"png": {"Software": None}, "svg": {"Date": None}}


def _save(fig, out: Path, name: str, formats: tuple[str, ...] = FORMATS) -> list[Path]:
    """Save atomically (temp file + os.replace) in every format; returns the PNG first."""
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in formats:
        p = out / f"{name}.{ext}"
        atomic_write(p, lambda tmp, ext=ext: fig.savefig(
            tmp, dpi=120, bbox_inches="tight", format=ext, metadata=_METADATA[ext]),
            suffix=f".{ext}")
        paths.append(p)
    plt.close(fig)
    return paths


def _done(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["state"] == "done"]


KN = 1e-3  # N -> kN (and N m -> kN m): the figures in the tables' units


def _legend(ax) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)


def draw_arch(df: pd.DataFrame, results: dict[str, CaseResult]):
    """Figs. 2-3: centre of each halted interval (over H_bar) vs its t_stop - t0, one panel
    per slope, one marker series per outlet and swept-field value."""
    outlet = outlet_of(df)
    d = _done(df)
    d = d[~d["closed"].astype(bool)]
    slopes = sorted(d["slope"].unique()) or [math.nan]
    fig, axes = plt.subplots(1, len(slopes), figsize=(4.2 * len(slopes), 3.6), squeeze=False,
                             sharey=True)
    names = axis_columns(d)
    for ax, slope in zip(axes[0], slopes, strict=True):
        g = d[d["slope"] == slope].sort_values([outlet.key, *names])
        # the dumps are coarse in time, so several cases share a point: draw the first ones
        # as larger markers underneath the later ones
        for k, (_, r) in enumerate(g.iterrows()):
            a = results[r["case"]].arch
            if a is None:
                continue
            ok = a.halted_end
            label = ", ".join([outlet.text(r[outlet.key])]
                              + [value_text(c, r[c]) for c in names])
            ax.plot(a.t_stop_minus_t0[ok], a.centre_over_H[ok], "o",
                    markersize=max(3.0, 11.0 - 1.0 * k), alpha=0.85, label=label)
        ax.set_title(f"θ = {slope:g}°")
        ax.set_xlabel(r"$t_{stop} - t_0$ [s]")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
        _legend(ax)
    axes[0][0].set_ylabel(r"$H_{arch} / H_{bar}$ [-]")
    return fig


def fig_arch(df: pd.DataFrame, results: dict[str, CaseResult], out: Path) -> list[Path]:
    return _save(draw_arch(df, results), out, "fig2_arch_height_vs_tstop")


def _vs_outlet(ax, d, col, ylabel, outlet, scale: float = 1.0):
    """One line per slope and swept-field value of ``col`` (times ``scale``) vs the outlet."""
    for label, g in series(d, outlet.key):
        ax.plot(g[outlet.key], g[col].astype(float) * scale, "o-", label=label)
    ax.set_xlabel(outlet.label)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    _legend(ax)


def draw_pct_nr(df: pd.DataFrame):
    """Fig. 4: non-retained mass fraction at the complete stop vs the outlet, one line per
    slope and swept-field value."""
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _vs_outlet(ax, _done(df), "pct_not_retained", r"$\%_{nr}$ (passed / released mass) [%]",
               outlet_of(df))
    return fig


def fig_pct_nr(df: pd.DataFrame, out: Path) -> list[Path]:
    return _save(draw_pct_nr(df), out, "fig4_pct_not_retained_vs_Sr")


def draw_force_moment(df: pd.DataFrame):
    """Fig. 5: F_max^N [kN] (the peak of the sampled series, as the tables) and the peak
    overturning moment [kN m] vs the outlet, one line per slope and swept-field value.

    (B) is the moment of the barrier load about its base line (``M_max_over``), not the moment
    about the flow axis (``M_max_x``), which a symmetric barrier keeps near zero: the paper's
    "x torque" grows with the slope as F_max does, which only the overturning moment can
    (``docs/reproduction.md``).
    """
    d, outlet = _done(df), outlet_of(df)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    _vs_outlet(a1, d, "F_max_N", r"$F^N_{max}$ [kN]", outlet, KN)
    a1.set_title("(A) peak normal force")
    _vs_outlet(a2, d, "M_max_over", r"$M_{max}$ about the base line [kN m]", outlet, KN)
    a2.set_title("(B) peak overturning moment")
    fig.subplots_adjust(wspace=0.3)
    return fig


def fig_force_moment(df: pd.DataFrame, out: Path) -> list[Path]:
    return _save(draw_force_moment(df), out, "fig5_force_moment_vs_Sr")


def draw_ratios(df: pd.DataFrame):
    """Fig. 6: F_max^N / F_0^N and F_max^N / F_st^N vs slope, one line per outlet and
    swept-field value."""
    outlet = outlet_of(df)
    d = _done(df)
    d = d[~d["closed"].astype(bool)]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    for label, g in outlet_series(d, outlet):
        a1.plot(g["slope"], g["F_over_F0"], "o-", label=label)
        a2.plot(g["slope"], g["F_over_Fst"], "o-", label=label)
    for ax, lab, t in ((a1, r"$F^N_{max} / F^N_0$ [-]", "(A) open vs closed barrier"),
                       (a2, r"$F^N_{max} / F^N_{st}$ [-]", "(B) peak vs static force")):
        ax.set_xlabel("slope θ [°]")
        ax.set_ylabel(lab)
        ax.set_title(t)
        ax.grid(alpha=0.3)
        _legend(ax)
    return fig


def fig_ratios(df: pd.DataFrame, out: Path) -> list[Path]:
    return _save(draw_ratios(df), out, "fig6_force_ratios_vs_slope")


def draw_fmax_tlag(df: pd.DataFrame):
    """Fig. 7: F_max^N [kN] vs t_lag (first arrival to peak), one marker series per slope and
    swept-field value."""
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, g in series(_done(df), "t_lag"):
        ax.plot(g["t_lag"], g["F_max_N"].astype(float) * KN, "o", label=label)
    ax.set_xlabel(r"$t_{lag}$ [s]")
    ax.set_ylabel(r"$F^N_{max}$ [kN]")
    ax.grid(alpha=0.3)
    _legend(ax)
    return fig


def fig_fmax_tlag(df: pd.DataFrame, out: Path) -> list[Path]:
    return _save(draw_fmax_tlag(df), out, "fig7_fmax_vs_tlag")


def draw_clogging(summary: pd.DataFrame, outlet: Outlet = SLITS):
    """Clogging probability vs the outlet with its Wilson interval, one line per slope and
    swept-field value (beyond the paper)."""
    fig, ax = plt.subplots(figsize=(5, 3.6))
    if not summary.empty and "clog_probability" in summary and outlet.key in summary:
        s = summary[~summary["closed"].astype(bool)]
        for label, g in series(s, outlet.key):
            p = g["clog_probability"].to_numpy(float)
            err = np.vstack([p - g["clog_ci_low"].to_numpy(float),
                             g["clog_ci_high"].to_numpy(float) - p])
            ax.errorbar(g[outlet.key], p, yerr=err, fmt="o-", capsize=3,
                        label=f"{label} (n = {int(g['n'].max())})")
    ax.set_xlabel(outlet.label)
    ax.set_ylabel("clogging probability [-]")
    ax.set_ylim(-0.05, 1.05)
    ax.grid(alpha=0.3)
    _legend(ax)
    return fig


def fig_clogging(summary: pd.DataFrame, out: Path, outlet: Outlet = SLITS) -> list[Path]:
    return _save(draw_clogging(summary, outlet), out, "fig_clogging_probability")


def case_title(r: dict, outlet: Outlet) -> str:
    """``theta35_open_friction0.4: θ = 35°, 2 openings, contact.friction = 0.4``."""
    if bool(r.get("closed")):
        what = "closed barrier"
    elif outlet is OPENINGS:
        n = int(r.get("slit_count") or 0)
        what = f"{n} opening{'s' if n != 1 else ''}, open area {float(r['open_area_ratio']):.3g}"
    else:
        what = outlet.text(r[outlet.key])
    axes = [value_text(c, r[c]) for c in r if "." in str(c)]
    return f"{r['case']}: " + ", ".join([f"θ = {r['slope']:g}°", what, *axes])


def fig_case(res: CaseResult, out: Path, outlet: Outlet = SLITS) -> list[Path]:
    """Per case: barrier normal force [kN] (raw and moving average) and passed mass vs time
    (and through each opening of a barrier given by its openings), as PNG only: a vector copy
    of a 20 000-sample series is three times the PNG's size, and a study of 50 cases would
    carry 7 MB of them."""
    s = res.series
    r = res.row
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.5, 5), sharex=True)
    a1.plot(s["time"], s["fx"] * KN, lw=0.7, label=r"$F^N$ = fx")
    a1.plot(s["time"], s["fx_ma"] * KN, lw=1.4, label="moving average")
    if not math.isnan(r["t0"]):
        a1.axvline(r["t0"], color="k", ls=":", lw=0.8, label=r"$t_0$")
    a1.set_ylabel("normal force on barrier [kN]")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    a1.set_title(case_title(r, outlet), fontsize=9)
    a2.plot(s["time"], s["passed_mass"], color="C2", label="passed")
    for o in res.openings:
        col = f"passed_mass_o{o['opening']}"
        if col in s:
            a2.plot(s["time"], s[col], lw=1.0, ls="--", label=f"opening {o['opening']}")
    a2.axhline(r["released_mass"], color="gray", ls="--", lw=0.8, label="released mass")
    a2.set_xlabel("time [s]")
    a2.set_ylabel("passed mass [kg]")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    return _save(fig, out, f"case_{r['case']}", formats=("png",))


def fig_baseline(comparison: pd.DataFrame, out: Path) -> list[Path]:
    """%nr and F_max^N / F_0^N of each case (filled) and of its baseline case of the same open
    width (open marker, joined by a line) vs the open width over r, per slope."""
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.6))
    for i, (slope, g) in enumerate(comparison.groupby("slope", sort=True)):
        g = g.sort_values("open_over_r")
        colour = f"C{i}"
        for ax, m in zip(axes, ("pct_not_retained", "F_over_F0"), strict=True):
            ax.plot(g["open_over_r"], g[m], "o-", color=colour,
                    label=f"θ = {slope:g}°, this study")
            ax.plot(g["open_over_r"], g[f"{m}_baseline"], "o--", color=colour, mfc="none",
                    label=f"θ = {slope:g}°, baseline")
    for ax, lab in zip(axes, (r"$\%_{nr}$ [%]", r"$F^N_{max} / F^N_0$ [-]"), strict=True):
        ax.set_xlabel("open width / r [-]")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.subplots_adjust(wspace=0.3)
    return _save(fig, out, "baseline_comparison")


def all_figures(df, results, summary, out: Path,
                comparison: pd.DataFrame | None = None) -> dict[str, list[Path]]:
    """Every figure; returns {title: [png, svg]} in the order the report shows them."""
    from slitflow.report.opening_figures import opening_figures

    outlet = outlet_of(df)
    vs = "open area ratio" if outlet is OPENINGS else outlet.short
    figs = {
        "Arch height vs time of arching (paper Figs. 2-3)": fig_arch(df, results, out),
        f"Non-retained fraction vs {vs} (paper Fig. 4)": fig_pct_nr(df, out),
        f"Peak normal force and overturning moment vs {vs} (paper Fig. 5)":
            fig_force_moment(df, out),
        "Force ratios vs slope (paper Fig. 6)": fig_ratios(df, out),
        "Peak force vs time lag (paper Fig. 7)": fig_fmax_tlag(df, out),
        "Clogging probability (Wilson interval)": fig_clogging(summary, out, outlet),
    }
    figs.update(opening_figures(df, results, out))
    if comparison is not None and not comparison.empty:
        figs["Against the baseline of the same open width"] = fig_baseline(comparison, out)
    for cid, res in results.items():
        if res.ok and res.series is not None:
            figs[f"Case {cid}"] = fig_case(res, out / "cases", outlet)
    from slitflow.report.load import load_figures

    figs.update(load_figures(results, out / "cases"))  # output.barrier_pressure only
    return figs
