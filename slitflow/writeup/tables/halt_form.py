"""The paper cases under the two halt forms, side by side.

``docs/reproduction/paper_halt_v1.csv`` keeps the metrics of the paper cases as first
archived, with the deck whose halt test did not ask the window's last check to be quiet
(identified by its input hash). The paper archive holds each case as it is now; a case whose
archived input hash differs from the earlier one ran again with the current deck.
"""

from __future__ import annotations

from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives
from slitflow.writeup.tables.markdown import markdown_table

HEAD = ["case", "stop time [s]", "%nr", "jammed", "arch [H_bar]", "F_max [kN]"]


def rerun_cases(A: Archives) -> tuple[list[str], list[str]]:
    """(rerun, still to run): the first-archived cases by whether their deck changed."""
    rerun, pending = [], []
    for _, o in A.file("paper_halt_v1.csv").frame.iterrows():
        cid = o["case"]
        same = A.paper.attr(cid, "input_hash") == o["input_hash"]
        done = A.paper.attr(cid, "state") == "done"
        (pending if same or not done else rerun).append(cid)
    return rerun, pending


def halt_form(A: Archives) -> str:
    old = A.file("paper_halt_v1.csv")
    new = A.paper.metrics
    rerun, _ = rerun_cases(A)
    rows = []
    for cid in rerun:
        o, n = old[cid], new[cid]
        rows.append([cid,
                     f"{fmt(o['t_end'], '.1f')} / {fmt(n['t_end'], '.1f')}",
                     f"{fmt(o['pct_not_retained'])} / {fmt(n['pct_not_retained'])}",
                     f"{fmt(o['jammed'], '')} / {fmt(n['jammed'], '')}",
                     f"{fmt(o['arch_height_over_Hbar'], '.1f')} / "
                     f"{fmt(n['arch_height_over_Hbar'], '.1f')}",
                     f"{fmt(o['F_max_N'] / 1e3)} / {fmt(n['F_max_N'] / 1e3)}"])
    return markdown_table(HEAD, rows)
