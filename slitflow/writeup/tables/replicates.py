"""The replicate and design-replicate runs as the write-up quotes them.

The replicate section of ``docs/reproduction.md`` reads the same runs three ways: the paper
study's seed beside the seeds of ``docs/reproduction/replicates`` (per seed, from each
archive's ``metrics.csv``), the pooled cells of the design report (the case rows of
``docs/reproduction/design/design.csv`` and ``design_retained50/design.csv``, each with the
archive it comes from in ``source``), and what the case files' series say about the runs that
were still discharging when their end time stopped them. Those runs are found from the case
file's stop ``reason`` (``end_time``) and its study's ``run.end_time``, never from a list typed
into the prose, so a rerun that moves a run in or out of the list moves the sentence with it.

A qualitative sentence whose truth depends on the numbers ("all three jam") is checked by
:func:`expect`, which stops the render with the claim that no longer holds instead of letting
the prose drift from the archives.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.archive.layout import read_case_file
from slitflow.metrics.clogging import logistic_fit, open_outcomes
from slitflow.writeup.filters import fmt, wilson
from slitflow.writeup.sources import Archives, SourceError, Table
from slitflow.writeup.tables.halt_form import rerun_cases
from slitflow.writeup.tables.markdown import markdown_table

#: the replicate cells in the order the write-up's table lists them
REPLICATE_CELLS = ((30.0, 5.0), (30.0, 6.0), (40.0, 5.0), (40.0, 6.0), (30.0, 7.0),
                   (40.0, 7.0))


class ClaimError(SourceError):
    """A sentence of a write-up states something the archives no longer show."""


def expect(condition, claim: str) -> str:
    """``""`` when ``condition`` holds; otherwise :class:`ClaimError` naming ``claim``.

    A template writes ``{{ tables.expect(n == 3, "30 deg S/r 5: all three runs jam") }}``
    beside the sentence that says so, so that the render fails where a rerun makes the
    sentence false.
    """
    if not bool(condition):
        raise ClaimError(f"write-up claim no longer holds in the archives: {claim}")
    return ""


def is_true(v) -> bool:
    """A ``jammed``/``closed`` cell of a CSV as a boolean (``True`` or the text ``True``)."""
    return str(v) == "True"


def pooled(A: Archives, *folders: str) -> Table:
    """The ``metrics.csv`` rows of several archives in one table, each with its archive's name
    in ``source`` (the way the design report pools them)."""
    frames = []
    for name in folders:
        f = A.folder(name).metrics.frame.copy()
        f["source"] = name
        frames.append(f)
    return Table(pd.concat(frames, ignore_index=True),
                 " + ".join(f"docs/reproduction/{n}/metrics.csv" for n in folders))


def replicate_runs(A: Archives, slope: float, sr: float) -> Table:
    """The open-barrier runs of one replicate cell: the paper study's seed and those of the
    replicate archive, by seed."""
    return pooled(A, "paper", "replicates").where(slope=slope, slit_over_r=sr, closed=False) \
        .sorted("seed")


def run_text(r) -> str:
    """One run of the replicate table: %nr, t_clog (or free at the end time), arch height."""
    when = (f"{fmt(r['t_clog'], '.1f')} s" if is_true(r["jammed"])
            else f"free at {fmt(r['t_end'], '.0f')} s")
    return f"{fmt(r['pct_not_retained'], '.1f')} %, {when}, " \
        f"{fmt(r['arch_height_over_Hbar'], '.1f')}"


def paper_reruns(A: Archives, cells=REPLICATE_CELLS) -> list[str]:
    """The paper study's cases of these cells that ran again with main's deck after their
    first archiving (``halt_form.rerun_cases``)."""
    rerun = set(rerun_cases(A)[0])
    return [str(r["case"]) for slope, sr in cells for r in replicate_runs(A, slope, sr)
            if r["source"] == "paper" and r["case"] in rerun]


def relative_range(col) -> float:
    """(max - min) / mean of a column, in percent: how far the runs of one cell spread."""
    return 100.0 * (col.max - col.min) / col.mean


def spread_over_cells(A: Archives, column: str, cells=REPLICATE_CELLS) -> list[float]:
    """:func:`relative_range` of ``column`` over the seeds of each replicate cell."""
    return [relative_range(replicate_runs(A, slope, sr).col(column)) for slope, sr in cells]


def replicate_table(A: Archives, cells=REPLICATE_CELLS) -> str:
    """Per replicate cell: each seed's run, then P(clog) with its Wilson interval and %nr
    mean ± sd from the pooled ``replicates/replicates.csv``."""
    pooled_cells = A.replicates.replicates
    seeds = sorted({int(r["seed"]) for slope, sr in cells
                    for r in replicate_runs(A, slope, sr)})
    rows = []
    for slope, sr in cells:
        runs = {int(r["seed"]): r for r in replicate_runs(A, slope, sr)}
        p = pooled_cells.where(slope=slope, slit_over_r=sr, closed=False).rows
        if len(p) != 1:
            raise SourceError(f"{pooled_cells.source}: {len(p)} rows for {slope:g} deg "
                              f"S/r {sr:g}, one expected")
        p = p[0]
        rows.append([f"{slope:g} deg, S/r {sr:g}"]
                    + [run_text(runs[s]) if s in runs else "-" for s in seeds]
                    + [wilson(p["n_jammed"], p["n"]),
                       f"{fmt(p['pct_not_retained_mean'], '.1f')} ± "
                       f"{fmt(p['pct_not_retained_std'], '.1f')} %"])
    head = (["case"] + [f"seed {s}" + (" (paper study)" if i == 0 else "")
                        for i, s in enumerate(seeds)]
            + ["P(clog) [95 % Wilson]", "%nr mean ± sd"])
    return markdown_table(head, rows)


def design_runs(A: Archives, slope: float, slits=None, folder: str = "design") -> Table:
    """The open-barrier case rows of a design report's ``design.csv`` at one slope and the
    S/r of ``slits`` (one value or several; None: every S/r), by S/r and seed."""
    conds = {"level": "case", "closed": False, "slope": slope}
    if slits is not None:
        conds["slit_over_r"] = list(slits) if isinstance(slits, list | tuple) else slits
    return A.folder(folder).design.where(**conds).sorted("slit_over_r", "seed")


@lru_cache(maxsize=256)
def _case(path: str):
    return read_case_file(Path(path), path)


def case_tables(A: Archives, folder: str, case: str):
    """The decoded tables of one archived case (``slitflow.archive.layout.read_case_file``):
    its series in SI, its passed grains, its case.json and status."""
    path = A.folder(folder).path / "cases" / f"{case}.h5"
    if not path.is_file():
        raise SourceError(f"{path}: no such case file")
    return _case(str(path))


def end_time(A: Archives, folder: str, case: str) -> float:
    """The run's end time [s] as its study set it (``run.end_time`` of the case.json)."""
    return float(case_tables(A, folder, case).case_json["parameters"]["run"]["end_time"])


def discharge_rate(A: Archives, folder: str, case: str, window: float = 10.0) -> float:
    """Mass passing the gauge per second [kg/s] over the last ``window`` seconds of the run:
    the passed-mass series' rise over that window divided by its length."""
    s = case_tables(A, folder, case).series
    t, m = s["time"].to_numpy(float), s["passed_mass"].to_numpy(float)
    i = int(np.searchsorted(t, t[-1] - window))
    return float((m[-1] - m[i]) / (t[-1] - t[i]))


@dataclass
class StillDischarging:
    """A run the end time stopped before it jammed or came to rest."""

    slope: float
    slit_over_r: float
    seed: int
    source: str
    case: str
    pct_not_retained: float
    end_time: float
    rate: float


def still_discharging(A: Archives, folder: str = "design", slopes=(30.0, 35.0, 40.0),
                      slits=(4.0, 5.0, 6.0), window: float = 10.0) -> list[StillDischarging]:
    """The runs of the design cells that were neither jammed nor at rest when their end time
    stopped them (case file ``reason`` = ``end_time``), by slope, S/r and seed, with what had
    passed and the discharge over the last ``window`` seconds."""
    out = []
    for slope in slopes:
        for r in design_runs(A, slope, slits, folder):
            if is_true(r["jammed"]):
                continue
            src, cid = str(r["source"]), str(r["case"])
            if A.folder(src).attr(cid, "reason") != "end_time":
                continue
            out.append(StillDischarging(float(r["slope"]), float(r["slit_over_r"]),
                                        int(r["seed"]), src, cid,
                                        float(r["pct_not_retained"]), end_time(A, src, cid),
                                        discharge_rate(A, src, cid, window)))
    return out


def latest_jam(A: Archives, folder: str = "design", slopes=(30.0, 35.0, 40.0),
               slits=(4.0, 5.0, 6.0)) -> pd.Series:
    """The jammed run of the design cells with the latest t_clog."""
    rows = [r for s in slopes for r in design_runs(A, s, slits, folder)
            if is_true(r["jammed"])]
    return max(rows, key=lambda r: float(r["t_clog"]))


def cell_sizes(A: Archives, folder: str = "design", slopes=(30.0, 35.0, 40.0),
               slits=(4.0, 5.0, 6.0)) -> list[int]:
    """The number of runs of each (slope, S/r) cell of a design report."""
    return [len(design_runs(A, slope, sr, folder)) for slope in slopes for sr in slits]


@dataclass
class MixedCell:
    """A (slope, S/D) cell whose runs have both outcomes."""

    slope: float
    S_over_D: float
    clogged: int
    n: int


def mixed_cells(A: Archives, folder: str, slopes=(30.0, 35.0, 40.0)) -> list[MixedCell]:
    """The cells of a design report where some runs clog and some do not (its ``jammed``
    column is the report's reading of "clogged")."""
    out = []
    for slope in slopes:
        d = design_runs(A, slope, None, folder).frame
        for sd, g in d.groupby("S_over_D", sort=True):
            k = int(g["jammed"].map(is_true).sum())
            if 0 < k < len(g):
                out.append(MixedCell(slope, float(sd), k, len(g)))
    return out


def covariate_fit(A: Archives, folder: str, at=(30.0, 35.0, 40.0),
                  fit_slopes: tuple[float, float] | None = None) -> list[dict]:
    """The model with slope as a covariate (``metrics.clogging.logistic_fit``) refitted to the
    case rows of a design report over ``fit_slopes`` (lowest, highest; None: every slope of
    the report), evaluated at each slope of ``at``: one ``LogisticFit.summary`` row per slope.

    The design report's own covariate rows are fitted over the slopes it was asked for
    (``--covariate-slopes``); this gives the same model over another span of slopes, so the
    write-up can set the two side by side.
    """
    cases = A.folder(folder).design.where(level="case").frame.copy()
    cases["closed"] = cases["closed"].map(is_true)
    o = open_outcomes(cases)
    if fit_slopes is not None:
        lo, hi = sorted(map(float, fit_slopes))
        o = o[o["slope"].between(lo - 1e-9, hi + 1e-9)]
    rows = []
    for slope in at:
        fit = logistic_fit(o["S_over_D"], o["clogged"], o["slope"], at=float(slope))
        rows.append({"slope": float(slope), "n": fit.n, "status": fit.status,
                     **fit.summary()})
    return rows


def critical_set(row, tag: str = "50") -> str:
    """The 95 % profile-likelihood set of S_c/D at P = 0.<tag> of a fit row as ``design.csv``
    gives it (``Sc_over_D_<tag>_set``: one interval or a union of pieces, open where
    unbounded); ``[low, high]`` for a row written before the set column existed."""
    pieces = row.get(f"Sc_over_D_{tag}_set")
    if isinstance(pieces, str) and pieces:
        return pieces
    low, high = (float(row.get(f"Sc_over_D_{tag}_{end}", math.nan)) for end in ("low", "high"))
    if math.isnan(low) or math.isnan(high):
        return "-"
    return f"[{fmt(low)}, {fmt(high)}]"


def set_pieces(row, tag: str = "50") -> list[tuple[float, float]]:
    """The pieces (low, high) of a fit row's profile-likelihood set, read back from the text
    ``design.csv`` holds (``[3.63, 4.10] ∪ [5.20, inf)``, ``metrics.profile.ProfileSet.text``),
    so that a sentence can name the gap between two pieces."""
    text = critical_set(row, tag)
    pieces = []
    for part in text.split("∪"):
        part = part.strip()
        if part in ("∅", "-", ""):
            continue
        try:
            lo, hi = (float(v) for v in part.strip("[]()").split(","))
        except ValueError:
            raise SourceError(f"Sc_over_D_{tag}_set: cannot read the piece {part!r} "
                              f"of {text!r}") from None
        pieces.append((lo, hi))
    return pieces


def pending_cases(A: Archives, folder: str) -> list[str]:
    """The cases of an archive that ``docs/reproduction/pending.json`` lists as still to run
    with the current deck."""
    path = A.root / "pending.json"
    if not path.is_file():
        raise SourceError(f"{path}: no such file")
    try:
        listed = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise SourceError(f"{path}: not JSON ({exc.msg})") from None
    return sorted(listed.get(folder, {}))
