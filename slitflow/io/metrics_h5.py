"""The study's ``metrics.h5``: the metric tables and each case's arrays, in one HDF5 file.

Layout (``docs/metrics.md``): ``/metrics/<column>`` and ``/replicates/<column>`` (one dataset per
column of ``metrics.csv`` and ``replicates.csv``: numbers as float64, anything else as UTF-8
strings), ``/cases/<id>/arch/*`` and ``/cases/<id>/series/*`` (the arrays behind the metrics of
each case that was computed), and the attribute ``config`` (JSON of the metric settings).

Written with :func:`slitflow.atomic.atomic_write`, so a reader sees the old file or the new one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import pandas as pd

from slitflow.atomic import atomic_write

if TYPE_CHECKING:
    from slitflow.metrics.case import CaseResult
    from slitflow.metrics.config import MetricsConfig

__all__ = ["FORMAT", "VERSION", "SERIES", "write_metrics_h5"]

FORMAT = "slitflow-metrics"
VERSION = 1
#: Columns of a case's series stored under ``/cases/<id>/series`` (those it has).
SERIES = ("time", "fx", "fx_ma", "mx", "my", "passed_mass", "pct_not_retained", "ke", "fx_avg",
          "my_avg")


def _table(g: h5py.Group, frame: pd.DataFrame) -> None:
    """One dataset per column: numbers (NaN for the missing) as float64, else UTF-8 strings."""
    for col in frame.columns:
        v = frame[col]
        num = pd.api.types.is_numeric_dtype(v) and not pd.api.types.is_bool_dtype(v)
        if not num:
            num = pd.to_numeric(v, errors="coerce").notna().sum() == v.notna().sum() \
                and v.map(lambda x: not isinstance(x, str | bool)).all()
        if num:
            g.create_dataset(col, data=pd.to_numeric(v, errors="coerce").to_numpy(float))
        else:
            # UTF-8 strings: a flag may quote a damaged file's bytes
            g.create_dataset(col, data=[str(x) for x in v], dtype=h5py.string_dtype())


def _case(g: h5py.Group, res: CaseResult) -> None:
    if res.arch is not None:
        a = g.create_group("arch")
        a.create_dataset("centre_over_Hbar", data=res.arch.centre_over_H)
        a.create_dataset("t_stop", data=res.arch.t_stop)
        a.create_dataset("t_stop_minus_t0", data=res.arch.t_stop_minus_t0)
        a.create_dataset("halted_end", data=res.arch.halted_end)
        a.create_dataset("frame_time", data=res.arch.times)
        a.create_dataset("halted", data=res.arch.halted_history)
    s = g.create_group("series")
    for col in SERIES:
        if col in res.series:
            s.create_dataset(col, data=res.series[col].to_numpy(float))


def write_metrics_h5(path: str | Path, metrics: pd.DataFrame, replicates: pd.DataFrame,
                     results: dict[str, CaseResult], cfg: MetricsConfig) -> None:
    """Write ``metrics.h5`` at ``path``: the two tables, and the arrays of every computed case
    (``results`` entries that are not ``ok`` are left out)."""
    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["format"] = FORMAT
            h5.attrs["version"] = VERSION
            h5.attrs["config"] = json.dumps(cfg.to_dict())
            _table(h5.create_group("metrics"), metrics)
            _table(h5.create_group("replicates"), replicates)
            cases = h5.create_group("cases")
            for cid, res in results.items():
                if res.ok:
                    _case(cases.create_group(cid), res)

    atomic_write(path, write)
