"""The design replicates cell by cell, as ``docs/reproduction.md`` tabulates them.

    python benchmarks/design_cells.py docs/reproduction/design [OTHER_READING_DIR] \
        [--slopes 30 35 40] [--slits 4 5 6]

Reads the per-case rows of ``design.csv`` of a design report (``slitflow report`` of the paper
archive pooled with the replicate archives) and prints, per (slope, S/r) cell: n, every run as
seed: %nr and t_clog (or "free" with its end time), the clogging probability with its Wilson
interval and, with a second report folder (the same archives reported with another clogging
reading, e.g. ``--clog-min-retained 0.5``), that reading's probability beside it; then the
per-slope rows of each ``design.csv`` (S_c/D with its interval, or the separation bracket).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from slitflow.metrics.core import wilson_interval


def cases(report: Path) -> pd.DataFrame:
    d = pd.read_csv(report / "design.csv")
    d = d[(d["level"] == "case") & ~d["closed"].astype(str).eq("True")].copy()
    d["jammed"] = d["jammed"].astype(str).eq("True")
    d["slit_over_r"] = d["slit_over_r"].astype(float).round(6)
    return d


def probability(g: pd.DataFrame) -> str:
    p, lo, hi = wilson_interval(int(g["jammed"].sum()), len(g))
    return f"{int(g['jammed'].sum())}/{len(g)} [{lo:.2f}, {hi:.2f}]"


def run_text(r) -> str:
    when = f"{r['t_clog']:.0f} s" if r["jammed"] else f"free at {r['t_end']:.0f} s"
    return f"{int(r['seed'])}: {r['pct_not_retained']:.1f} %, {when}"


def _ci(r, tag: str) -> str:
    if r["status"] != "fitted":
        lo, hi = r["bracket_low"], r["bracket_high"]
        return f"bracket {lo:g}–{hi:g}" if r["status"] != "one outcome" else f"> {lo:g}"
    return (f"{r[f'Sc_over_D_{tag}']:.2f} [{r[f'Sc_over_D_{tag}_low']:.2f}, "
            f"{r[f'Sc_over_D_{tag}_high']:.2f}]")


def fits(report: Path, slopes: list[float]) -> list[list[str]]:
    """Rows (reading, slope, model, S_c/D at 0.5 and 0.9, McFadden R²) of design.csv."""
    d = pd.read_csv(report / "design.csv")
    d = d[(d["level"] == "slope") & d["slope"].isin(slopes)]
    return [[report.name, f"{r['slope']:g}°", r["model"], f"{int(r['n'])}",
             _ci(r, "50"), _ci(r, "90") if r["status"] == "fitted" else "",
             f"{r['mcfadden_r2']:.2f}" if r["status"] == "fitted" else ""]
            for _, r in d.sort_values(["model", "slope"]).iterrows()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", type=Path)
    ap.add_argument("other", type=Path, nargs="?")
    ap.add_argument("--slopes", nargs="*", type=float, default=[30.0, 35.0, 40.0])
    ap.add_argument("--slits", nargs="*", type=float, default=[4.0, 5.0, 6.0])
    args = ap.parse_args(argv)
    d = cases(args.report)
    other = cases(args.other) if args.other else None
    head = ["θ, S/r", "n", "runs (seed: %nr, t_clog)", "P(jammed within t_end) [95 % Wilson]"]
    if other is not None:
        head.append(f"P ({args.other.name})")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for slope in args.slopes:
        for sr in args.slits:
            g = d[(d["slope"] == slope) & (d["slit_over_r"] == sr)].sort_values("seed")
            if g.empty:
                continue
            row = [f"{slope:g}°, {sr:g}", str(len(g)),
                   "; ".join(run_text(r) for _, r in g.iterrows()), probability(g)]
            if other is not None:
                o = other[(other["slope"] == slope) & (other["slit_over_r"] == sr)]
                row.append(probability(o) if len(o) else "–")
            print("| " + " | ".join(row) + " |")
    print()
    print("| reading | θ | model | n | S_c/D at P = 0.5 [95 %] | at P = 0.9 | McFadden R² |")
    print("|---|---|---|---|---|---|---|")
    for rep in [args.report] + ([args.other] if args.other else []):
        for row in fits(rep, args.slopes):
            print("| " + " | ".join(row) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
