"""The design replicates cell by cell, and the clogging fits of each reading.

Reads the case rows of ``design.csv`` of the design reports (``docs/reproduction/design``:
jammed; ``design_retained50``: jammed with half the mass retained) and gives per (slope, S/r)
cell n, every run as seed: %nr and t_clog (or "free" with its end time) and the clogging
probability of each reading with its Wilson interval; :func:`design_fits` the per-slope fit
rows (S_c/D with its profile-likelihood set, or the separation bracket).
"""

from __future__ import annotations

from slitflow.writeup.filters import fmt, wilson
from slitflow.writeup.sources import Archives, Table
from slitflow.writeup.tables.markdown import markdown_table


def case_rows(table: Table, slope: float, sr: float) -> Table:
    return table.where(level="case", closed=False, slope=slope, slit_over_r=sr) \
        .sorted("seed")


def probability(cell: Table) -> str:
    return wilson(cell.count(jammed=True), len(cell))


def run_text(r) -> str:
    jammed = str(r["jammed"]) == "True"
    when = f"{fmt(r['t_clog'], '.0f')} s" if jammed else f"free at {fmt(r['t_end'], '.0f')} s"
    return f"{int(r['seed'])}: {fmt(r['pct_not_retained'], '.1f')} %, {when}"


def design_cells(A: Archives, slopes=(30.0, 35.0, 40.0), slits=(4.0, 5.0, 6.0)) -> str:
    jam, half = A.design.design, A.design_retained50.design
    rows = []
    for slope in slopes:
        for sr in slits:
            g = case_rows(jam, slope, sr)
            rows.append([f"{slope:g}°, {sr:g}", str(len(g)),
                         "; ".join(run_text(r) for r in g), probability(g),
                         probability(case_rows(half, slope, sr))])
    return markdown_table(["θ, S/r", "n", "runs (seed: %nr, t_clog)",
                           "P(jammed within t_end) [95 % Wilson]", "P (design_retained50)"],
                          rows)


def interval_text(r, tag: str) -> str:
    """S_c/D at P = 0.5 or 0.9 with its 95 % profile-likelihood set as ``design.csv`` holds
    it (``Sc_over_D_<tag>_set``: a union of pieces, open where unbounded)."""
    est = fmt(r[f"Sc_over_D_{tag}"])
    pieces = r.get(f"Sc_over_D_{tag}_set")
    if isinstance(pieces, str) and pieces:
        return f"{est} {pieces}"
    return f"{est} [{fmt(r[f'Sc_over_D_{tag}_low'])}, {fmt(r[f'Sc_over_D_{tag}_high'])}]"


def fit_cell(r, tag: str) -> str:
    if r["status"] == "fitted":
        return interval_text(r, tag)
    if r["status"] == "one outcome":
        return f"> {r['bracket_low']:g}" if tag == "50" else ""
    return f"bracket {r['bracket_low']:g}–{r['bracket_high']:g}" if tag == "50" else ""


def design_fits(A: Archives, slopes=(30.0, 35.0, 40.0)) -> str:
    rows = []
    for name in ("design", "design_retained50"):
        d = A.folder(name).design.where(level="slope", slope=list(slopes))
        for r in d.sorted("model", "slope"):
            fitted = r["status"] == "fitted"
            rows.append([name, f"{r['slope']:g}°", r["model"], f"{int(r['n'])}",
                         fit_cell(r, "50"), fit_cell(r, "90"),
                         fmt(r["mcfadden_r2"]) if fitted else ""])
    return markdown_table(["reading", "θ", "model", "n", "S_c/D at P = 0.5 [95 %]",
                           "at P = 0.9", "McFadden R²"], rows)
