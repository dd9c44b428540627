"""How a write-up prints a number: the Jinja filters and globals of its templates.

The filters take the value in SI as the table holds it and print it in the write-up's unit
(``kN`` divides by 1000), so a template never converts by hand. A range prints as ``lo-hi``
and collapses to one number when both ends print the same; a missing value (NaN) prints as
``-``, as in the report's tables.
"""

from __future__ import annotations

import math

from scipy.stats import fisher_exact

from slitflow.metrics.core import wilson_interval
from slitflow.writeup.sources import Column


def _num(v) -> float:
    if isinstance(v, Column):
        raise TypeError(f"a column ({v.name} of {v.source}) where one number was expected; "
                        "use .min, .max, .mean or the span filter")
    return float(v)


def fmt(v, spec: str = ".2f") -> str:
    """``v`` formatted with ``spec``; booleans as true/false, NaN as ``-``."""
    if isinstance(v, bool) or str(v) in ("True", "False"):
        return str(v).lower()
    x = _num(v)
    if math.isnan(x):
        return "-"
    out = format(x, spec)
    return out[1:] if out.startswith("-") and float(out) == 0 else out


def kn(v, spec: str = ".1f") -> str:
    """A force in N printed in kN (or a moment in N m in kN m)."""
    return fmt(_num(v) / 1e3, spec)


def span(col, spec: str = ".2f", scale: float = 1.0, sep: str = "-") -> str:
    """``min-max`` of a column (NaN left out), one number when both ends print alike."""
    lo = fmt(col.min * scale, spec)
    hi = fmt(col.max * scale, spec)
    return lo if lo == hi else f"{lo}{sep}{hi}"


def kn_span(col, spec: str = ".1f") -> str:
    return span(col, spec, scale=1e-3)


def pm(col, spec: str = ".1f") -> str:
    """``mean ± sd`` (sample standard deviation) of a column."""
    return f"{fmt(col.mean, spec)} ± {fmt(col.std, spec)}"


def listing(col, spec: str = ".2f", sep: str = ", ") -> str:
    """Every value of a column, in the table's order."""
    return sep.join(fmt(v, spec) for v in col)


def wilson(k: int, n: int) -> str:
    """``k/n [low, high]``: the 95 % Wilson interval (``metrics.core.wilson_interval``)."""
    _, lo, hi = wilson_interval(int(k), int(n))
    return f"{int(k)}/{int(n)} [{fmt(lo)}, {fmt(hi)}]"


def fisher_p(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided Fisher exact p of k1/n1 against k2/n2 (scipy.stats.fisher_exact)."""
    return float(fisher_exact([[k1, n1 - k1], [k2, n2 - k2]])[1])


FILTERS = {"f": fmt, "kN": kn, "span": span, "kN_span": kn_span, "pm": pm,
           "listing": listing}
GLOBALS = {"wilson": wilson, "fisher_p": fisher_p}
