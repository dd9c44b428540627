"""The groups of a case HDF5 file that hold what was read, as it was read: a table per text
file (``/series``, ``/passed``), the ``/sources`` list the next write compares with, and the
root attributes' flat form of ``case.json`` (:func:`flatten_params`). Layout:
``docs/hdf5-layout.md``; the writer that calls them: :mod:`slitflow.io.h5.write`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from slitflow.folders import Derived
from slitflow.io.h5.sources import stat


def flatten_params(d: dict, prefix: str = "") -> dict[str, object]:
    """Flatten nested ``case.json`` into HDF5-attribute-friendly ``{"a.b.c": value}``.

    Numbers, strings and booleans stay as they are; lists of numbers become arrays; anything
    else (``None``, mixed or nested lists) is stored as its JSON text.
    """
    out: dict[str, object] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten_params(v, key + "."))
        elif isinstance(v, bool | int | float | str) and not isinstance(v, type(None)):
            out[key] = v
        elif (isinstance(v, list) and v
              and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)):
            out[key] = np.asarray(v, dtype=float)
        else:
            out[key] = json.dumps(v)
    return out


def write_table(h5: h5py.File, name: str, df: pd.DataFrame | None, source: Path | None,
                compression: str | None) -> None:
    """The group ``name``: one dataset per column of ``df`` (compressed above 1024 rows), and
    the size and time of its ``source`` file, which the next write compares with."""
    g = h5.create_group(name)
    if source is not None and source.exists():
        size, mtime = stat(source)
        g.attrs.update({"source": str(source), "source_size": size, "source_mtime_ns": mtime})
    if df is None:
        return
    g.attrs["columns"] = " ".join(map(str, df.columns))
    for c in df.columns:
        a = df[c].to_numpy()
        g.create_dataset(str(c), data=a, compression=compression if len(a) > 1024 else None)


def resolve_timestep(timestep: float | None, params: dict | None,
                     series: pd.DataFrame | None) -> tuple[float, str]:
    """The timestep [s] and where it came from: the caller's, ``case.json``'s, or the series'
    time over step when that ratio is one number; NaN and ``"none"`` otherwise."""
    if timestep is not None:
        return float(timestep), "argument"
    dt = Derived.of(params).timestep if params else None
    if isinstance(dt, int | float) and dt > 0:
        return float(dt), "case.json"
    if series is not None and {"step", "time"} <= set(series.columns):
        s = series[series["step"] > 0]
        if len(s):
            ratio = (s["time"] / s["step"]).to_numpy()
            med = float(np.median(ratio))
            if med > 0 and np.allclose(ratio, med, rtol=1e-3):
                return med, "series"
    return math.nan, "none"


def write_sources(h5: h5py.File, rows: list[tuple[str, int, int, str]]) -> None:
    """``/sources``: one row per dump file (what the next write compares with)."""
    sg = h5.create_group("sources")
    sd = h5py.string_dtype()
    sg.create_dataset("path", data=[r[0] for r in rows], dtype=sd)
    sg.create_dataset("size", data=np.array([r[1] for r in rows], dtype=np.int64))
    sg.create_dataset("mtime_ns", data=np.array([r[2] for r in rows], dtype=np.int64))
    sg.create_dataset("errors", data=[r[3] for r in rows], dtype=sd)
