"""The graded study beside the monodisperse cases of the same slope and S/D.

Per outlet of ``graded40`` (lognormal, D50 = 0.1 m, settled, 40 deg): the graded case, the
monodisperse case of the same settled packing (``packing_settled`` for the closed barrier and
S/D 3, ``mono40_settled`` for S/D 5 and 8) and the paper study's lattice case of the same S
(S/D 3 and 5: S/r 6 and 10; the paper has no S/r 16). Columns from each archive's
``metrics.csv``: %nr, the state at the end, arch height over H_bar, F_max^N and the stop time.
"""

from __future__ import annotations

from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives, Table, finite
from slitflow.writeup.tables.markdown import markdown_table

#: outlet -> (graded case, settled monodisperse (archive, case), lattice monodisperse case)
ROWS = [
    ("closed", "theta40_closed", ("packing_settled", "theta40_closed"), "theta40_closed"),
    ("S/D 3", "theta40_S0.3m", ("packing_settled", "theta40_Sr6"), "theta40_Sr6"),
    ("S/D 5", "theta40_S0.5m", ("mono40_settled", "theta40_S0.5m"), "theta40_Sr10"),
    ("S/D 8", "theta40_S0.8m", ("mono40_settled", "theta40_S0.8m"), None),
]


def cell(table: Table, cid: str | None) -> str:
    if cid is None:
        return "-"
    r = table[cid]
    if r["state"] != "done":
        return "-"
    closed = str(r["closed"]) == "True"
    state = "closed" if closed else ("clogged" if str(r["jammed"]) == "True"
                                     else "not clogged")
    arch = r["arch_height_over_Hbar"]
    return ", ".join([f"{fmt(r['pct_not_retained'], '.1f')} %", state,
                      f"arch {fmt(arch, '.1f')}" if finite(arch) else "-",
                      f"{fmt(r['F_max_N'] / 1e3, '.1f')} kN", f"{fmt(r['t_end'], '.0f')} s"])


def graded(A: Archives) -> str:
    rows = [[name, cell(A.graded40.metrics, g), cell(A.folder(study).metrics, m),
             cell(A.paper.metrics, lat)] for name, g, (study, m), lat in ROWS]
    return markdown_table(["outlet", "graded, settled", "monodisperse, settled",
                           "monodisperse, lattice (paper)"], rows)
