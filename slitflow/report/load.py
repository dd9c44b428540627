"""The report's *Load distribution* part, for cases run with ``output.barrier_pressure``: a
table of where the load acts and one figure per case.

The figure shows the barrier face seen from upstream, the pressure map (barrier-normal force
per area of each cell, kPa; openings blank) at F_max and at rest, each on its own colour scale
(the load at rest is often a tenth of the peak's or less, which one scale would leave black),
with the resultant's height ``h_F`` and the loaded height ``h`` marked, and the profile
``p(z)`` of both beside the triangular and uniform distributions of the same force over ``h``
(:mod:`slitflow.metrics.load_distribution`). A case without that output has neither.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from slitflow.metrics.case import CaseResult
from slitflow.metrics.load_distribution import FaceGrid, LoadSnapshot, profile
from slitflow.report.figures import _save, plt
from slitflow.report.tables import FORCE, LENGTH, RATIO, TIME, Column, markdown_table

if TYPE_CHECKING:
    from slitflow.report.markdown import _View

__all__ = ["draw_load", "load_figures", "load_section"]

def _table(when: str) -> list[Column]:
    """The columns of the section's table at F_max (``peak``) or at rest (``rest``)."""
    return [Column("case", "case"), Column(f"load_t_{when}", "t", TIME),
            Column(f"load_F_{when}", "F_x", FORCE), Column(f"hF_{when}", "h_F", LENGTH),
            Column(f"h_load_{when}", "h", LENGTH), Column(f"hF_over_h_{when}", "h_F/h", RATIO),
            Column(f"misfit_triangular_{when}", "misfit triangular", RATIO),
            Column(f"misfit_uniform_{when}", "misfit uniform", RATIO),
            Column(f"edge_factor_{when}", "edge factor", RATIO)]


def _cases(results: dict[str, CaseResult]) -> list[tuple[str, CaseResult]]:
    return [(cid, r) for cid, r in results.items()
            if r.ok and r.load is not None and r.load.peak is not None]


def _vmax(s: LoadSnapshot) -> float:
    """The largest cell pressure of a frame [Pa] (1 Pa for an unloaded face)."""
    return float(np.nanmax(s.pmap)) if np.isfinite(s.pmap).any() and np.nanmax(s.pmap) > 0 \
        else 1.0


def _map(ax, grid: FaceGrid, s: LoadSnapshot, title: str, bed: float, ylabel: bool = True):
    mesh = ax.pcolormesh(grid.y, grid.z, np.ma.masked_invalid(s.pmap.T) / 1e3, cmap="viridis",
                         vmin=0.0, vmax=_vmax(s) / 1e3, shading="flat")
    for value, style, label in ((s.h_F, "-", "h_F"), (s.h, "--", "h")):
        if np.isfinite(value):
            ax.axhline(bed + value, color="w", ls=style, lw=1.2)
            ax.text(grid.y[0] + 0.02 * (grid.y[-1] - grid.y[0]), bed + value, label,
                    color="w", va="bottom", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("y [m]")
    if ylabel:
        ax.set_ylabel("z [m]")
    ax.set_title(f"{title}, t = {s.time:.2f} s", fontsize=9)
    return mesh


def _profile(ax, grid: FaceGrid, s: LoadSnapshot, colour: str, label: str, bed: float):
    z, p = profile(grid, s.pmap)
    ax.step(p / 1e3, z, where="mid", color=colour, label=f"p(z) {label}")
    if np.isfinite(s.h) and s.h > 0:
        width = grid.area.sum(axis=0) / np.diff(grid.z)  # solid width of each row [m]
        zz = np.linspace(0.0, s.h, 50)
        w = np.interp(bed + zz, grid.centres[1], width)
        tri = (1.0 - zz / s.h)
        for shape, style in ((tri, ":"), (np.ones_like(zz), "--")):
            scale = s.force / np.trapezoid(shape * w, zz)
            ax.plot(scale * shape / 1e3, bed + zz, ls=style, color=colour, lw=0.9)


def draw_load(cid: str, res: CaseResult):
    """The load-distribution figure of one case (see the module text)."""
    t = res.load
    bed = t.bed
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), gridspec_kw={"width_ratios": [3, 3, 2]})
    fig.subplots_adjust(wspace=0.35)
    for ax, snap, title, first in ((axes[0], t.peak, "at F_max", True),
                                   (axes[1], t.rest, "at rest", False)):
        mesh = _map(ax, t.grid, snap, title, bed, ylabel=first)
        fig.colorbar(mesh, ax=ax, label="barrier-normal p [kPa]", shrink=0.8, pad=0.02)
    _profile(axes[2], t.grid, t.peak, "C3", "at F_max", bed)
    _profile(axes[2], t.grid, t.rest, "C0", "at rest", bed)
    axes[2].plot([], [], "k:", label="triangular (h/3)")
    axes[2].plot([], [], "k--", label="uniform (h/2)")
    axes[2].set_xlabel("p [kPa]")
    axes[2].set_ylabel("z [m]")
    axes[2].set_ylim(t.grid.z[0], t.grid.z[-1])
    axes[2].legend(fontsize=7)
    fig.suptitle(f"Load on the barrier face, {cid}", fontsize=10)
    return fig


def load_figures(results: dict[str, CaseResult], out: Path) -> dict[str, list[Path]]:
    """One figure per case with barrier-load frames, ``{title: [png]}`` (none without)."""
    figs = {}
    for cid, res in _cases(results):
        figs[f"Case {cid}: load on the barrier"] = _save(draw_load(cid, res), out,
                                                         f"load_{cid}", ("png",))
    return figs


def load_section(v: _View) -> list[str]:
    """The *Load distribution* section of ``report.md``; [] when no case has the data."""
    cases = [cid for cid, _ in _cases(v.rep.results)]
    if not cases:
        return []
    rows = pd.DataFrame([v.rep.results[c].row for c in cases])
    out = ["## Load distribution", "",
           "Where the load acts on the barrier face (`output.barrier_pressure`; "
           "docs/metrics.md): the height of the resultant above the bed h_F and the loaded "
           "height h (top of the highest grain touching the barrier), h_F/h beside 1/3 for the "
           "triangular (hydrostatic) and 1/2 for the uniform distribution, the relative L2 "
           "misfit of the pressure profile to each, and the peak pressure within 1 D of an "
           "opening's edge over the panel's mean (edge factor), at the load frame nearest "
           "F_max and at the last frame (rest). One figure per case under Figures.", ""]
    for when, words in (("peak", "At F_max"), ("rest", "At rest")):
        out += [f"{words}:", ""] + markdown_table(rows, _table(when)) + [""]
    return out
