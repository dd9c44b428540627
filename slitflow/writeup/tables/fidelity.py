"""The tables of the reproduction's archive and fidelity sections.

``moments`` (the peak load and the two moments, range per slope), ``approach`` (the approach
flow per slope), ``packing`` (a settled-packing archive beside the lattice cases of the paper
study) and ``costs`` (what the cases of an archive cost in wall time). Each reads the
committed archives only (:class:`slitflow.writeup.sources.Archives`) and returns Markdown.
"""

from __future__ import annotations

import json
import math

import pandas as pd

from slitflow.writeup.filters import fmt, kn, span
from slitflow.writeup.sources import Archives, Column, Folder, SourceError
from slitflow.writeup.tables import case_series
from slitflow.writeup.tables.halt_form import rerun_cases
from slitflow.writeup.tables.markdown import markdown_table


def _slopes(table) -> list[float]:
    return sorted({float(s) for s in table.frame["slope"]})


def moments(A: Archives) -> str:
    """F_max^N, M_max_over and M_max_x of the paper cases, min-max per slope (kN, kN m);
    values below 1 kN (m) get two decimals, so that the 10 deg column shows its spread."""
    m = A.paper.metrics.where(state="done")
    slopes = _slopes(m)
    head = [""] + [f"{s:g} deg" for s in slopes]
    rows = []
    for label, col in (("F_max^N [kN]", "F_max_N"), ("M_max_over [kN m]", "M_max_over"),
                       ("M_max_x [kN m]", "M_max_x")):
        cells = []
        for s in slopes:
            c = m.where(slope=s).col(col)
            cells.append(span(c, ".2f" if c.max < 1e3 else ".1f", scale=1e-3))
        rows.append([label] + cells)
    return markdown_table(head, rows)


def approach(A: Archives) -> str:
    """The approach flow of the paper cases before the first contact, min-max per slope
    (``metrics.core.approach_from_series``)."""
    m = A.paper.metrics.where(state="done")
    head = ["slope", "depth [m]", "gauge velocity [m/s]", "front velocity [m/s]", "Fr"]
    rows = []
    for s in _slopes(m):
        g = m.where(slope=s)
        rows.append([f"{s:g} deg", span(g.approach_depth), span(g.approach_velocity),
                     span(g.front_velocity), span(g.froude)])
    return markdown_table(head, rows)


def _label(r: pd.Series) -> str:
    slit = "closed" if str(r["closed"]) == "True" else f"S/r {float(r['slit_over_r']):g}"
    return f"{float(r['slope']):g} deg {slit}"


def _closed_peak(folders: list[Folder], r: pd.Series) -> float:
    """F_max of the closed barrier of ``r``'s slope and seed in the first of ``folders`` that
    holds one done; NaN when none does."""
    for f in folders:
        m = f.metrics
        n = m.count(slope=float(r["slope"]), seed=int(r["seed"]), closed=True, state="done")
        if n:
            return float(m.where(slope=float(r["slope"]), seed=int(r["seed"]), closed=True,
                                 state="done").frame["F_max_N"].iloc[0])
    return math.nan


def _stop(r: pd.Series) -> str:
    if r["reason"] == "end_time":
        return f"not at rest at the {fmt(r['t_end'], '.0f')} s end"
    return f"at rest, {fmt(r['t_end'], '.0f')} s"


def _clog(r: pd.Series) -> str:
    if str(r["closed"]) == "True":
        return "-"
    if str(r["jammed"]) == "True":
        return f"yes, {fmt(r['t_clog'], '.1f')} s"
    return "no"


def _row(r: pd.Series, packing: str, f0: float) -> list[str]:
    ratio = float(r["F_max_N"]) / f0 if f0 > 0 else math.nan
    return [_label(r), packing, f"{int(r['seed'])}", fmt(r["t0"], ".3f"), kn(r["F_max_N"]),
            fmt(ratio), kn(r["F_st_N"]), fmt(r["pct_not_retained"]), _clog(r),
            fmt(r["arch_height_over_Hbar"], ".1f"),
            f"{fmt(r['approach_depth'])} / {fmt(r['froude'])}", _stop(r)]


PACKING_HEAD = ["case", "packing", "seed", "t0 [s]", "F_max^N [kN]", "F_max/F0", "F_st [kN]",
                "%nr", "jammed, t_clog", "arch [H_bar]", "approach depth [m] / Fr", "stop"]


def _done_sorted(table) -> pd.DataFrame:
    done = table.frame[table.frame["state"] == "done"].copy()
    if done.empty:
        raise SourceError(f"{table.source}: no done case")
    done["_open"] = done["closed"].astype(str) != "True"
    return done.sort_values(["slope", "_open", "slit_over_r", "seed"])


def _same_outlet(table, r: pd.Series) -> pd.DataFrame:
    """The done rows of ``table`` at ``r``'s slope with its outlet (closed, or its S/r)."""
    closed = str(r["closed"]) == "True"
    conds = {"slope": float(r["slope"]), "closed": closed, "state": "done"}
    if not closed:
        conds["slit_over_r"] = float(r["slit_over_r"])
    if not table.count(**conds):
        return table.frame.iloc[0:0]
    return table.where(**conds).frame


def packing_pairs(A: Archives, folder: str, slope: float | None = None,
                  closed: bool | None = None) -> list[tuple[pd.Series, pd.Series]]:
    """(settled row, lattice row) for each done case of the settled-packing archive
    ``folder`` (at ``slope``, closed or open when given): the lattice row is the paper
    study's case of the same slope and outlet (seed 12345, the paper study's only seed)."""
    out = []
    for _, r in _done_sorted(A.folder(folder).metrics).iterrows():
        if slope is not None and not math.isclose(float(r["slope"]), slope):
            continue
        if closed is not None and (str(r["closed"]) == "True") != closed:
            continue
        lat = _same_outlet(A.paper.metrics, r)
        if lat.empty:
            raise SourceError(f"{A.paper.metrics.source}: no lattice case for {_label(r)}")
        out.append((r, lat.iloc[0]))
    return out


def packing_delta(A: Archives, folder: str, column: str, slope: float,
                  closed: bool | None = None, relative: bool = True) -> Column:
    """Settled minus lattice in ``column`` over the pairs of :func:`packing_pairs`: in per
    cent of the lattice value (``relative``) or in the column's unit."""
    vals = []
    for s, lat in packing_pairs(A, folder, slope, closed):
        a, b = float(s[column]), float(lat[column])
        vals.append(100.0 * (a / b - 1.0) if relative else a - b)
    return Column(pd.Series(vals, dtype=float).to_numpy(), f"settled - lattice {column}",
                  A.folder(folder).metrics.source)


def packing_values(A: Archives, folder: str, column: str, slope: float,
                   closed: bool | None = None, lattice: bool = False) -> Column:
    """``column`` of the settled cases of :func:`packing_pairs` (or, with ``lattice``, of
    their lattice counterparts), in the pairs' order."""
    vals = [float((lat if lattice else s)[column])
            for s, lat in packing_pairs(A, folder, slope, closed)]
    return Column(pd.Series(vals, dtype=float).to_numpy(), column,
                  A.paper.metrics.source if lattice else A.folder(folder).metrics.source)


def packing(A: Archives, folder: str, f0_from: tuple[str, ...] = ("packing_settled",),
            also: tuple[str, ...] = ()) -> str:
    """Each done case of the settled-packing archive ``folder`` beside the paper study's
    lattice case of the same slope and outlet (:func:`packing_pairs`), and beside the cases
    of the same slope and outlet in the settled archives ``also`` (other seeds).

    F_max/F0 divides by the closed barrier of the same slope, seed and packing: for the
    lattice the paper study's, for a settled case the closed case of its own archive or, when
    that has none, of the first archive of ``f0_from`` that holds it ('-' otherwise).
    """
    own = A.folder(folder)
    rows = []
    for r, lat in packing_pairs(A, folder):
        rows.append(_row(lat, "lattice", _closed_peak([A.paper], lat)))
        for name in also:
            for _, o in _same_outlet(A.folder(name).metrics, r).iterrows():
                rows.append(_row(o, "settled", _closed_peak([A.folder(name)], o)))
        f0 = _closed_peak([own] + [A.folder(n) for n in f0_from if n != folder], r)
        rows.append(_row(r, "settled", f0))
    return markdown_table(PACKING_HEAD, rows)


def _outcome(r: pd.Series) -> str:
    parts = [f"{fmt(r['pct_not_retained'])} % passed"]
    if str(r["closed"]) != "True":
        parts.append(f"jammed at {fmt(r['t_clog'], '.1f')} s" if str(r["jammed"]) == "True"
                     else "not jammed")
        parts.append(f"arch {fmt(r['arch_height_over_Hbar'], '.1f')} H_bar")
    parts.append(_stop(r))
    return ", ".join(parts)


def packing_lines(A: Archives, folder: str) -> str:
    """One Markdown bullet per done case of ``folder``: the settled case's %nr, clogging,
    arch and stop beside the lattice case's (:func:`packing_pairs`)."""
    return "\n".join(f"* {_label(r)}: settled (seed {int(r['seed'])}) {_outcome(r)}; "
                     f"lattice (seed {int(lat['seed'])}) {_outcome(lat)}."
                     for r, lat in packing_pairs(A, folder))


def sampled_vs_averaged(A: Archives, slope: tuple[float, float]) -> Column:
    """100 (F_max_N_avg / F_max_N - 1) of the paper cases at ``slope`` (a closed range):
    how far the peak of the interval means lies from the peak of the 5 ms samples [%]."""
    m = A.paper.metrics.where(state="done", slope=slope)
    v = 100.0 * (m.F_max_N_avg.values.astype(float) / m.F_max_N.values.astype(float) - 1.0)
    return Column(v, "F_max_N_avg/F_max_N - 1 [%]", m.source)


def _walls(folder: Folder, cases: list[str]) -> Column:
    vals = [case_series.wall_minutes(folder, c) for c in cases]
    return Column(pd.Series(vals, dtype=float).to_numpy(), "wall time [min]",
                  f"{folder.label}/cases/*.h5 status_json")


def costs(A: Archives, folder: str = "paper", by: float = 20.0) -> str:
    """Wall time per case of an archive, by slope, for the cases at rest within ``by``
    seconds of release and for the others: number of cases, stop time [s] and wall time
    [min] (the sum of the attempts a case file's ``status_json`` records; a case whose record
    starts with a resumed attempt is left out of the wall time and counted in brackets)."""
    f = A.folder(folder)
    m = f.metrics.where(state="done")
    head = ["slope", f"at rest by {by:g} s: cases", "stop [s]", "wall [min]",
            "later: cases", "stop [s]", "wall [min]"]
    rows = []
    for s in _slopes(m):
        g = m.where(slope=s).frame
        quick = g[(g["reason"] == "quiescent") & (g["t_end"] <= by + 0.5)]
        slow = g.drop(quick.index)
        cells = [f"{s:g} deg"]
        for part in (quick, slow):
            cases = list(part["case"])
            if not cases:
                cells += ["0", "-", "-"]
                continue
            partial = [c for c in cases if not case_series.complete_record(f, c)]
            n = f"{len(cases)}" + (f" ({len(partial)} resumed)" if partial else "")
            t = Column(part["t_end"].to_numpy(float), "t_end", f.metrics.source)
            full = [c for c in cases if c not in partial]
            wall = span(_walls(f, full), ".0f") if full else "-"
            cells += [n, span(t, ".0f"), wall]
        rows.append(cells)
    return markdown_table(head, rows)


def reruns(A: Archives) -> list[str]:
    """The paper cases first archived with the earlier halt form that ran again
    (:func:`slitflow.writeup.tables.halt_form.rerun_cases`)."""
    return rerun_cases(A)[0]


def _same(a, b) -> bool:
    if pd.isna(a) and pd.isna(b):
        return True
    try:
        return float(a) == float(b)
    except (TypeError, ValueError):
        return str(a) == str(b)


#: columns of metrics.csv whose definition changed after paper_halt_v1.csv was written: an open
#: case's approach flow is measured up to its closed reference's first contact
#: (``metrics.core.approach_from_series``), so they differ without the run differing
REDEFINED = ("approach_depth", "approach_velocity", "front_velocity", "froude",
             "approach_source")


def unchanged_by_rerun(A: Archives) -> list[str]:
    """The rerun cases whose every column shared by ``paper_halt_v1.csv`` and the paper
    archive's ``metrics.csv`` (input hash and the :data:`REDEFINED` columns aside) is the same
    to the last digit."""
    old = A.file("paper_halt_v1.csv")
    new = A.paper.metrics
    cols = [c for c in old.frame.columns
            if c in new.frame.columns and c not in ("case", "input_hash", *REDEFINED)]
    out = []
    for cid in reruns(A):
        a, b = old[cid], new[cid]
        if all(_same(a[c], b[c]) for c in cols):
            out.append(cid)
    return out


def resumed_cases(folder: Folder) -> list[str]:
    """The done cases of ``folder`` whose record holds a resumed attempt."""
    m = folder.metrics
    return [c for c in m.frame.loc[m.frame["state"] == "done", "case"]
            if any(a["mode"] == "resume" for a in case_series.attempts(folder, c))]


def grains(folder: Folder, case: str, mass: float) -> int:
    """``mass`` [kg] in grains of the case (``derived.grain_mass``; one size)."""
    gm = case_series.grain_mass(folder, case)
    return int(round(float(mass) / gm))


def pending(A: Archives) -> int:
    """How many cases ``docs/reproduction/pending.json`` lists (``{archive: {case: why}}``):
    the cases of the committed studies their archives do not yet hold as done and current."""
    path = A.root / "pending.json"
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SourceError(f"{path}: unreadable ({exc})") from None
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise SourceError(f"{path}: not an object of {{archive: {{case: reason}}}}")
    return sum(len(v) for v in data.values())


def cell_sizes(A: Archives, slopes=(30.0, 35.0, 40.0), slits=(4.0, 5.0, 6.0)) -> str:
    """The number of runs per design cell (``design/design.csv``, case rows), as one number
    when every cell has as many, else as ``min-max``."""
    d = A.design.design
    n = [len(d.where(level="case", closed=False, slope=s, slit_over_r=k))
         for s in slopes for k in slits]
    return f"{min(n)}" if min(n) == max(n) else f"{min(n)}-{max(n)}"


def runs_of(values) -> str:
    """Whole numbers as runs of consecutive ones, ``[2, 3, 4, 5, 7, 8]`` as "2-5 and 7-8":
    how the prose names a set of S/r."""
    v = sorted({int(round(float(x))) for x in values})
    if not v:
        return "none"
    runs, lo = [], v[0]
    for a, b in zip(v, v[1:] + [None], strict=True):
        if b != a + 1:
            runs.append(f"{lo}" if lo == a else f"{lo}-{a}")
            lo = b
    return runs[0] if len(runs) == 1 else ", ".join(runs[:-1]) + " and " + runs[-1]
