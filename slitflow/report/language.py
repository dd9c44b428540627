"""The words a study's report uses: the outlet measure and the series of its figures.

A report speaks its study's language. A study of slits speaks of S/r (the paper's measure); a
study of a grain-size distribution gives its widths as S/D50 (and S/D_max), so its tables and
figures do too, not S/r with r = D50/2; a barrier given by its openings is described by the
openings (their count, summed width and open area ratio), not by its narrowest one. And a study
that sweeps fields (``[sweep.fields]``) draws one line per value of every swept field, the
legend naming the field and the value, so that two frictions at one slope are two lines, not
one line zig-zagging between them.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd

from slitflow.metrics.study import axis_columns
from slitflow.study.axes import format_value


@dataclass(frozen=True)
class Outlet:
    """How a study measures its outlets: the metrics column of a figure's x axis (``key``),
    its axis label, the text of one value, and the table columns that describe the outlet."""

    key: str
    label: str
    short: str
    columns: tuple  # table columns: keys or (key, header) pairs (slitflow.report.tables)

    def text(self, value) -> str:
        """``S/r = 4``, ``S/D50 = 3``, ``open area 0.19``."""
        v = float(value)
        return f"{self.short} = {v:.3g}" if not math.isnan(v) else f"{self.short} = –"


SLITS = Outlet("slit_over_r", "S/r [-]", "S/r", ("slit_over_r",))
GRADED = Outlet("S_over_D50", "S/D50 [-]", "S/D50", ("S_over_D50", "S_over_Dmax"))
OPENINGS = Outlet("open_area_ratio", "open area ratio A_open / A_barrier [-]", "open area",
                  (("slit_count", "openings"), "open_width", "open_area_ratio"))


def has_openings(df: pd.DataFrame) -> bool:
    """True for the metrics of a barrier given by its openings (per-opening columns)."""
    return any(str(c).startswith("passed_mass_o") for c in df.columns)


def is_graded(df: pd.DataFrame) -> bool:
    """True for the metrics of a grain-size distribution: S/D_max differs from S/D50."""
    if not {"S_over_D50", "S_over_Dmax"} <= set(df.columns):
        return False
    a = pd.to_numeric(df["S_over_D50"], errors="coerce").to_numpy(float)
    b = pd.to_numeric(df["S_over_Dmax"], errors="coerce").to_numpy(float)
    ok = np.isfinite(a) & np.isfinite(b) & (a > 0)
    return bool(ok.any() and not np.allclose(a[ok], b[ok], rtol=1e-9))


def outlet_of(df: pd.DataFrame) -> Outlet:
    """The outlet measure of a study's metrics table."""
    if has_openings(df):
        return OPENINGS
    return GRADED if is_graded(df) else SLITS


def value_text(field: str, value) -> str:
    """``contact.friction = 0.4``: a swept field and its value as the legend says them."""
    if isinstance(value, float) and math.isnan(value):
        return f"{field} = –"
    if isinstance(value, bool | np.bool_):
        return f"{field} = {str(bool(value)).lower()}"
    if isinstance(value, int | float | np.integer | np.floating):
        return f"{field} = {format_value(float(value))}"
    return f"{field} = {value}"


def series_label(slope, axes: dict) -> str:
    """``θ = 35°, contact.friction = 0.4``."""
    return ", ".join([f"θ = {float(slope):g}°"] + [value_text(f, v) for f, v in axes.items()])


def series(df: pd.DataFrame, order_by: str) -> Iterator[tuple[str, pd.DataFrame]]:
    """The lines of a study figure: one per slope and value of every swept field, each with
    its legend label and its rows sorted by ``order_by``."""
    axes = axis_columns(df)
    if df.empty:
        return
    for key, g in df.groupby(["slope", *axes], sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        yield series_label(key[0], dict(zip(axes, key[1:], strict=True))), \
            g.sort_values(order_by)


def outlet_series(df: pd.DataFrame, outlet: Outlet) -> Iterator[tuple[str, pd.DataFrame]]:
    """The lines of a figure against the slope: one per outlet and value of every swept
    field, sorted by slope."""
    axes = axis_columns(df)
    if df.empty:
        return
    for key, g in df.groupby([outlet.key, *axes], sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        parts = [outlet.text(key[0])] + [value_text(f, v)
                                         for f, v in zip(axes, key[1:], strict=True)]
        yield ", ".join(parts), g.sort_values("slope")


def barrier_words(openings: list[dict], open_area_ratio: float) -> str:
    """The barrier by its openings: ``2 openings (width x height: 0.35 m x 0.8 m, 0.2 m x
    0.3 m), summed width 0.55 m, open area ratio 0.36``."""
    n = len(openings)
    sizes = ", ".join(f"{o['y_high'] - o['y_low']:.3g} m x {o['z_high'] - o['z_low']:.3g} m"
                      for o in openings)
    summed = sum(o["y_high"] - o["y_low"] for o in openings)
    ratio = ("" if math.isnan(open_area_ratio) else
             f", open area ratio {open_area_ratio:.3g} (open area over the barrier's)")
    return (f"{n} opening{'s' if n != 1 else ''} (width x height: {sizes}), summed width "
            f"{summed:.3g} m{ratio}")
