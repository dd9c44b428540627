"""The writer of ``<case>/case.h5`` and of ``slitflow convert --to h5``.

The new file is written next to the old one and moved into place by :mod:`slitflow.atomic`, so a
reader never sees half a file; frames of unchanged sources are copied from the old file
(:mod:`slitflow.io.h5.sources`). Layout: ``docs/hdf5-layout.md``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from slitflow.atomic import atomic_write
from slitflow.folders import CASE_FILES, CaseFolder, read_json_object
from slitflow.io.dump import Frame, iter_frames, resolve_dump_paths
from slitflow.io.errors import DumpFormatError
from slitflow.io.h5.groups import (
    flatten_params,
    resolve_timestep,
    write_sources,
    write_table,
)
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


@dataclass
class _Request:
    """One write: the dump files, the tables and parameters beside them, and how to write."""

    out: Path
    dumps: list[Path]
    base: Path | None  # source paths are stored relative to it (absolute without it)
    series_path: Path | None
    passed_path: Path | None
    params: dict | None  # case.json
    extra_attrs: dict | None
    timestep: float | None
    on_error: str
    compression: str | None

    def rel(self, p: Path) -> str:
        return os.path.relpath(p, self.base) if self.base is not None else str(Path(p).resolve())

    @property
    def reader_errors(self) -> str:
        """``on_error`` of the readers: errors go to the summary unless raising."""
        return "raise" if self.on_error == "raise" else "ignore"


@dataclass
class _Frames:
    """The frames written so far: where their rows are, and the source file of each."""

    steps: list[int] = field(default_factory=list)
    offsets: list[int] = field(default_factory=list)
    counts: list[int] = field(default_factory=list)
    boxes: list[np.ndarray] = field(default_factory=list)
    sources: list[int] = field(default_factory=list)
    src_rows: list[tuple[str, int, int, str]] = field(default_factory=list)
    errors: list[dict] = field(default_factory=list)

    def add(self, sink: ParticleSink, step: int, box, cols: dict[str, np.ndarray], n: int,
            where: str) -> None:
        self.offsets.append(sink.add_columns(cols, n, where))
        self.sources.append(len(self.src_rows))
        self.steps.append(step)
        self.counts.append(n)
        self.boxes.append(np.asarray(box, dtype=float))

    def order(self) -> np.ndarray:
        """Frame indices sorted by step; of a step seen twice the later frame is kept."""
        order = np.arange(len(self.steps))
        st = np.asarray(self.steps, dtype=np.int64)
        if len(st):
            _, last = np.unique(st[::-1], return_index=True)
            order = np.sort(len(st) - 1 - last)
            order = order[np.argsort(st[order], kind="stable")]
        return order


def _write(out: Path, dumps: list[Path], *, base: Path | None, series_path: Path | None,
           passed_path: Path | None, params: dict | None, extra_attrs: dict | None,
           timestep: float | None, on_error: str, compression: str | None,
           force: bool) -> H5Summary:
    """Write (or leave, when nothing changed) the HDF5 file ``out``: the steps are to compare
    the sources with the old file's, read the tables, then write frames, sources, tables and
    attributes into a new file that replaces the old one atomically."""
    req = _Request(Path(out), list(dumps), base, series_path, passed_path, params, extra_attrs,
                   timestep, on_error, compression)
    summary = H5Summary(path=req.out)
    stats = {req.rel(p): stat(p) for p in req.dumps}
    old = {} if force or not req.out.exists() else old_sources(req.out)
    reusable = {k for k, (size, mtime) in stats.items()
                if k in old and old[k]["size"] == size and old[k]["mtime_ns"] == mtime}
    if _up_to_date(req, old, reusable, stats):
        return _existing_summary(req.out, summary, stats)
    table_errors: list[dict] = []
    series = _read_table(read_series, req.series_path, req, table_errors)
    passed = _read_table(read_passed, req.passed_path, req, table_errors)
    dt, dt_source = resolve_timestep(req.timestep, req.params, series)
    created_parent = not req.out.parent.exists()
    req.out.parent.mkdir(parents=True, exist_ok=True)
    old_h5 = h5py.File(req.out, "r") if reusable else None

    def fill(tmp: Path) -> None:
        frames = _Frames()
        with h5py.File(tmp, "w") as h5:
            _write_particles(h5, req, stats, old, reusable, old_h5, frames, summary)
            order = _write_frames(h5, frames, dt)
            write_sources(h5, frames.src_rows)
            write_table(h5, "series", series, req.series_path, req.compression)
            write_table(h5, "passed", passed, req.passed_path, req.compression)
            errors = frames.errors + table_errors
            _write_attrs(h5, req, dt, dt_source, errors, len(order))
            summary.n_frames = len(order)
            summary.n_rows = (int(np.asarray(frames.counts, dtype=np.int64)[order].sum())
                              if frames.counts else 0)
            summary.errors = errors
    try:
        atomic_write(req.out, fill, suffix=".h5")
    except BaseException:
        if created_parent:  # leave nothing behind, not even the folder we made
            try:
                req.out.parent.rmdir()
            except OSError:
                pass
        raise
    finally:
        if old_h5 is not None:
            old_h5.close()
    return summary


def _up_to_date(req: _Request, old: dict, reusable: set[str], stats: dict) -> bool:
    """The old file holds exactly these sources, tables, parameters and timestep."""
    def table_unchanged(name: str, p: Path | None) -> bool:
        a = old.get(f"__{name}__", {})
        if p is None or not p.exists():
            return "source_size" not in a
        return (a.get("source_size"), a.get("source_mtime_ns")) == stat(p)

    return bool(old and reusable == set(stats) and len(old) - 3 == len(stats)
                and table_unchanged("series", req.series_path)
                and table_unchanged("passed", req.passed_path)
                and old["__attrs__"].get("case_json") == json.dumps(req.params, sort_keys=True)
                and (req.timestep is None or old["__attrs__"].get("timestep") == req.timestep))


def _existing_summary(out: Path, summary: H5Summary, stats: dict) -> H5Summary:
    """The summary of a file left as it was."""
    with h5py.File(out, "r") as h5:
        summary.n_frames = len(h5["frames/step"])
        summary.n_rows = int(h5["frames/count"][...].sum())
        summary.errors = json.loads(h5.attrs.get("errors", "[]"))
    summary.reused_files = sorted(stats)
    summary.up_to_date = True
    return summary


def _read_table(reader, path: Path | None, req: _Request, errors: list[dict]):
    """A series or passed-grain table (``None`` if absent or unreadable); its problems go to
    ``errors`` unless ``on_error`` is ``"raise"``."""
    if path is None or not path.exists():
        return None
    try:
        df = reader(path, on_error=req.reader_errors)
    except DumpFormatError as err:
        if req.on_error == "raise":
            raise
        errors.append(err.to_dict())
        return None
    errors.extend(df.attrs["errors"])
    return df


def _write_particles(h5: h5py.File, req: _Request, stats: dict, old: dict, reusable: set[str],
                     old_h5, frames: _Frames, summary: H5Summary) -> None:
    """``/particles``: each dump file's frames, copied from the old file when the file is
    unchanged, else parsed; the files of one step written by several MPI ranks as one
    frame."""
    sink = ParticleSink(h5, req.compression)
    cache = RowCache(old_h5) if old_h5 is not None else None
    for group in rank_groups(req.dumps):
        p, key = group[0], req.rel(group[0])
        if len(group) > 1:
            errs = _parse_into(sink, frames, group, req, summary)
            frames.errors.extend(errs)
            for q in group:
                summary.parsed_files.append(req.rel(q))
                frames.src_rows.append((req.rel(q), *stats[req.rel(q)], json.dumps(errs)))
            continue
        if key in reusable and old_h5 is not None and cache is not None:
            o = old[key]
            for step, box, cols, n in copy_frames(old_h5, cache, o["index"]):
                frames.add(sink, step, box, cols, n, str(p))
            errs = o["errors"]
            summary.reused_files.append(key)
        else:
            errs = _parse_into(sink, frames, [p], req, summary)
            summary.parsed_files.append(key)
        frames.errors.extend(errs)
        frames.src_rows.append((key, *stats[key], json.dumps(errs)))
    sink.flush()


def _parse_into(sink: ParticleSink, frames: _Frames, files: list[Path], req: _Request,
                summary: H5Summary) -> list[dict]:
    """Parse ``files`` (one file, or the rank files of one step) into ``sink``; returns their
    errors and adds the reader's notes to the summary."""
    reader = iter_frames(files if len(files) > 1 else files[0], on_error=req.reader_errors,
                         sort=False)
    fr: Frame
    for fr in reader:
        frames.add(sink, fr.timestep, fr.box, fr.columns, fr.natoms, f"{files[0]}:{fr.line}")
    summary.notes += [t for t in reader.notes if t not in summary.notes]
    return [e.to_dict() for e in reader.errors]


def _write_frames(h5: h5py.File, frames: _Frames, dt: float) -> np.ndarray:
    """``/frames``: sorted by step, a step seen twice keeping the later frame; returns the
    order."""
    order = frames.order()
    st = np.asarray(frames.steps, dtype=np.int64)
    fg = h5.create_group("frames")
    fg.create_dataset("step", data=st[order])
    fg.create_dataset("time", data=st[order] * dt)
    fg.create_dataset("offset", data=np.asarray(frames.offsets, dtype=np.int64)[order])
    fg.create_dataset("count", data=np.asarray(frames.counts, dtype=np.int64)[order])
    fg.create_dataset("box", data=np.asarray(frames.boxes, dtype=float).reshape(-1, 3, 2)[order])
    fg.create_dataset("source", data=np.asarray(frames.sources, dtype=np.int32)[order])
    return order


def _write_attrs(h5: h5py.File, req: _Request, dt: float, dt_source: str, errors: list[dict],
                 n_frames: int) -> None:
    """The root attributes: case.json flattened, the caller's, then the layout's own."""
    attrs: dict[str, object] = {}
    if req.params is not None:
        attrs.update(flatten_params(req.params))
    attrs.update(req.extra_attrs or {})
    attrs.update({
        "format": FORMAT, "version": VERSION, "timestep": dt, "time_source": dt_source,
        "flagged": bool(errors), "errors": json.dumps(errors),
        "case_json": json.dumps(req.params, sort_keys=True),
        "n_frames": n_frames, "compression": req.compression or "none",
    })
    for k, v in attrs.items():
        h5.attrs[k] = v


def write_case_h5(case_dir: str | os.PathLike, out: str | os.PathLike | None = None, *,
                  dump_glob: str = CASE_FILES["dump"], timestep: float | None = None,
                  on_error: str = "warn", compression: str | None = "lzf",
                  force: bool = False) -> H5Summary:
    """Parse one case folder (``docs/case-folder.md``) into ``<case>/case.h5``, incrementally.

    Parameters
    ----------
    case_dir : path
        The case folder: ``post/particles_*.dump``, ``post/series.txt``,
        ``post/passed_particles.txt`` and ``case.json`` are read (all optional: a case that
        has not run yet gives an empty file).
    out : path, optional
        The file to write (default ``<case>/case.h5``).
    dump_glob : str
        The dumps, relative to the case folder.
    timestep : float, optional
        LIGGGHTS timestep [s]; time = step x timestep. Default ``derived.timestep`` of
        ``case.json``, else the series' time / step.
    on_error : {"warn", "raise", "ignore"}
        A corrupt or truncated file: keep the frames before the error, store it (file,
        line, reason) in the ``errors`` attribute and set ``flagged`` (no Python warning is
        emitted; the caller prints :attr:`H5Summary.errors`), or raise.
    compression : str or None
        HDF5 compression of the large datasets.
    force : bool
        Parse everything again instead of copying the frames of unchanged dumps.

    Returns
    -------
    H5Summary
        The file, frames and rows written, files parsed and reused, errors and notes.

    Notes
    -----
    The new file is written next to the old one and moved into place, so a reader never
    sees half a file; the frames of dumps whose size and time are unchanged are copied
    from the old file, and an up-to-date file is left alone.

    Examples
    --------
    >>> import shutil, tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     case = shutil.copytree("tests/data/liggghts_case", Path(tmp) / "case")
    ...     s = write_case_h5(case)
    ...     s.n_frames, s.path.name, write_case_h5(case).up_to_date
    (8, 'case.h5', True)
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
