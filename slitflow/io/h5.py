"""One HDF5 file per case (``<case>/case.h5``): parsed frames, series and parameters.

The layout is documented in ``docs/hdf5-layout.md``; in short::

    /                 attrs: format, version, timestep, time_source, flagged, errors (JSON),
                             case_json (JSON), and every case.json value flattened ("a.b.c")
    /frames/step      int64   (F)      LIGGGHTS step of each frame, increasing, unique
    /frames/time      float64 (F)      physical time = step * timestep (NaN if unknown)
    /frames/offset    int64   (F)      first row of the frame in /particles/*
    /frames/count     int64   (F)      number of particles in the frame (may be 0)
    /frames/box       float64 (F,3,2)  box lo/hi per axis
    /particles/id, type, radius, mass, ...      (N,)    one row per particle per frame
    /particles/position, velocity, omega, ...   (N, 3)
    /series/<column>  (S,)  post/series.txt  (fix print), step as int64
    /passed/<column>  (P,)  post/passed_particles.txt (fix massflow/mesh)
    /frames/source    int32   (F)      index into /sources of the file the frame came from
    /sources/path, size, mtime_ns, errors   one row per dump file (for incremental updates)

Why this layout: frames have varying counts (grains are deleted), so the particle arrays of all
frames are concatenated and ``offset``/``count`` index them (CSR style) -- one big chunked,
compressed dataset per quantity instead of thousands of small ones, and frame ``k`` is one slice.

Why incremental: re-running ``report`` stats every source file; frames of files whose size and
mtime did not change are copied from the previous ``case.h5`` (binary, fast) instead of being
re-parsed, and if nothing changed the file is left alone. The new file is written next to the
old one and moved into place with :func:`os.replace`, so a reader never sees half a file.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from slitflow.folders import read_json_object
from slitflow.io.dump import Frame, iter_frames, resolve_dump_paths
from slitflow.io.errors import DumpFormatError
from slitflow.io.series import read_passed, read_series

__all__ = [
    "FORMAT",
    "VERSION",
    "H5Summary",
    "write_case_h5",
    "write_dump_h5",
    "iter_h5_frames",
    "read_h5_table",
    "flatten_params",
]

FORMAT = "slitflow-case"
VERSION = 1
#: Column triplets stored as one ``(N, 3)`` dataset.
VECTORS = {
    "position": ("x", "y", "z"),
    "velocity": ("vx", "vy", "vz"),
    "omega": ("omegax", "omegay", "omegaz"),
    "force": ("fx", "fy", "fz"),
    "torque": ("tqx", "tqy", "tqz"),
}
_FLUSH_ROWS = 1 << 20
_CHUNK_ROWS = 1 << 16


@dataclass
class H5Summary:
    """What :func:`write_case_h5` / :func:`write_dump_h5` did."""

    path: Path
    n_frames: int = 0
    n_rows: int = 0
    parsed_files: list[str] = field(default_factory=list)
    reused_files: list[str] = field(default_factory=list)
    up_to_date: bool = False
    errors: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def flagged(self) -> bool:
        """True if any source was corrupt or truncated (the frames before the error are kept)."""
        return bool(self.errors)


# --------------------------------------------------------------------------- parameters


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


# --------------------------------------------------------------------------- writer core


def _stat(p: Path) -> tuple[int, int]:
    st = p.stat()
    return st.st_size, st.st_mtime_ns


def _dataset_plan(names: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """Dataset name -> source columns, vectors first, then the remaining columns one by one."""
    plan: dict[str, tuple[str, ...]] = {}
    used: set[str] = set()
    for ds, cols in VECTORS.items():
        if all(c in names for c in cols):
            plan[ds] = cols
            used.update(cols)
    for c in names:
        if c not in used:
            plan[c.replace("/", "_")] = (c,)
    return plan


class _ParticleSink:
    """Appends frames to the resizable ``/particles`` datasets, in blocks of ~1 M rows."""

    def __init__(self, h5: h5py.File, compression: str | None) -> None:
        self.g = h5.require_group("particles")
        self.compression = compression
        self.plan: dict[str, tuple[str, ...]] | None = None
        self.names: list[str] | None = None
        self.buf: dict[str, list[np.ndarray]] = {}
        self.rows = 0  # rows written to disk
        self.pending = 0  # rows in buf

    def _setup(self, names: list[str], dtypes: dict[str, np.dtype]) -> None:
        self.names = names
        self.plan = _dataset_plan(names)
        self.g.attrs["columns"] = " ".join(names)
        for ds, cols in self.plan.items():
            dt = dtypes.get(cols[0], np.dtype(float))
            shape = (0, 3) if len(cols) == 3 else (0,)
            self.g.create_dataset(ds, shape=shape, maxshape=(None,) + shape[1:], dtype=dt,
                                  chunks=(_CHUNK_ROWS,) + shape[1:],
                                  compression=self.compression)
            self.g[ds].attrs["columns"] = " ".join(cols)
            self.buf[ds] = []

    def add_columns(self, cols: dict[str, np.ndarray], n: int, where: str) -> int:
        """Queue one frame's columns; returns its offset (row index)."""
        names = list(cols)
        if n == 0:  # an empty frame (a VTK file of 0 points carries no arrays at all)
            return self.rows + self.pending
        if self.plan is None:
            self._setup(names, {k: v.dtype for k, v in cols.items()})
        elif set(names) != set(self.names or []):
            raise DumpFormatError(where, None, f"columns {names} differ from the first frame's "
                                  f"{self.names}; one HDF5 file holds one column set")
        offset = self.rows + self.pending
        if n:
            for ds, src in self.plan.items():
                a = (np.column_stack([cols[c] for c in src]) if len(src) == 3 else cols[src[0]])
                self.buf[ds].append(a)
            self.pending += n
            if self.pending >= _FLUSH_ROWS:
                self.flush()
        return offset

    def flush(self) -> None:
        if not self.pending or self.plan is None:
            return
        new = self.rows + self.pending
        for ds in self.plan:
            d = self.g[ds]
            d.resize(new, axis=0)
            d[self.rows:new] = np.concatenate(self.buf[ds])
            self.buf[ds] = []
        self.rows, self.pending = new, 0


def _write_table(h5: h5py.File, name: str, df: pd.DataFrame | None, source: Path | None,
                 compression: str | None) -> None:
    g = h5.create_group(name)
    if source is not None and source.exists():
        size, mtime = _stat(source)
        g.attrs.update({"source": str(source), "source_size": size, "source_mtime_ns": mtime})
    if df is None:
        return
    g.attrs["columns"] = " ".join(map(str, df.columns))
    for c in df.columns:
        a = df[c].to_numpy()
        g.create_dataset(str(c), data=a, compression=compression if len(a) > 1024 else None)


def _resolve_timestep(timestep: float | None, params: dict | None,
                      series: pd.DataFrame | None) -> tuple[float, str]:
    if timestep is not None:
        return float(timestep), "argument"
    dt = (params or {}).get("derived", {}).get("timestep") if params else None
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


def _old_sources(path: Path) -> dict[str, dict]:
    """Per-source record of a previous file (empty if absent, foreign or unreadable)."""
    try:
        with h5py.File(path, "r") as h5:
            if h5.attrs.get("format") != FORMAT or h5.attrs.get("version") != VERSION:
                return {}
            s = h5["sources"]
            out = {}
            for i, p in enumerate(s["path"].asstr()[...]):
                out[p] = {"size": int(s["size"][i]), "mtime_ns": int(s["mtime_ns"][i]),
                          "index": i, "errors": json.loads(s["errors"].asstr()[i])}
            out["__attrs__"] = {k: h5.attrs[k] for k in h5.attrs}
            for t in ("series", "passed"):
                out[f"__{t}__"] = dict(h5[t].attrs) if t in h5 else {}
            return out
    except (OSError, KeyError, ValueError):
        return {}


class _RowCache:
    """Reads ``/particles`` of a file in aligned blocks of ~1 M rows.

    Why: frames are read back in file order, a few hundred rows at a time; slicing a chunked,
    compressed dataset per frame decompresses the same chunk again and again (measured: slower
    than re-parsing the text). One block per dataset kept in memory makes it sequential.
    """

    def __init__(self, h5: h5py.File) -> None:
        self.parts = h5["particles"]
        self.order = _column_order(h5)
        self.cols_of = {ds: self.parts[ds].attrs["columns"].split() for ds in self.parts}
        self.block: dict[str, tuple[int, np.ndarray]] = {}

    def rows(self, ds: str, o: int, c: int) -> np.ndarray:
        start, a = self.block.get(ds, (-1, None))
        if a is None or o < start or o + c > start + len(a):
            start = o
            a = self.parts[ds][o:max(o + c, o + _FLUSH_ROWS)]
            self.block[ds] = (start, a)
        return a[o - start:o - start + c]

    def columns(self, o: int, c: int) -> dict[str, np.ndarray]:
        cols: dict[str, np.ndarray] = {}
        for ds, names in self.cols_of.items():
            a = self.rows(ds, o, c)
            if len(names) == 3:
                for j, nm in enumerate(names):
                    cols[nm] = np.ascontiguousarray(a[:, j])
            else:
                cols[names[0]] = a
        return {k: cols[k] for k in self.order if k in cols} | cols


def _column_order(h5: h5py.File) -> list[str]:
    return str(h5["particles"].attrs.get("columns", "")).split()


def _copy_frames(old: h5py.File, cache: _RowCache, source: int
                 ) -> Iterator[tuple[int, np.ndarray, dict[str, np.ndarray], int]]:
    """Frames that came from source ``source`` of a previous file: (step, box, columns, n)."""
    fr = old["frames"]
    src, off, cnt = fr["source"][...], fr["offset"][...], fr["count"][...]
    for k in np.flatnonzero(src == source):
        o, c = int(off[k]), int(cnt[k])
        yield int(fr["step"][k]), fr["box"][k], cache.columns(o, c), c


def _rank_groups(dumps: list[Path]) -> list[list[Path]]:
    """Consecutive files of one step that differ only in the MPI rank (``%``, numbered 0, 1,
    ...) are parsed together: the reader merges the ranks' parts of a step into one frame (and
    only those, so a wrong guess here costs the incremental reuse, never a wrong frame)."""
    import re

    from slitflow.io.paths import rank_siblings

    def last_int(p: Path) -> int:
        m = re.findall(r"\d+", p.name)
        return int(m[-1]) if m else -1

    groups: list[list[Path]] = []
    for p in dumps:
        if (groups and rank_siblings(str(groups[-1][0]), str(p))
                and last_int(groups[-1][0]) == 0 and last_int(p) == len(groups[-1])):
            groups[-1].append(p)
        else:
            groups.append([p])
    return groups


def _write(out: Path, dumps: list[Path], *, base: Path | None, series_path: Path | None,
           passed_path: Path | None, params: dict | None, extra_attrs: dict | None,
           timestep: float | None, on_error: str, compression: str | None,
           force: bool) -> H5Summary:
    out = Path(out)
    summary = H5Summary(path=out)

    def rel(p: Path) -> str:
        return os.path.relpath(p, base) if base is not None else str(Path(p).resolve())

    stats = {rel(p): _stat(p) for p in dumps}
    old = {} if force or not out.exists() else _old_sources(out)
    reusable = {k for k, (size, mtime) in stats.items()
                if k in old and old[k]["size"] == size and old[k]["mtime_ns"] == mtime}

    def table_unchanged(name: str, p: Path | None) -> bool:
        a = old.get(f"__{name}__", {})
        if p is None or not p.exists():
            return "source_size" not in a
        return (a.get("source_size"), a.get("source_mtime_ns")) == _stat(p)

    if (old and reusable == set(stats) and len(old) - 3 == len(stats)
            and table_unchanged("series", series_path) and table_unchanged("passed", passed_path)
            and old["__attrs__"].get("case_json") == json.dumps(params, sort_keys=True)
            and (timestep is None or old["__attrs__"].get("timestep") == timestep)):
        with h5py.File(out, "r") as h5:
            summary.n_frames = len(h5["frames/step"])
            summary.n_rows = int(h5["frames/count"][...].sum())
            summary.errors = json.loads(h5.attrs.get("errors", "[]"))
        summary.reused_files = sorted(stats)
        summary.up_to_date = True
        return summary

    table_errors: list[dict] = []
    quiet = "raise" if on_error == "raise" else "ignore"  # errors go to the summary

    def table(reader, path):
        if path is None or not path.exists():
            return None
        try:
            df = reader(path, on_error=quiet)
        except DumpFormatError as err:
            if on_error == "raise":
                raise
            table_errors.append(err.to_dict())
            return None
        table_errors.extend(df.attrs["errors"])
        return df

    series = table(read_series, series_path)
    passed = table(read_passed, passed_path)
    dt, dt_source = _resolve_timestep(timestep, params, series)

    created_parent = not out.parent.exists()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    steps: list[int] = []
    offsets: list[int] = []
    counts: list[int] = []
    boxes: list[np.ndarray] = []
    sources: list[int] = []
    src_rows: list[tuple[str, int, int, str]] = []
    all_errors: list[dict] = []
    old_h5 = h5py.File(out, "r") if reusable else None
    cache = _RowCache(old_h5) if old_h5 is not None else None
    try:
        with h5py.File(tmp, "w") as h5:
            sink = _ParticleSink(h5, compression)

            def add(step: int, box: np.ndarray, cols: dict[str, np.ndarray], n: int,
                    where: str) -> None:
                offsets.append(sink.add_columns(cols, n, where))
                sources.append(len(src_rows))
                steps.append(step)
                counts.append(n)
                boxes.append(np.asarray(box, dtype=float))

            for group in _rank_groups(dumps):
                p, key = group[0], rel(group[0])
                if len(group) > 1:  # one step written by several MPI ranks: one frame
                    reader = iter_frames(group, on_error="raise" if on_error == "raise"
                                         else "ignore", sort=False)
                    for fr in reader:
                        add(fr.timestep, fr.box, fr.columns, fr.natoms, f"{p}:{fr.line}")
                    errs = [e.to_dict() for e in reader.errors]
                    summary.notes += [t for t in reader.notes if t not in summary.notes]
                    all_errors += errs
                    for q in group:
                        summary.parsed_files.append(rel(q))
                        src_rows.append((rel(q), *stats[rel(q)], json.dumps(errs)))
                    continue
                if key in reusable and old_h5 is not None and cache is not None:
                    o = old[key]
                    for step, box, cols, n in _copy_frames(old_h5, cache, o["index"]):
                        add(step, box, cols, n, str(p))
                    errs = o["errors"]
                    summary.reused_files.append(key)
                else:
                    reader = iter_frames(p, on_error="raise" if on_error == "raise" else "ignore",
                                         sort=False)
                    fr: Frame
                    for fr in reader:
                        add(fr.timestep, fr.box, fr.columns, fr.natoms, f"{p}:{fr.line}")
                    errs = [e.to_dict() for e in reader.errors]
                    summary.notes += [t for t in reader.notes if t not in summary.notes]
                    summary.parsed_files.append(key)
                all_errors += errs
                src_rows.append((key, *stats[key], json.dumps(errs)))
            sink.flush()

            # frames table: sorted by step, a step seen twice keeps the later frame
            order = np.arange(len(steps))
            st = np.asarray(steps, dtype=np.int64)
            if len(st):
                _, last = np.unique(st[::-1], return_index=True)
                order = np.sort(len(st) - 1 - last)
                order = order[np.argsort(st[order], kind="stable")]
            fg = h5.create_group("frames")
            fg.create_dataset("step", data=st[order])
            fg.create_dataset("time", data=st[order] * dt)
            fg.create_dataset("offset", data=np.asarray(offsets, dtype=np.int64)[order])
            fg.create_dataset("count", data=np.asarray(counts, dtype=np.int64)[order])
            fg.create_dataset("box", data=np.asarray(boxes, dtype=float).reshape(-1, 3, 2)[order])
            fg.create_dataset("source", data=np.asarray(sources, dtype=np.int32)[order])

            sg = h5.create_group("sources")
            sd = h5py.string_dtype()
            sg.create_dataset("path", data=[r[0] for r in src_rows], dtype=sd)
            sg.create_dataset("size", data=np.array([r[1] for r in src_rows], dtype=np.int64))
            sg.create_dataset("mtime_ns", data=np.array([r[2] for r in src_rows], dtype=np.int64))
            sg.create_dataset("errors", data=[r[3] for r in src_rows], dtype=sd)

            _write_table(h5, "series", series, series_path, compression)
            _write_table(h5, "passed", passed, passed_path, compression)

            errors = all_errors + table_errors
            attrs: dict[str, object] = {}
            if params is not None:
                attrs.update(flatten_params(params))
            attrs.update(extra_attrs or {})
            attrs.update({
                "format": FORMAT, "version": VERSION, "timestep": dt, "time_source": dt_source,
                "flagged": bool(errors), "errors": json.dumps(errors),
                "case_json": json.dumps(params, sort_keys=True),
                "n_frames": len(order), "compression": compression or "none",
            })
            for k, v in attrs.items():
                h5.attrs[k] = v
            summary.n_frames = len(order)
            summary.n_rows = int(np.asarray(counts, dtype=np.int64)[order].sum()) if counts else 0
            summary.errors = errors
    except BaseException:
        tmp.unlink(missing_ok=True)
        if created_parent:  # leave nothing behind, not even the folder we made
            try:
                out.parent.rmdir()
            except OSError:
                pass
        raise
    finally:
        if old_h5 is not None:
            old_h5.close()
    os.replace(tmp, out)
    return summary


# --------------------------------------------------------------------------- public


def write_case_h5(case_dir: str | os.PathLike, out: str | os.PathLike | None = None, *,
                  dump_glob: str = "post/particles_*.dump", timestep: float | None = None,
                  on_error: str = "warn", compression: str | None = "lzf",
                  force: bool = False) -> H5Summary:
    """Parse one case folder (docs/case-folder.md) into ``<case>/case.h5``, incrementally.

    Reads ``post/particles_*.dump``, ``post/series.txt``, ``post/passed_particles.txt`` and
    ``case.json`` (all optional: a case that has not run yet gives an empty file). The time of a
    frame is ``step * timestep``, with ``timestep`` from the argument, else
    ``case.json: derived.timestep``, else the series' ``time/step``.

    With the default ``on_error="warn"`` a corrupt or truncated file does not stop the report
    (no Python warning is emitted; the caller prints :attr:`H5Summary.errors`):
    the frames before the error are kept, the error (file, line, reason) is stored in the
    ``errors`` attribute and ``flagged`` is set; :attr:`H5Summary.flagged` tells the caller.
    """
    case = Path(case_dir)
    params = None
    cj = case / "case.json"
    if cj.exists():
        params = read_json_object(cj, "case.json")
    try:
        dumps = resolve_dump_paths(str(case / dump_glob))
    except FileNotFoundError:
        dumps = []
    return _write(Path(out) if out else case / "case.h5", dumps, base=case,
                  series_path=case / "post/series.txt",
                  passed_path=case / "post/passed_particles.txt", params=params,
                  extra_attrs=None, timestep=timestep, on_error=on_error,
                  compression=compression, force=force)


def write_dump_h5(dumps: str | os.PathLike | Iterable[str | os.PathLike],
                  out: str | os.PathLike, *, timestep: float | None = None,
                  attrs: dict | None = None, on_error: str = "raise",
                  compression: str | None = "lzf") -> H5Summary:
    """Convert any LIGGGHTS text dump(s) (files or globs, any columns) into the same layout.

    Used by ``slitflow convert --to h5``. Default ``on_error="raise"``: a conversion either
    succeeds completely or leaves nothing behind.
    """
    paths = resolve_dump_paths(dumps)
    return _write(Path(out), paths, base=None, series_path=None, passed_path=None,
                  params=None, extra_attrs=attrs, timestep=timestep, on_error=on_error,
                  compression=compression, force=True)


def iter_h5_frames(path: str | os.PathLike) -> Iterator[Frame]:
    """Frames of a slitflow HDF5 file as :class:`~slitflow.io.dump.Frame` objects, step order.

    ``Frame.time`` is the physical time (NaN if unknown); vectors are split back into columns.
    """
    with h5py.File(path, "r") as h5:
        fr = h5["frames"]
        step, time = fr["step"][...], fr["time"][...]
        off, cnt, box = fr["offset"][...], fr["count"][...], fr["box"][...]
        cache = _RowCache(h5)
        for k in range(len(step)):
            o, c = int(off[k]), int(cnt[k])
            cols = cache.columns(o, c)
            yield Frame(timestep=int(step[k]), natoms=c, box=box[k], columns=cols,
                        time=float(time[k]), source=str(path), line=0)


def read_h5_table(path: str | os.PathLike, name: str = "series") -> pd.DataFrame:
    """``/series`` or ``/passed`` of a slitflow HDF5 file as a DataFrame (file column order)."""
    with h5py.File(path, "r") as h5:
        g = h5[name]
        cols = g.attrs.get("columns", "").split()
        return pd.DataFrame({c: g[c][...] for c in cols})
