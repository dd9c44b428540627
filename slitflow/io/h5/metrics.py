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
import numpy as np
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


#: Long arrays (a 100 s series is 20000 rows) are stored gzip-compressed with the shuffle
#: filter: a report of a 50-case study stays a few MB, and any HDF5 reader decompresses it.
_COMPRESS = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


def _array(g: h5py.Group, name: str, data) -> None:
    data = np.asarray(data)
    g.create_dataset(name, data=data, **(_COMPRESS if data.size > 256 else {}))


def _case(g: h5py.Group, res: CaseResult) -> None:
    if res.arch is not None:
        a = g.create_group("arch")
        _array(a, "centre_over_Hbar", res.arch.centre_over_H)
        _array(a, "t_stop", res.arch.t_stop)
        _array(a, "t_stop_minus_t0", res.arch.t_stop_minus_t0)
        _array(a, "halted_end", res.arch.halted_end)
        _array(a, "frame_time", res.arch.times)
        _array(a, "halted", res.arch.halted_history)
    s = g.create_group("series")
    for col in SERIES:
        if col in res.series:
            _array(s, col, res.series[col].to_numpy(float))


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
