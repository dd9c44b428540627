"""One figure per swept field (``[sweep.fields]``): %nr, F_max^N / F_0^N and the time to clog
against its values.

A sensitivity question ("how much does the friction move %nr at 40 deg, S/r 5?") is answered by
a line per slope and outlet (S/r, S/D50 or the open area ratio: the study's measure) and per
value of the other swept fields through the replicate means
at each value of the axis, with the replicates' standard deviation as error bars. Word-valued
axes (``particles.packing``) are plotted at evenly spaced positions labelled with the words.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.metrics.study import axis_columns
from slitflow.report.figures import _save, plt
from slitflow.report.language import SLITS, Outlet, value_text

PANELS = (("pct_not_retained", r"$\%_{nr}$ (passed / released mass) [%]"),
          ("F_over_F0", r"$F^N_{max} / F^N_0$ [-]"),
          ("t_clog", r"$t_{clog}$ [s] (mean of the jammed replicates)"))
#: Panel titles, in the order of :data:`PANELS`.
TITLES = ("(A) non-retained fraction", "(B) open vs closed barrier", "(C) time to clog")


def figure_name(field: str) -> str:
    """File stem of the figure of one swept field: ``fig_sweep_contact_friction``."""
    return "fig_sweep_" + field.replace(".", "_")


def _positions(values: pd.Series) -> tuple[np.ndarray, list | None]:
    """x of each value: the number itself, or for words and booleans the rank among the
    distinct values (then also the tick labels)."""
    if pd.api.types.is_numeric_dtype(values) and not pd.api.types.is_bool_dtype(values):
        return values.to_numpy(float), None
    labels = sorted({str(v) for v in values})
    return np.array([labels.index(str(v)) for v in values], float), labels


def _label(key: tuple, names: list[str], outlet: Outlet = SLITS) -> str:
    parts = []
    for name, v in zip(names, key, strict=True):
        if name == "slope":
            parts.append(f"θ = {v:g}°")
        elif name == outlet.key:
            parts.append(outlet.text(v))
        else:
            parts.append(value_text(name, v))
    return ", ".join(parts)


def fig_sweep_axis(summary: pd.DataFrame, field: str, out: Path,
                   outlet: Outlet = SLITS) -> list[Path]:
    """%nr, F/F0 and t_clog (replicate mean, std as error bars) vs the values of ``field``,
    one line per slope, outlet (the study's measure) and value of every other swept field;
    open barriers only. t_clog is the mean over the replicates that jammed (none: no point), so
    a value that never clogs leaves a gap rather than a zero."""
    s = summary[~summary["closed"].astype(bool)] if not summary.empty else summary
    fig, axes = plt.subplots(1, len(PANELS), figsize=(14, 3.6))
    ticks = None
    if not s.empty and field in s:
        key_col = outlet.key if outlet.key in s else "slit_over_r"
        others = ["slope", key_col] + [c for c in axis_columns(s) if c != field]
        for key, g in s.groupby(others, sort=True, dropna=False):
            key = key if isinstance(key, tuple) else (key,)
            g = g.sort_values(field)
            x, labels = _positions(g[field])
            ticks = labels or ticks
            for ax, (metric, _) in zip(axes, PANELS, strict=True):
                y = g[f"{metric}_mean"].to_numpy(float)
                err = g[f"{metric}_std"].to_numpy(float)
                if np.isnan(y).all():
                    continue
                ax.errorbar(x, y, yerr=np.where(np.isnan(err), 0.0, err), fmt="o-", capsize=3,
                            label=_label(key, others, outlet))
    for ax, (_, ylabel), title in zip(axes, PANELS, TITLES, strict=True):
        ax.set_title(title)
        ax.set_xlabel(field)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if ticks:
            ax.set_xticks(range(len(ticks)), ticks)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.subplots_adjust(wspace=0.3)
    return _save(fig, out, figure_name(field))


def sweep_figures(summary: pd.DataFrame, out: Path,
                  outlet: Outlet = SLITS) -> dict[str, list[Path]]:
    """{title: [png, svg]} of every swept field of ``summary`` (none for a classic study)."""
    if summary.empty:
        return {}
    return {f"Sweep over {field}": fig_sweep_axis(summary, field, out, outlet)
            for field in axis_columns(summary)}
