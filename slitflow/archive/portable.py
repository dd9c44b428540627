"""``slitflow archive DIR --refresh-paths``: no committed archive names a path of the machine
that wrote it.

Archives written before the runner stored the study folder by its name hold, in each case
file's ``meta`` attribute, the absolute path of the study folder they came from
(``{"source": "/work/main/runs/replicates", ...}``): a path of one machine, meaningless on any
other and a leak of its layout. This migration gives such a case the form
:func:`slitflow.archive.write.archive_study` writes now, the folder's name (``replicates``);
nothing else in the file changes (the input hash, the tables and the series are untouched);
the index records the file's new size. The file is written anew, not edited: HDF5 keeps a
rewritten attribute's old bytes in the file's free space, so an edited file would still hold
the path. A file whose attribute is portable but whose bytes still hold an absolute source (an
archive migrated in place) is written anew too.
Idempotent, under the archive's lock, each file replaced atomically.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath, PureWindowsPath

import h5py

from slitflow.archive.layout import INDEX
from slitflow.archive.read import ArchiveError, case_path, read_index
from slitflow.archive.write import archive_lock
from slitflow.atomic import atomic_write, atomic_write_text


@dataclass
class PathsSummary:
    """Case ids of :func:`refresh_paths` by outcome."""

    rewritten: list[str] = field(default_factory=list)
    portable: list[str] = field(default_factory=list)


def portable_source(source: str) -> str:
    """The study folder's name for an absolute path (POSIX or Windows), else ``source``."""
    for pure in (PurePosixPath, PureWindowsPath):
        p = pure(source)
        if p.is_absolute():
            return p.name
    return source


def _meta(path: Path) -> dict:
    with h5py.File(path, "r") as h5:
        raw = h5.attrs.get("meta")
    if raw is None:
        return {}
    text = raw.decode() if isinstance(raw, bytes) else str(raw)
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ArchiveError(f"{path}: attribute meta is not JSON ({exc.msg})") from None
    if not isinstance(meta, dict):
        raise ArchiveError(f"{path}: attribute meta is not a JSON object")
    return meta


#: The old form of ``meta`` in a file's bytes: an absolute POSIX or Windows path as source.
_ABSOLUTE_SOURCE = re.compile(rb'"source": "(/|[A-Za-z]:\\\\)')


def _stale_bytes(path: Path) -> bool:
    """Whether the file's bytes still hold an absolute ``meta.source``, even where its
    attribute no longer does: HDF5 does not reclaim the space of a rewritten attribute, so a
    file changed in place keeps the old text in its free space."""
    return _ABSOLUTE_SOURCE.search(path.read_bytes()) is not None


def _rewrite_meta(path: Path, meta: dict) -> None:
    """A new file with every attribute, group and dataset of ``path`` (HDF5's own object copy:
    filters, chunks and attributes as they were) and the new ``meta``: nothing of the old
    attribute's bytes survives, as it would in a file edited in place."""
    def write(tmp: Path) -> None:
        with h5py.File(path, "r") as src, h5py.File(tmp, "w", libver="latest") as dst:
            for key, value in src.attrs.items():  # in their order, meta in its place
                dst.attrs[key] = json.dumps(meta) if key == "meta" else value
            for name in src:
                src.copy(src[name], dst, name=name)
    atomic_write(path, write)


def refresh_paths(root: str | Path) -> PathsSummary:
    """Rewrite every case file of the archive ``root`` whose ``meta.source`` is an absolute
    path to the folder's name; returns which cases were rewritten and which were portable."""
    root = Path(root)
    read_index(root)
    summary = PathsSummary()
    with archive_lock(root):
        index = read_index(root)
        for cid in sorted(index.get("cases", {})):
            path = case_path(root, cid)
            if not path.is_file():
                continue
            meta = _meta(path)
            source = meta.get("source")
            if isinstance(source, str) and (portable_source(source) != source
                                            or _stale_bytes(path)):
                meta["source"] = portable_source(source)
                _rewrite_meta(path, meta)
                index["cases"][cid]["bytes"] = path.stat().st_size
                summary.rewritten.append(cid)
            else:
                summary.portable.append(cid)
        if summary.rewritten:
            atomic_write_text(root / INDEX, json.dumps(index, indent=2) + "\n")
    return summary
