"""The writer of ``<case>/case.h5`` and of ``slitflow convert --to h5``.

The new file is written next to the old one and moved into place by :mod:`slitflow.atomic`, so a
reader never sees half a file; frames of unchanged sources are copied from the old file
(:mod:`slitflow.io.h5.sources`). Layout: ``docs/hdf5-layout.md``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from slitflow.atomic import atomic_write
from slitflow.folders import CASE_FILES, CaseFolder, Derived, read_json_object
from slitflow.io.dump import Frame, iter_frames, resolve_dump_paths
from slitflow.io.errors import DumpFormatError
from slitflow.io.h5.layout import FORMAT, VERSION
from slitflow.io.h5.particles import ParticleSink, RowCache, copy_frames
from slitflow.io.h5.sources import old_sources, rank_groups, stat
from slitflow.io.series import read_passed, read_series

__all__ = ["H5Summary", "write_case_h5", "write_dump_h5", "flatten_params"]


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


def _write_table(h5: h5py.File, name: str, df: pd.DataFrame | None, source: Path | None,
                 compression: str | None) -> None:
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


def _resolve_timestep(timestep: float | None, params: dict | None,
                      series: pd.DataFrame | None) -> tuple[float, str]:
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


def _write(out: Path, dumps: list[Path], *, base: Path | None, series_path: Path | None,
           passed_path: Path | None, params: dict | None, extra_attrs: dict | None,
           timestep: float | None, on_error: str, compression: str | None,
           force: bool) -> H5Summary:
    out = Path(out)
    summary = H5Summary(path=out)

    def rel(p: Path) -> str:
        return os.path.relpath(p, base) if base is not None else str(Path(p).resolve())

    stats = {rel(p): stat(p) for p in dumps}
    old = {} if force or not out.exists() else old_sources(out)
    reusable = {k for k, (size, mtime) in stats.items()
                if k in old and old[k]["size"] == size and old[k]["mtime_ns"] == mtime}

    def table_unchanged(name: str, p: Path | None) -> bool:
        a = old.get(f"__{name}__", {})
        if p is None or not p.exists():
            return "source_size" not in a
        return (a.get("source_size"), a.get("source_mtime_ns")) == stat(p)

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
    steps: list[int] = []
    offsets: list[int] = []
    counts: list[int] = []
    boxes: list[np.ndarray] = []
    sources: list[int] = []
    src_rows: list[tuple[str, int, int, str]] = []
    all_errors: list[dict] = []
    old_h5 = h5py.File(out, "r") if reusable else None
    cache = RowCache(old_h5) if old_h5 is not None else None
    def fill(tmp: Path) -> None:
        with h5py.File(tmp, "w") as h5:
            sink = ParticleSink(h5, compression)

            def add(step: int, box: np.ndarray, cols: dict[str, np.ndarray], n: int,
                    where: str) -> None:
                offsets.append(sink.add_columns(cols, n, where))
                sources.append(len(src_rows))
                steps.append(step)
                counts.append(n)
                boxes.append(np.asarray(box, dtype=float))

            for group in rank_groups(dumps):
                p, key = group[0], rel(group[0])
                if len(group) > 1:  # one step written by several MPI ranks: one frame
                    reader = iter_frames(group, on_error="raise" if on_error == "raise"
                                         else "ignore", sort=False)
                    for fr in reader:
                        add(fr.timestep, fr.box, fr.columns, fr.natoms, f"{p}:{fr.line}")
                    errs = [e.to_dict() for e in reader.errors]
                    summary.notes += [t for t in reader.notes if t not in summary.notes]
                    all_errors.extend(errs)
                    for q in group:
                        summary.parsed_files.append(rel(q))
                        src_rows.append((rel(q), *stats[rel(q)], json.dumps(errs)))
                    continue
                if key in reusable and old_h5 is not None and cache is not None:
                    o = old[key]
                    for step, box, cols, n in copy_frames(old_h5, cache, o["index"]):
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
                all_errors.extend(errs)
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
    try:
        atomic_write(out, fill, suffix=".h5")
    except BaseException:
        if created_parent:  # leave nothing behind, not even the folder we made
            try:
                out.parent.rmdir()
            except OSError:
                pass
        raise
    finally:
        if old_h5 is not None:
            old_h5.close()
    return summary


def write_case_h5(case_dir: str | os.PathLike, out: str | os.PathLike | None = None, *,
                  dump_glob: str = CASE_FILES["dump"], timestep: float | None = None,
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
    folder = CaseFolder(case)
    params = None
    if folder.case_json_path.exists():
        params = read_json_object(folder.case_json_path, "case.json")
    try:
        dumps = resolve_dump_paths(str(case / dump_glob))
    except FileNotFoundError:
        dumps = []
    return _write(Path(out) if out else folder.file("case_h5"), dumps, base=case,
                  series_path=folder.series_path, passed_path=folder.passed_path, params=params,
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
