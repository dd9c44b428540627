"""Values of findings 4-9 and of the graded study that no CSV table holds, from the case files.

``metrics.csv`` keeps one number per case; the write-up also quotes how a run got there: the
share of the mass passed at a given time, the time at which an arch stood complete, the peak
of the front's impact against the later peak, and the wall time a case took. Each function here
computes one of them from the archived case files (``docs/archive.md``: the series, the
per-frame arch table, the attempts in ``status_json``), decoded as
the archive reader decodes them (the stored datasets are delta- and quantum-coded, so the raw
HDF5 values are not the physical ones). Functions over several cases
take the rows of a :class:`~slitflow.writeup.sources.Table` and return a
:class:`~slitflow.writeup.sources.Column`, so a template prints them with ``span`` or
``listing`` like any column. :func:`reflow` re-wraps the rendered Markdown, whose lines the
expressions leave ragged.
"""

from __future__ import annotations

import json
import math
import re
import textwrap

import numpy as np
from scipy import stats

from slitflow.metrics.config import DEFAULT
from slitflow.metrics.core import arch_from_history, halted_intervals
from slitflow.writeup.filters import fmt
from slitflow.writeup.sources import Column, Folder, Table
from slitflow.writeup.tables import case_series
from slitflow.writeup.tables.design_cells import interval_text

__all__ = ["and_list", "arch_times", "case_json", "front_peak_ratio",
           "half_spread_pct", "interval_text", "mean_rate", "passed_after", "passed_at",
           "passed_kg", "reflow", "sim_seconds", "spearman", "wall_minutes"]


def _data(folder: Folder, case: str, group: str, *names: str) -> list[np.ndarray]:
    """Datasets ``group/name`` of the case file ``<folder>/cases/<case>.h5``, decoded and read
    once per render by :mod:`slitflow.writeup.tables.case_series`. Only the columns asked for
    are read: a whole case file takes ten times as long."""
    return [case_series.column(folder, case, group, n) for n in names]


def _series(folder: Folder, case: str, *names: str) -> list[np.ndarray]:
    return [v.astype(float) for v in _data(folder, case, "series", *names)]


def _cases(rows: Table) -> list[str]:
    return [str(c) for c in rows.col("case")]


def _column(values, name: str, folder: Folder) -> Column:
    return Column(np.asarray(values, float), name, f"{folder.label}/cases/*.h5")


# ------------------------------------------------------------------------ passed mass


def passed_kg(folder: Folder, case: str, t: float) -> float:
    """Mass passed through the barrier by time ``t`` [kg]: the series' ``passed_mass``
    (``fix massflow/mesh``) interpolated at ``t``; after a run's end its last value, since a
    run ends when nothing moves any more or at its end time."""
    time, passed = _series(folder, case, "time", "passed_mass")
    return float(np.interp(t, time, passed))


def _released(folder: Folder, case: str) -> float:
    return float(folder.metrics[case]["released_mass"])


def passed_at(folder: Folder, rows: Table | str, t: float) -> Column | float:
    """Percent of the released mass passed by time ``t``, per case of ``rows`` (a Column), or
    of one case (a float) when ``rows`` is a case id."""
    if isinstance(rows, str):
        return 100.0 * passed_kg(folder, rows, t) / _released(folder, rows)
    return _column([100.0 * passed_kg(folder, c, t) / _released(folder, c)
                    for c in _cases(rows)], f"passed % at {t:g} s", folder)


def passed_after(folder: Folder, case: str, t: float) -> float:
    """Percent of the released mass that passed after time ``t`` (to the end of the run)."""
    (passed,) = _series(folder, case, "passed_mass")
    return 100.0 * (passed[-1] - passed_kg(folder, case, t)) / _released(folder, case)


def mean_rate(folder: Folder, case: str, t: float) -> float:
    """Mean discharge [kg/s] from the first arrival ``t0`` to time ``t``."""
    t0 = float(folder.metrics[case]["t0"])
    return passed_kg(folder, case, t) / (t - t0)


# ------------------------------------------------------------------------ the arch


def arch_times(folder: Folder, rows: Table, which: str = "complete") -> Column:
    """Per case: when the arch stood, relative to the first arrival t0 [s].

    The arch is the stack of slit intervals halted at the end, contiguous from the bed
    (``metrics.core.arch_from_history`` on the archived per-frame counts and kinetic energies,
    the definition of ``arch_height_over_Hbar``). ``which="complete"`` is the last of its
    intervals' t_stop (the time from which the whole arch stays halted to the end),
    ``"first"`` the first. NaN for a case without an arch. Resolution: the dump interval.
    """
    if which not in ("complete", "first"):
        raise ValueError(f"arch_times: which must be 'complete' or 'first', not {which!r}")
    out = []
    for c in _cases(rows):
        time, count, ke = _data(folder, c, "frames", "time", "count", "ke")
        t0 = float(folder.metrics[c]["t0"])
        arch = arch_from_history(time, halted_intervals(count, ke, DEFAULT), t0, DEFAULT)
        k = round(arch.arch_height_over_Hbar * DEFAULT.n_intervals)
        t = arch.t_stop_minus_t0[:k]
        out.append(math.nan if k == 0 else float(t.max() if which == "complete" else t.min()))
    return _column(out, f"arch {which} [s after t0]", folder)


# ------------------------------------------------------------------------ the peak load


def front_peak_ratio(folder: Folder, rows: Table, window: float = 0.5) -> Column:
    """Per case: the largest barrier load fx within ``window`` seconds of the first arrival
    (the front's impact) over the largest one after it (the deposit building up).

    Near 1 the two maxima are alike, and which of them is F_max (so t_lag) turns on small
    differences: the paper's "great oscillations ... without a specific peak value" at 20 deg.
    """
    out = []
    for c in _cases(rows):
        time, fx = _series(folder, c, "time", "fx")
        t = time - float(folder.metrics[c]["t0"])
        early, late = fx[(t >= 0) & (t < window)], fx[t >= window]
        out.append(float(early.max() / late.max()) if early.size and late.size else math.nan)
    return _column(out, f"front peak ({window:g} s) / later peak", folder)


def half_spread_pct(col: Column) -> float:
    """Half the range of a column over its midpoint, in percent: the ``±x %`` of a spread."""
    return 100.0 * (col.max - col.min) / (col.max + col.min)


# ------------------------------------------------------------------------ statistics


def spearman(a: Column, b: Column) -> float:
    """Spearman rank correlation of two columns over the rows where both are finite
    (scipy.stats.spearmanr): a monotone relation without assuming its form."""
    x, y = np.asarray(a.values, float), np.asarray(b.values, float)
    ok = np.isfinite(x) & np.isfinite(y)
    return float(stats.spearmanr(x[ok], y[ok]).statistic)


# ------------------------------------------------------------------------ the runs


def case_json(folder: Folder, case: str) -> dict:
    """The case's ``case.json`` as archived (inputs and derived values: timestep, grading)."""
    return case_series.case_json(folder, case)


def wall_minutes(folder: Folder, case: str) -> float:
    """Wall time of a case [min]: the sum over the attempts its archived status lists."""
    status = json.loads(folder.attr(case, "status_json") or "{}")
    attempts = status.get("attempts") or [status]
    return sum(float(a.get("wall_time_s") or 0.0) for a in attempts) / 60.0


def sim_seconds(folder: Folder, case: str) -> float:
    """Simulated time of a case [s] (its end time, from ``metrics.csv``)."""
    return float(folder.metrics[case]["t_end"])


def and_list(values, spec: str = ".0f") -> str:
    """``a, b and c``: every value of a column (or list) formatted with ``spec``, as prose
    lists them."""
    items = [fmt(v, spec) for v in values]
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


# ------------------------------------------------------------------------ the text

#: a line that Markdown would read as the start of a block: a list item, heading, quote, table
_BLOCK_START = re.compile(r"^((\d+[.)]|[*+-]|#+|>|\||=+)(\s|$)|<[A-Za-z/!])")
_HTML = re.compile(r"^<[A-Za-z/!]")
_ITEM = re.compile(r"^([*+-]|\d+[.)]) ")


def _verbatim(block: list[str]) -> bool:
    return any(s.lstrip().startswith(("|", "```", "#", "![")) or _HTML.match(s.lstrip())
               for s in block)


def _fill(text: str, width: int, indent: str) -> str:
    """``text`` wrapped to ``width`` without breaking at hyphens (ranges such as ``0.8-1.0``
    stay whole) and so that no continuation line starts like a Markdown block."""
    for w in range(width, max(width - 20, 8), -1):
        lines = textwrap.wrap(text, w, subsequent_indent=indent, break_long_words=False,
                              break_on_hyphens=False)
        if not any(_BLOCK_START.match(s.strip()) for s in lines[1:]):
            return "\n".join(lines)
    raise ValueError(f"reflow: cannot wrap without a line that starts a Markdown block: "
                     f"{text[:60]!r}")


def reflow(text: str, width: int = 96) -> str:
    """Markdown paragraphs and list items re-wrapped to ``width``.

    A template's expressions print numbers much shorter than themselves, so the rendered lines
    come out ragged; this joins the lines of each paragraph and list item and wraps them again
    (list items with a two-space hanging indent). Headings, tables, code and pictures stay as
    they are; blank lines stay where they are.
    """
    out, block = [], []

    def flush():
        if not block:
            return
        if _verbatim(block):
            out.extend(block)
        else:
            items: list[list[str]] = []
            for s in block:
                if _ITEM.match(s) or not items:
                    items.append([s.strip()])
                else:
                    items[-1].append(s.strip())
            for words in items:
                first = words[0]
                marker = _ITEM.match(first)
                indent = " " * len(marker.group(0)) if marker else ""
                out.append(_fill(" ".join(words), width, indent))
        block.clear()

    for line in text.split("\n"):
        if line.strip():
            block.append(line.rstrip())
        else:
            flush()
            out.append("")
    flush()
    return "\n".join(out)
