"""Writing files so that readers see either the old content or the new, never a part.

One file: the content goes to a temporary file in the target's folder (same file system), which
then replaces the target with ``os.replace`` (atomic on POSIX). A set of files (a ParaView
series, a case folder) is written into a staging folder beside its target and moved into place
by :func:`move_staged` (pieces first, index files last) or swapped in whole by
:func:`replace_folder`. ``tempfile.mkstemp`` creates the
temporary file readable by its owner only; the result gets the mode a plain ``open`` would
have given it (0666 less the umask), so archives and reports stay readable by others.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write: Callable[[Path], object],
                 suffix: str = ".tmp") -> None:
    """Call ``write(tmp_path)`` to fill a temporary file, then move it onto ``path``; on any
    error the temporary file is removed and ``path`` is left as it was."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        with open(tmp, "rb+") as f:  # on disk before it replaces the old file (power loss)
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """:func:`atomic_write` of ``text`` (UTF-8)."""
    atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """:func:`atomic_write` of ``data``."""
    atomic_write(path, lambda p: p.write_bytes(data))


def move_staged(stage: Path, out: Path, names: list[str]) -> None:
    """Move the files ``names`` (relative paths) from ``stage`` into ``out`` in the order given,
    each with ``os.replace``: list the pieces before the index that names them, so a reader of
    the index never meets a missing piece."""
    for rel in names:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        os.replace(stage / rel, out / rel)


def replace_folder(new: Path, final: Path) -> None:
    """Put the finished folder ``new`` (a sibling of ``final``) in the place of ``final``: the
    old folder, if any, is renamed aside first and removed after, so ``final`` is at every
    moment either the whole old folder or the whole new one (or briefly absent)."""
    if final.exists():
        trash = Path(tempfile.mkdtemp(prefix=f".{final.name}.old.", dir=final.parent))
        final.rename(trash / "old")
        new.rename(final)
        shutil.rmtree(trash, ignore_errors=True)
    else:
        new.rename(final)
