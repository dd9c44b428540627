"""The two-slit barriers beside the one slit of the same open width and the one narrow slit.

Each two-slit archive (``docs/reproduction/multislit_sp05``, ``multislit_sp10``: two slits of
S/2 with their centres 0.5 or 1.0 m apart) has a ``comparison.csv`` from ``slitflow report
--baseline docs/reproduction/paper`` that sets each case beside the paper study's one slit of
width S. :func:`two_slit_rows` adds what the write-up's argument needs and no table holds: the
paper study's single slit of width S/2 (the same narrow slit alone), the mass that had passed
the gauge when the peak force came (from the case files' series), and how the passed grains
divide between the two slits (from the case files' passed grains, each given to the slit
nearest to where it crosses the gauge).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Archives, SourceError, Table
from slitflow.writeup.tables.markdown import markdown_table
from slitflow.writeup.tables.replicates import case_tables, is_true

#: the two-slit archives, by the centre-to-centre spacing of their slits [m]
ARCHIVES = {0.5: "multislit_sp05", 1.0: "multislit_sp10"}


def passed_at_peak(A: Archives, folder: str, case: str) -> float:
    """The percentage of the released mass that had passed the gauge at the time of the peak
    normal force, t0 + t_lag (``metrics.csv``), read from the case's passed-mass series."""
    m = A.folder(folder).metrics[case]
    s = case_tables(A, folder, case).series
    t_peak = float(m["t0"]) + float(m["t_lag"])
    i = min(int(np.searchsorted(s["time"].to_numpy(float), t_peak)), len(s) - 1)
    return 100.0 * float(s["passed_mass"].iloc[i]) / float(m["released_mass"])


def slit_sides(A: Archives, folder: str, case: str) -> list[dict]:
    """Per slit of a case (in the order of ``derived.barrier.slits``, lower y first): the
    number of grains that passed it and the time the last of them crossed the gauge [s].

    A passed grain is given to the slit nearest to its y where it crosses the gauge (its
    distance to the slit's y range), as ``metrics.openings`` gives grains to openings; the
    gauge lies ``geometry.gauge_offset`` downstream of the barrier, so a grain that drifts
    past the midline between two slits before the gauge is counted with the other slit.
    """
    t = case_tables(A, folder, case)
    slits = np.asarray(t.case_json["derived"]["barrier"].get("slits") or [], float)
    if len(slits) < 2:
        raise SourceError(f"docs/reproduction/{folder}/cases/{case}.h5: fewer than two slits")
    y = t.passed["y"].to_numpy(float)
    gap = np.maximum(np.maximum(slits[None, :, 0] - y[:, None], 0.0),
                     y[:, None] - slits[None, :, 1])
    nearest = np.argmin(gap, axis=1)
    times = t.passed["time"].to_numpy(float)
    return [{"grains": int((nearest == i).sum()),
             "t_last": float(times[nearest == i].max()) if (nearest == i).any()
             else float("nan")} for i in range(len(slits))]


def narrow_case(slope: float, each_over_r: float) -> str:
    """The paper study's case id of one slit of ``each_over_r`` at ``slope``."""
    return f"theta{slope:g}_Sr{each_over_r:g}"


def two_slit_rows(A: Archives) -> Table:
    """One row per two-slit case of every archive in :data:`ARCHIVES`: its ``comparison.csv``
    row (the one-slit baseline as ``*_baseline``), its ``metrics.csv`` row's t_clog, the
    baseline's t_clog, the paper study's single slit of S/2 (``*_narrow``), the passed mass at
    the peak of both, and per slit the grains passed and the time of the last one."""
    rows = []
    for spacing, folder in ARCHIVES.items():
        metrics = A.folder(folder).metrics
        for c in A.folder(folder).comparison:
            cid, base = str(c["case"]), str(c["baseline_case"])
            m = metrics[cid]
            each = float(m["slit_over_r"])
            narrow = A.paper.metrics[narrow_case(float(c["slope"]), each)]
            a, b = slit_sides(A, folder, cid)[:2]
            rows.append({
                **c.to_dict(), "archive": folder, "spacing": spacing,
                "each_over_r": each, "slit_width": float(m["slit_width"]),
                "edge_gap": float(m["slit_spacing"]) - float(m["slit_width"]),
                "t_clog": float(m["t_clog"]),
                "t_clog_baseline": float(A.paper.metrics[base]["t_clog"]),
                "pct_not_retained_narrow": float(narrow["pct_not_retained"]),
                "F_over_F0_narrow": float(narrow["F_over_F0"]),
                "passed_ratio_narrow": float(c["pct_not_retained"])
                / float(narrow["pct_not_retained"]),
                "pct_at_peak": passed_at_peak(A, folder, cid),
                "pct_at_peak_baseline": passed_at_peak(A, "paper", base),
                "grains_a": a["grains"], "grains_b": b["grains"],
                "t_last_a": a["t_last"], "t_last_b": b["t_last"],
                "t_last_gap": abs(a["t_last"] - b["t_last"]),
            })
    return Table(pd.DataFrame(rows), " + ".join(
        f"docs/reproduction/{f}/comparison.csv" for f in ARCHIVES.values()))


def spacing_differences(T: Table) -> list[float]:
    """|%nr at one spacing - %nr at the other| [percentage points] per slope and slit width of
    :func:`two_slit_rows` (the first two spacings of :data:`ARCHIVES`)."""
    first, second = (ARCHIVES[s] for s in list(ARCHIVES)[:2])
    out = []
    for r in T.where(archive=first):
        o = T.where(archive=second, slope=float(r["slope"]),
                    each_over_r=float(r["each_over_r"])).rows[0]
        out.append(abs(float(r["pct_not_retained"]) - float(o["pct_not_retained"])))
    return out


def _triple(pct, arch, f_over_f0, when) -> str:
    return f"{fmt(pct, '.1f')} % / {fmt(arch, '.1f')} / {fmt(f_over_f0)} ({when})"


def _when(jammed, t_clog) -> str:
    return f"{fmt(t_clog, '.1f')} s" if is_true(jammed) else "no clogging"


def two_slit_table(A: Archives, T: Table | None = None) -> str:
    """Per slope and open width: the one slit of S, the two slits of S/2 at each spacing, and
    %nr of the one slit of S/2 (from :func:`two_slit_rows`, or ``T`` if given)."""
    T = two_slit_rows(A) if T is None else T
    spacings = list(ARCHIVES)
    rows = []
    first = T.where(archive=ARCHIVES[spacings[0]]).sorted("slope", "open_over_r")
    for r in first:
        cells = [f"{r['slope']:g}°, {r['open_over_r']:.0f}",
                 _triple(r["pct_not_retained_baseline"], r["arch_height_over_Hbar_baseline"],
                         r["F_over_F0_baseline"], _when(r["jammed_baseline"],
                                                        r["t_clog_baseline"]))]
        for sp in spacings:
            o = T.where(archive=ARCHIVES[sp], slope=float(r["slope"]),
                        open_over_r=float(r["open_over_r"])).rows[0]
            cells.append(_triple(o["pct_not_retained"], o["arch_height_over_Hbar"],
                                 o["F_over_F0"], _when(o["jammed"], o["t_clog"])))
        cells.append(f"{fmt(r['pct_not_retained_narrow'])} %")
        rows.append(cells)
    head = (["θ, S/r (open width)", "one slit of S: %nr / arch / F/F0"]
            + [f"two of S/2, {sp:.1f} m: %nr / arch / F/F0" for sp in spacings]
            + ["one slit of S/2: %nr"])
    return markdown_table(head, rows)
