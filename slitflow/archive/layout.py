"""Layout of an archive (docs/archive.md) and the encoding of one case as HDF5.

::

    DIR/archive.json        index: format, version, table settings, one entry per case
    DIR/study.json          the study's case list (merged over every archived run folder)
    DIR/study.toml          the resolved study file, when the run folder had one
    DIR/metrics.csv         the metrics of every archived case, rewritten by each update
    DIR/cases/<id>.h5       one case: attributes + /series /passed /frames /final /inputs
                            (+ /load with output.barrier_pressure: slitflow.archive.load)

Why the precision rule: a 100 s series every 5 ms of a full-scale case is ~20000 rows x ~22
columns; stored as float64 its noisy force columns barely compress (deflate cannot predict
random mantissa bits): 2.3 MB for a synthetic full-scale case (tests/test_metrics_tables.py).
A float column that must stay exact is always stored as float64: the series' time and passed
mass, integer-valued columns and columns with few distinct values (step functions, a constant
radius), and the whole per-frame table (what the arch metric and the mass balance read). Every
other float column is stored per ``precision``: ``"double"`` float64; ``"single"`` float32
(relative error <= 6e-8); ``"compact"`` (default) integer multiples of a power-of-two quantum
of at most 2**-20 of the column's largest magnitude (absolute error <= 4.8e-7 of it, far below
the scatter between DEM replicates): a force that hovers around zero then costs a few bits a
row instead of a float's worth of noise. A 91 s Table-1 case that drained 78 % of its mass
through the slit takes 0.8 MB this way against 1.15 MB as float32 with 20 mantissa bits.
Each dataset is stored as it is or as differences of its bit patterns, whichever deflates better
(attribute ``coding``), which makes a time axis or a force at rest almost free.
"""

from __future__ import annotations

import json
import zlib
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from slitflow.archive.inputs import put_decks
from slitflow.archive.load import get_load, put_load
from slitflow.archive.validate import checked_attrs
from slitflow.folders import STUDY_FILES, FolderError, parse_json_object
from slitflow.metrics.tables import (
    CaseReadError,
    CaseTables,
    FinalFrame,
    FrameTable,
    check_case_json,
)

FORMAT = "slitflow-archive"
CASE_FORMAT = "slitflow-archive-case"
VERSION = 1
INDEX = STUDY_FILES["archive_index"]
CASES = "cases"
#: Series columns always stored as float64 (the time axis and the mass balance).
EXACT = frozenset({"time", "passed_mass"})
PRECISIONS = ("compact", "single", "double")
#: ``precision="compact"``: a column is stored as integer multiples of a power-of-two quantum
#: at most 2**-COMPACT_BITS of its largest magnitude (absolute error <= half of that).
COMPACT_BITS = 20
#: The integer that stands for NaN in a quantized column.
NAN_CODE = np.iinfo(np.int32).min


def is_archive(root: str | Path) -> bool:
    return (Path(root) / INDEX).is_file()


def case_file(root: str | Path, case_id: str) -> Path:
    return Path(root) / CASES / f"{case_id}.h5"


def _keep_exact(name: str, v: np.ndarray, table: str = "") -> bool:
    if table == "series" and name in EXACT:
        return True
    f = v[np.isfinite(v)]
    return f.size == 0 or bool(np.all(f == np.round(f))) or np.unique(f).size <= 64


def _quantize(a: np.ndarray) -> tuple[np.ndarray, float] | None:
    """``a`` as int32 multiples of a power-of-two quantum no larger than 2**-COMPACT_BITS of
    its largest magnitude, or None for a column without finite non-zero values. Multiples of a
    power of two times small integers are exact in float64, so decoding is reproducible."""
    ok = np.isfinite(a)
    scale = float(np.max(np.abs(a[ok]))) if ok.any() else 0.0
    if scale == 0.0:
        return None
    quantum = 2.0 ** (int(np.floor(np.log2(scale))) - COMPACT_BITS)
    q = np.full(a.shape, NAN_CODE, dtype=np.int32)
    q[ok] = np.round(a[ok] / quantum).astype(np.int32)
    return q, quantum


def _shuffled_size(a: np.ndarray) -> int:
    """Size of ``a`` after byte shuffle + deflate (what HDF5 will store), for choosing a coding."""
    return len(zlib.compress(a.view(np.uint8).reshape(-1, a.itemsize).T.tobytes(), 6))


def _delta(a: np.ndarray) -> np.ndarray:
    """Differences of the bit patterns (unsigned, wrapping): exact, and small for a slowly
    varying series (a ramp of times, a force at rest), which deflate then packs tightly."""
    u = a.view(np.dtype(f"u{a.itemsize}"))
    return np.diff(u, prepend=u.dtype.type(0))


def _undelta(d: np.ndarray, dtype) -> np.ndarray:
    return np.cumsum(d, dtype=d.dtype).view(dtype)


def _put(g: h5py.Group, name: str, data, precision: str, exact: bool = False,
         table: str = "") -> None:
    """One compressed dataset (gzip + shuffle); floats per the precision rule, stored as they
    are or as bit-pattern differences (attribute ``coding = "delta"``), whichever is smaller."""
    a = np.asarray(data)
    quantum = None
    if a.dtype.kind == "f" and precision != "double" and not exact \
            and not _keep_exact(name, a.astype(float), table):
        packed = _quantize(a.astype(float)) if precision == "compact" else None
        if packed is not None:
            a, quantum = packed
        else:
            a = a.astype(np.float32)
    elif a.dtype.kind == "f":
        a = a.astype(np.float64)
    elif a.dtype.kind == "b":
        a = a.astype(np.uint8)
    if a.size == 0:
        g.create_dataset(name, data=a)
        return
    a = np.ascontiguousarray(a)
    coding = None
    if a.dtype.kind in "fi" and a.ndim == 1 and a.size > 1:
        d = _delta(a)
        if _shuffled_size(d) < _shuffled_size(a):
            a, coding = d, str(a.dtype)
    ds = g.create_dataset(name, data=a, compression="gzip", compression_opts=9, shuffle=True)
    if coding:
        ds.attrs["coding"] = "delta"
        ds.attrs["dtype"] = coding
    if quantum is not None:
        ds.attrs["quantum"] = quantum


#: Largest decoded size of one archived column [bytes]. A case file comes from someone else and
#: an HDF5 dataset declares its shape in its header: a few kB of compressed zeros (or chunks
#: never written) can claim gigabytes. 256 MiB is some 30 million float64 values, two orders
#: above the longest column a case of 10^5 grains writes.
MAX_COLUMN_BYTES = 256 * 1024 * 1024


def _get(ds: h5py.Dataset) -> np.ndarray:
    """A dataset's values, undoing the delta coding of :func:`_put`; ValueError for a dataset
    whose decoded size exceeds :data:`MAX_COLUMN_BYTES` (it is not read)."""
    decoded = ds.size * max(ds.dtype.itemsize, 8 if "quantum" in ds.attrs else 0)
    if decoded > MAX_COLUMN_BYTES:
        raise ValueError(f"column {ds.name} declares {ds.shape} values "
                         f"({decoded / 2**20:.0f} MiB decoded; at most "
                         f"{MAX_COLUMN_BYTES // 2**20} MiB)")
    v = ds[()]
    if ds.attrs.get("coding") == "delta":
        v = _undelta(v, np.dtype(ds.attrs["dtype"]))
    if "quantum" in ds.attrs:
        q = v
        v = q.astype(np.float64) * float(ds.attrs["quantum"])
        v[q == NAN_CODE] = np.nan
    return v


def decode_column(ds: h5py.Dataset) -> np.ndarray:
    """The physical values of one stored column of a case file (delta and quantum coding
    undone): what a reader outside this module uses instead of ``ds[()]``."""
    return _get(ds)


def _put_table(h5: h5py.File, name: str, df: pd.DataFrame | None, precision: str) -> None:
    if df is None:
        return
    g = h5.create_group(name)
    g.attrs["columns"] = json.dumps(list(df.columns))
    g.attrs["errors"] = json.dumps(df.attrs.get("errors", []))
    for col in df.columns:
        _put(g, col, df[col].to_numpy(), precision, table=name)


def write_case_file(path: Path, t: CaseTables, *, precision: str, fingerprint: dict,
                    input_hash: str | None, extra: dict | None = None,
                    decks: dict[str, bytes] | None = None) -> None:
    """Write one case to ``path`` (the caller writes to a temp name and renames), with the
    deck texts ``decks`` under ``/inputs`` (:mod:`slitflow.archive.inputs`)."""
    # libver "latest": compact object headers and chunk indexes (~1 kB less per dataset)
    with h5py.File(path, "w", libver="latest") as h5:
        a = h5.attrs
        a["format"], a["version"] = CASE_FORMAT, VERSION
        a["case_id"] = str(t.case_json["case"]["id"])
        a["state"], a["reason"] = t.state, t.reason or ""
        a["case_json"] = json.dumps(t.case_json)
        a["status_json"] = json.dumps(t.status) if t.status is not None else ""
        a["flags"] = json.dumps(t.flags)
        a["table_config"] = json.dumps(t.config)
        a["fingerprint"] = json.dumps(fingerprint, sort_keys=True)
        a["input_hash"] = input_hash or ""
        a["precision"] = precision
        a["meta"] = json.dumps(extra or {})
        put_decks(h5, decks or {})
        _put_table(h5, "series", t.series, precision)
        _put_table(h5, "passed", t.passed, precision)
        if t.frames is not None:
            g = h5.create_group("frames")
            for k in FrameTable.NAMES:
                _put(g, k, getattr(t.frames, k), precision, exact=True)
        if t.final is not None:
            g = h5.create_group("final")
            g.attrs["step"], g.attrs["time"] = t.final.step, t.final.time
            g.attrs["box"] = t.final.box
            g.attrs["columns"] = json.dumps(list(t.final.columns))
            for k, v in t.final.columns.items():
                _put(g, k, v, precision)
        put_load(h5, t.load, lambda g, name, v, exact=False: _put(g, name, v, precision, exact))


def _open(path: Path) -> h5py.File:
    """``path`` opened for reading; ``OSError`` with a one-line message if it is not HDF5."""
    try:
        return h5py.File(path, "r")
    except FileNotFoundError:
        raise
    except OSError as exc:
        first = (str(exc).splitlines() or ["unreadable"])[0]
        raise OSError(f"not a readable HDF5 file ({first})") from None


def read_attrs(path: Path) -> dict:
    """The case's attributes (state, input_hash, fingerprint, ...) without reading tables,
    each checked for type and size (:func:`slitflow.archive.validate.checked_attrs`);
    ``OSError`` or ``ValueError`` (one line) for a file that is not a usable case file."""
    with _open(path) as h5:
        a = checked_attrs(h5)
        if a.get("format") != CASE_FORMAT:
            raise ValueError(f"not a {CASE_FORMAT} file")
        return a


def _table(g: h5py.Group) -> pd.DataFrame:
    cols = json.loads(g.attrs["columns"])
    data = {}
    for c in cols:
        v = _get(g[c])
        data[c] = v.astype(np.float64) if v.dtype.kind == "f" else v
    df = pd.DataFrame(data, columns=cols)
    df.attrs["errors"] = json.loads(g.attrs.get("errors", "[]"))
    return df


def read_case_file(path: Path, label: str) -> CaseTables:
    """Decode one case; :class:`CaseReadError` (one line, naming ``label``) when the file or
    its case.json cannot be used. A broken status or series becomes a flag, as in a folder."""
    try:
        h5 = _open(path)
    except FileNotFoundError:
        raise CaseReadError(f"not in the archive ({label} missing)", "missing") from None
    except OSError as exc:
        raise CaseReadError(f"archive {label} unreadable: {exc}") from None
    with h5:
        try:
            a = checked_attrs(h5)
        except ValueError as exc:
            raise CaseReadError(f"archive {label}: {exc}") from None
        if a.get("format") != CASE_FORMAT:
            raise CaseReadError(f"archive {label}: not a {CASE_FORMAT} file")
        if "case_json" not in a:
            raise CaseReadError(f"archive {label}: case.json unreadable (not stored)")
        try:
            cj = parse_json_object(a["case_json"], path, "archived case.json")
        except FolderError as exc:
            raise CaseReadError(f"archive {label}: case.json unreadable ({exc.reason})") from None
        cj = check_case_json(cj, f"archive {label}: case.json")
        flags = json.loads(a.get("flags", "[]"))
        state, reason = str(a.get("state", "pending")), a.get("reason") or None
        status = None
        if a.get("status_json"):
            try:
                status = parse_json_object(a["status_json"], path, "archived status.json")
            except FolderError as exc:
                flags.append(f"status.json unreadable in the archive ({exc.reason})")
        t = CaseTables(cj, status, state, reason, flags=flags,
                       config=json.loads(a.get("table_config", "{}")))
        _read_tables(h5, t, state)
    return t


#: What a damaged table group raises while it is decoded (each becomes a flag of the case).
_DAMAGE = (KeyError, OSError, ValueError, TypeError, IndexError, AttributeError)


def _read_tables(h5: h5py.File, t: CaseTables, state: str) -> None:
    for name in ("series", "passed"):
        if name not in h5:
            continue
        try:
            setattr(t, name, _table(h5[name]))
        except _DAMAGE as exc:
            t.flags.append(f"{name} unreadable in the archive: {exc}")
    if state == "done" and t.series is None and not any(
            f.startswith(("no post/series", "series")) for f in t.flags):
        t.flags.append("no series in the archive")
    if "frames" in h5:
        try:
            t.frames = FrameTable(**{k: _get(h5["frames"][k]) for k in FrameTable.NAMES})
        except _DAMAGE as exc:
            t.flags.append(f"archive frame table unreadable: {exc}")
    if "final" in h5:
        try:
            g = h5["final"]
            t.final = FinalFrame(int(g.attrs["step"]), float(g.attrs["time"]),
                                 np.asarray(g.attrs["box"]),
                                 {c: _get(g[c]) for c in json.loads(g.attrs["columns"])})
        except _DAMAGE as exc:
            t.flags.append(f"archive last frame unreadable: {exc}")
    try:
        t.load = get_load(h5, _get)
    except _DAMAGE as exc:
        t.flags.append(f"archive barrier load unreadable: {exc}")
