"""One figure per opening of a barrier given by its openings (``barrier.openings``).

Each opening of a CAD barrier (a full-height slit, a window above the bed) passes and holds
material on its own, so each gets its figure: (A) the mass passed through it in time, one line
per case (slope and value of every swept field), and (B) its arch height over its own height
H_o<k> at the last frame, one marker per case, filled when the opening is jammed. The curves are
the passed-grain list summed in crossing order (:func:`slitflow.metrics.openings.passed_curves`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.metrics.case import CaseResult
from slitflow.metrics.study import axis_columns
from slitflow.report.figures import _legend, _save, plt
from slitflow.report.language import series_label


def figure_name(k: int) -> str:
    """File stem of opening k's figure: ``fig_opening1``."""
    return f"fig_opening{k}"


def _cases(df: pd.DataFrame, results: dict[str, CaseResult]) -> list[tuple[str, CaseResult]]:
    """The finished open cases with per-opening results, each with its legend label, in the
    order slope, swept fields."""
    d = df[(df["state"] == "done") & ~df["closed"].astype(bool)]
    axes = axis_columns(d)
    d = d.sort_values(["slope", *axes, "seed"])
    out = []
    for _, r in d.iterrows():
        res = results.get(r["case"])
        if res is None or not res.openings:
            continue
        label = series_label(r["slope"], {c: r[c] for c in axes})
        if d.duplicated(["slope", *axes], keep=False).loc[r.name]:
            label += f", seed {int(r['seed'])}"
        out.append((label, res))
    return out


def draw_opening(k: int, cases: list[tuple[str, CaseResult]]):
    """The figure of opening ``k`` (from 1) for ``cases`` ((label, result) pairs)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [3, 2]})
    rect = None
    for i, (label, res) in enumerate(cases):
        o = res.openings[k - 1]
        rect = o
        col = f"passed_mass_o{k}"
        colour = f"C{i % 10}"
        if res.series is not None and col in res.series:
            a1.plot(res.series["time"], res.series[col], color=colour, label=label)
        jammed = o.get("jammed") is True or o.get("jammed") == 1.0
        a2.plot([i], [o["arch_height_over_H"]], "o", color=colour, ms=9,
                mfc=colour if jammed else "none", label=label)
        if jammed and np.isfinite(o.get("t_clog", np.nan)):
            a1.axvline(o["t_clog"], color=colour, ls=":", lw=0.8)
    where = "" if rect is None else (
        f": y {rect['y_low']:.3g}-{rect['y_high']:.3g} m, z {rect['z_low']:.3g}-"
        f"{rect['z_high']:.3g} m")
    fig.suptitle(f"Opening {k}{where}", fontsize=10)
    a1.set_title("(A) mass passed through the opening (dotted: t_clog)", fontsize=9)
    a1.set_xlabel("time [s]")
    a1.set_ylabel("passed mass [kg]")
    a1.grid(alpha=0.3)
    _legend(a1)
    a2.set_title("(B) arch height at the end (filled: jammed)", fontsize=9)
    a2.set_ylabel(rf"$H_{{arch}} / H_{{o{k}}}$ [-]")
    a2.set_ylim(-0.05, 1.05)
    a2.set_xticks(range(len(cases)), [str(i + 1) for i in range(len(cases))])
    a2.set_xlabel("case (legend of A)")
    a2.grid(alpha=0.3)
    fig.subplots_adjust(wspace=0.3, top=0.84)
    return fig


def opening_figures(df: pd.DataFrame, results: dict[str, CaseResult], out: Path
                    ) -> dict[str, list[Path]]:
    """{title: [png, svg]} of every opening (none for a slit or closed barrier)."""
    cases = _cases(df, results)
    if not cases:
        return {}
    n = len(cases[0][1].openings)
    return {f"Opening {k}: passed mass and arch height": _save(draw_opening(k, cases), out,
                                                               figure_name(k))
            for k in range(1, n + 1)}
