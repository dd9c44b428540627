"""The graded study beside the monodisperse cases of the same slope and S/D, as Markdown.

    python benchmarks/graded_table.py [docs/reproduction]

Per outlet of ``graded40`` (lognormal, D50 = 0.1 m, settled, 40 deg): the graded case, the
monodisperse case of the same settled packing (``packing_settled`` for the closed barrier and
S/D 3, ``mono40_settled`` for S/D 5 and 8) and the paper study's lattice case of the same S
(S/D 3 and 5: S/r 6 and 10; the paper has no S/r 16). Columns from each archive's
``metrics.csv`` (the report's): %nr, jammed, arch height over H_bar, F_max^N and the stop
time. A case an archive does not hold as done is shown as "-".
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

#: outlet -> (graded case, settled monodisperse (study, case), lattice monodisperse case)
ROWS = [
    ("closed", "theta40_closed", ("packing_settled", "theta40_closed"), "theta40_closed"),
    ("S/D 3", "theta40_S0.3m", ("packing_settled", "theta40_Sr6"), "theta40_Sr6"),
    ("S/D 5", "theta40_S0.5m", ("mono40_settled", "theta40_S0.5m"), "theta40_Sr10"),
    ("S/D 8", "theta40_S0.8m", ("mono40_settled", "theta40_S0.8m"), None),
]


def metrics(root: Path, study: str) -> pd.DataFrame:
    path = root / study / "metrics.csv"
    if not path.is_file():
        return pd.DataFrame(columns=["case"]).set_index("case")
    df = pd.read_csv(path)
    return df[df["state"] == "done"].set_index("case")


def cell(df: pd.DataFrame, cid: str | None) -> str:
    if cid is None or cid not in df.index:
        return "-"
    r = df.loc[cid]
    arch = r.get("arch_height_over_Hbar")
    jam = r.get("jammed")
    parts = [f"{float(r['pct_not_retained']):.1f} %",
             "closed" if bool(r.get("closed")) else ("clogged" if str(jam) == "True"
                                                     else "not clogged"),
             "-" if arch is None or (isinstance(arch, float) and math.isnan(arch))
             else f"arch {float(arch):.1f}",
             f"{float(r['F_max_N']) / 1e3:.1f} kN", f"{float(r['t_end']):.0f} s"]
    return ", ".join(parts)


def main() -> int:
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs/reproduction"
    tables = {name: metrics(root, name) for name in
              {"graded40", "paper", *(study for _, _, (study, _), _ in ROWS)}}
    print("| outlet | graded, settled | monodisperse, settled | monodisperse, lattice (paper) |")
    print("|---|---|---|---|")
    for name, g, (study, m), lat in ROWS:
        print(f"| {name} | {cell(tables['graded40'], g)} | {cell(tables[study], m)} | "
              f"{cell(tables['paper'], lat)} |")
    print("\neach cell: %nr, state at the end, arch [H_bar], F_max^N, stop time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
