"""Which source files of a case changed since the previous ``case.h5``, and which belong together.

Why incremental: re-running ``report`` stats every source file; frames of files whose size and
mtime did not change are copied from the previous ``case.h5`` (binary, fast) instead of being
re-parsed, and if nothing changed the file is left alone (:mod:`slitflow.io.h5.write`).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import h5py

from slitflow.io.dump.paths import rank_siblings
from slitflow.io.h5.layout import FORMAT, VERSION

__all__ = ["stat", "old_sources", "rank_groups"]


def stat(p: Path) -> tuple[int, int]:
    st = p.stat()
    return st.st_size, st.st_mtime_ns


def old_sources(path: Path) -> dict[str, dict]:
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


def rank_groups(dumps: list[Path]) -> list[list[Path]]:
    """Consecutive files of one step that differ only in the MPI rank (``%``, numbered 0, 1,
    ...) are parsed together: the reader merges the ranks' parts of a step into one frame (and
    only those, so a wrong guess here costs the incremental reuse, never a wrong frame)."""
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
