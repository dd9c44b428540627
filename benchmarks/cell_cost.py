"""The cost of the design replicates per (slope, S/r) cell, from the archives alone.

    python benchmarks/cell_cost.py docs/reproduction/paper docs/reproduction/replicates \
        docs/reproduction/design_reps_a ... [--slopes 30 35 40] [--slits 4 5 6]

For every finished open-barrier case of the archives: its cell (slope, S/r), whether the deck
sorted the atoms (``run.sort_atoms`` of the case's ``case_json``), its simulated time and wall
time (``status_json``, as the runner recorded them). Per cell and sorting: the cases, their
summed wall time, and the wall time per simulated second, the measure that compares runs that
stopped at different times (a jam ends a run early, a slit still discharging runs to the end
time). The last table sums the cells. Wall times are those of a shared two-core machine with
two lanes busy; what else ran beside a case is in ``docs/performance.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from slitflow.archive.layout import read_attrs
from slitflow.archive.read import ArchiveError, case_path, read_index


def case_costs(archive: Path) -> list[dict]:
    """One row per finished open-barrier case of ``archive``."""
    rows = []
    for cid in sorted(read_index(archive)["cases"]):
        try:
            a = read_attrs(case_path(archive, cid))
            st = json.loads(a.get("status_json") or "{}")
            cj = json.loads(a.get("case_json") or "{}")
        except (OSError, ValueError, ArchiveError):
            continue
        case = cj.get("case") or {}
        if a.get("state") != "done" or case.get("closed") or not isinstance(st, dict):
            continue
        run = (cj.get("parameters") or {}).get("run") or {}
        rows.append(dict(study=archive.name, case=cid, slope=float(case["slope"]),
                         slit_over_r=round(float(case["slit_over_r"]), 6),
                         sorted=bool(run.get("sort_atoms")),
                         wall_min=float(st.get("wall_time_s") or 0.0) / 60.0,
                         sim_s=float(st.get("sim_time") or 0.0),
                         resumed=any(t.get("mode") == "resume"
                                     for t in st.get("attempts") or [])))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("archives", nargs="+", type=Path)
    ap.add_argument("--slopes", nargs="*", type=float, default=[30.0, 35.0, 40.0])
    ap.add_argument("--slits", nargs="*", type=float, default=[4.0, 5.0, 6.0])
    args = ap.parse_args(argv)
    rows = [r for a in args.archives for r in case_costs(a)
            if r["slope"] in args.slopes and r["slit_over_r"] in args.slits]
    cells: dict[tuple, list[dict]] = {}
    for r in rows:
        cells.setdefault((r["slope"], r["slit_over_r"], r["sorted"]), []).append(r)
    print("| θ [°] | S/r | sorted | cases | wall [min] | simulated [s] | wall per simulated s "
          "[min/s] | resumed |")
    print("|---|---|---|---|---|---|---|---|")
    for (slope, sr, srt), rs in sorted(cells.items()):
        wall, sim = sum(r["wall_min"] for r in rs), sum(r["sim_s"] for r in rs)
        print(f"| {slope:g} | {sr:g} | {'yes' if srt else 'no'} | {len(rs)} | {wall:.1f} | "
              f"{sim:.0f} | {wall / sim:.3f} | {sum(r['resumed'] for r in rs)} |")
    print()
    print("| sorted | cases | wall [min] | simulated [s] | wall per simulated s [min/s] |")
    print("|---|---|---|---|---|")
    for srt in (False, True):
        rs = [r for r in rows if r["sorted"] == srt]
        if rs:
            wall, sim = sum(r["wall_min"] for r in rs), sum(r["sim_s"] for r in rs)
            print(f"| {'yes' if srt else 'no'} | {len(rs)} | {wall:.0f} | {sim:.0f} | "
                  f"{wall / sim:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
