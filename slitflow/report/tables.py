"""The tables of ``report.md``/``report.html``: every column in the unit and precision of the
paper, one format down a column.

Why: the report is read beside the paper (Marchelli, Leonardi & Pirulli), which gives forces
in kN, moments in kN m, times to 0.01 s and percentages to 0.1. A general format such as
``.4g`` writes ``1.039e+04`` beside ``9588`` in one column and forces in N to four digits, so
the digits of a column do not line up and do not compare at a glance. Here each displayed
column has a :class:`Quantity` (unit, scale from SI, fixed decimals) that says how all its
cells are written. ``metrics.csv`` and the other CSV files stay in SI at full precision: they
are the machine-readable tables, these are the ones a person reads.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

MISSING = "–"


@dataclass(frozen=True)
class Quantity:
    """How a column's cells are written: ``value * scale`` with ``decimals`` decimals, the
    header saying ``[unit]``. ``decimals=None`` writes the values as given: the fewest decimals
    that show every value of the column exactly (inputs such as slopes and S/r). ``kind`` is
    "number", "count" (integers), "bool" (yes/no) or "text" (as is)."""

    unit: str = ""
    scale: float = 1.0
    decimals: int | None = 2
    kind: str = "number"

    @property
    def numeric(self) -> bool:
        return self.kind in ("number", "count")


FORCE = Quantity("kN", 1e-3, 2)
MOMENT = Quantity("kN m", 1e-3, 2)
TIME = Quantity("s", 1.0, 2)
PERCENT = Quantity("", 1.0, 1)          # the column's name carries the "%"
RATIO = Quantity("", 1.0, 2)            # F/F0, H_arch/H_bar, Fr, alpha, kappa, S_c/D
PROBABILITY = Quantity("", 1.0, 2)
STATISTIC = Quantity("", 1.0, 1)        # deviance, AIC
LENGTH = Quantity("m", 1.0, 3)
AREA = Quantity("m²", 1.0, 3)
MASS = Quantity("kg", 1.0, 2)
ANGLE = Quantity("°", 1.0, None)
GIVEN = Quantity("", 1.0, None)
COUNT = Quantity(decimals=0, kind="count")
BOOL = Quantity(kind="bool")
TEXT = Quantity(kind="text")


@dataclass(frozen=True)
class Column:
    """A displayed column: the table's column ``key``, its ``name`` and its quantity."""

    key: str
    name: str
    quantity: Quantity = GIVEN

    @property
    def header(self) -> str:
        unit = self.quantity.unit
        return f"{self.name} [{unit}]" if unit else self.name


def _columns(*cols: Column) -> dict[str, Column]:
    return {c.key: c for c in cols}


#: Every column the report's tables show, by the column name of the frame it comes from.
COLUMNS = _columns(
    Column("case", "case", TEXT), Column("baseline_case", "baseline", TEXT),
    Column("opening", "opening", COUNT), Column("model", "model", TEXT),
    Column("status", "status", TEXT),
    Column("slope", "θ", ANGLE), Column("slit_over_r", "S/r", GIVEN),
    Column("S_over_D50", "S/D50", RATIO), Column("S_over_Dmax", "S/D_max", RATIO),
    Column("open_width", "open width", LENGTH), Column("open_area_ratio", "open area ratio",
                                                       RATIO),
    Column("width", "width", LENGTH), Column("area", "area", AREA),
    Column("open_over_r", "open/r", GIVEN), Column("slit_count", "slits", COUNT),
    Column("slit_spacing", "spacing", LENGTH), Column("closed", "closed", BOOL),
    Column("t0", "t0", TIME), Column("t_lag", "t_lag", TIME), Column("t_clog", "t_clog", TIME),
    Column("arch_height_over_Hbar", "H_arch/H_bar", RATIO),
    Column("arch_height_over_Hbar_baseline", "H_arch/H_bar base", RATIO),
    Column("arch_height_over_Hbar_mean", "H_arch/H_bar mean", RATIO),
    Column("arch_height_over_H", "H_arch/H_opening", RATIO),
    Column("pct_not_retained", "%nr", PERCENT),
    Column("pct_not_retained_baseline", "%nr base", PERCENT),
    Column("pct_not_retained_mean", "%nr mean", PERCENT),
    Column("pct_not_retained_std", "%nr std", PERCENT),
    Column("pct_passed", "% of released", PERCENT),
    Column("F_max_N", "F_max^N", FORCE), Column("F_max_N_ma", "F_max^N MA", FORCE),
    Column("F_max_N_mean", "F_max^N mean", FORCE), Column("F_max_N_std", "F_max^N std", FORCE),
    Column("M_max_over", "M_max^over", MOMENT),
    Column("F_over_F0", "F/F0", RATIO), Column("F_over_F0_baseline", "F/F0 base", RATIO),
    Column("F_over_F0_mean", "F/F0 mean", RATIO), Column("F_over_Fst", "F/Fst", RATIO),
    Column("F_max_ratio", "F_max / F_max base", RATIO),
    Column("froude", "Fr", RATIO),
    Column("jammed", "jammed", BOOL), Column("jammed_baseline", "jammed base", BOOL),
    Column("n", "n", COUNT), Column("n_jammed", "jammed", COUNT),
    Column("clog_probability", "P(clog)", PROBABILITY),
    Column("clog_ci_low", "CI low", PROBABILITY), Column("clog_ci_high", "CI high", PROBABILITY),
    Column("y_low", "y low", LENGTH), Column("y_high", "y high", LENGTH),
    Column("z_low", "z low", LENGTH), Column("z_high", "z high", LENGTH),
    Column("passed_mass", "passed", MASS),
    Column("size_class", "class", COUNT), Column("diameter", "D_k", LENGTH),
    Column("released_mass", "released", MASS),
    Column("deposit_count", "retained grains", COUNT),
    Column("deposit_mean_height", "mean height", LENGTH),
    Column("deposit_max_height", "top height", LENGTH),
)


def column(spec) -> Column:
    """A :class:`Column` from a registered key, a ``(key, name)`` pair (the registered column
    under that name, its unit from the registry in place of any ``[unit]`` the name ends with;
    an unregistered key is written as given) or a :class:`Column`."""
    if isinstance(spec, Column):
        return spec
    if isinstance(spec, str):
        return COLUMNS.get(spec, Column(spec, spec))
    key, name = spec
    known = COLUMNS.get(key)
    if known is None:
        return Column(key, name)
    return Column(key, re.sub(r"\s*\[[^\]]*\]$", "", name), known.quantity)


def _missing(v) -> bool:
    if v is None or v is pd.NA or v is pd.NaT:
        return True
    return isinstance(v, float | np.floating) and math.isnan(v)


def _number(v) -> float | None:
    if isinstance(v, bool | np.bool_) or not isinstance(v, int | float | np.integer |
                                                         np.floating):
        return None
    return float(v)


def given_decimals(values: Iterable[float], most: int = 6) -> int:
    """The fewest decimals (up to ``most``) that write every finite value exactly; values that
    need more get three significant digits of the smallest of them."""
    vals = [abs(v) for v in values if math.isfinite(v)]
    for d in range(min(3, most) + 1):
        if all(abs(round(v, d) - v) <= 1e-9 * max(1.0, v) for v in vals):
            return d
    small = min((v for v in vals if v > 0), default=1.0)
    return max(0, min(most, 2 - math.floor(math.log10(small))))


def _number_text(x: float, decimals: int) -> str:
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    s = f"{x:.{decimals}f}"
    return s[1:] if s.startswith("-") and not s.strip("-0.") else s   # no "-0.00"


def format_value(v, q: Quantity, decimals: int | None = None) -> str:
    """One cell of a column of quantity ``q`` (``decimals`` overrides ``q.decimals``)."""
    if _missing(v):
        return MISSING
    if q.kind == "text":
        return str(v)
    if q.kind == "bool":
        if isinstance(v, str):
            return {"true": "yes", "false": "no"}.get(v.lower(), v)
        return "yes" if bool(v) else "no"
    x = _number(v)
    if x is None:
        return str(v)
    if q.kind == "count":
        return _number_text(x, 0) if math.isinf(x) else str(int(round(x)))
    x *= q.scale
    d = decimals if decimals is not None else q.decimals
    return _number_text(x, given_decimals([x]) if d is None else d)


def format_column(values: Iterable, q: Quantity) -> list[str]:
    """Every cell of one column, written with one number of decimals."""
    values = list(values)
    d = q.decimals
    if q.kind == "number" and d is None:
        d = given_decimals([x * q.scale for x in map(_number, values)
                            if x is not None and not _missing(x)])
    return [format_value(v, q, d) for v in values]


def markdown(headers: Sequence[str], numeric: Sequence[bool], rows: Iterable[Sequence[str]]
             ) -> list[str]:
    """A Markdown table of written cells; numeric columns are right-aligned (``---:``)."""
    out = ["| " + " | ".join(headers) + " |",
           "|" + "|".join("---:" if n else "---" for n in numeric) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def markdown_table(df: pd.DataFrame, specs: Sequence) -> list[str]:
    """The rows of ``df`` as a Markdown table of the columns ``specs`` (see :func:`column`);
    a column ``df`` does not have is all missing."""
    cols = [column(s) for s in specs]
    cells = [format_column(df[c.key] if c.key in df else [None] * len(df), c.quantity)
             for c in cols]
    return markdown([c.header for c in cols], [c.quantity.numeric for c in cols],
                    zip(*cells, strict=True) if cols else [])
