"""The small JSON files of study and case folders, read with one error policy.

Why one reader: a study folder lives for days on shared disks, where files get truncated,
half-copied, edited by hand or deleted. Every command (``run``, ``status``, ``report``, the Slurm
backend) must then say the same thing about the same damage -- one line naming the file and what
is wrong -- instead of a traceback from one and a silent default from another.
"""

from __future__ import annotations

import json
from pathlib import Path

from slitflow.errors import SlitflowError

MAX_JSON = 64 << 20  # no study.json, case.json or status.json is anywhere near this


class FolderError(SlitflowError):
    """A file of a study or case folder is missing or unreadable.

    ``path`` is the file, ``reason`` what is wrong with it (short, no location); ``str()`` is
    the one line ``PATH: reason`` every command prints.
    """

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path, self.reason = str(path), reason
        super().__init__(f"{self.path}: {reason}")


def read_json_object(path: str | Path, what: str = "file") -> dict:
    """A JSON object from ``path``; :class:`FolderError` if missing, empty, truncated, not
    UTF-8, not JSON, or not an object."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_JSON:
            raise FolderError(path, f"{what} is larger than {MAX_JSON >> 20} MB")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise FolderError(path, f"{what} is missing") from None
    except IsADirectoryError:
        raise FolderError(path, f"{what} is a folder, not a file") from None
    except OSError as exc:
        raise FolderError(path, f"cannot read {what} ({exc.strerror or exc})") from None
    return parse_json_object(raw, path, what)


def parse_json_object(raw: bytes | str, path: str | Path, what: str = "file") -> dict:
    """The JSON object in ``raw`` (the content of ``path``, or a copy of it kept elsewhere,
    such as an archive's attribute); :class:`FolderError` if it is empty, not UTF-8, not JSON,
    or not an object."""
    if isinstance(raw, str):
        raw = raw.encode("utf-8", errors="surrogateescape")
    if not raw.strip():
        raise FolderError(path, f"{what} is empty")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FolderError(path, f"{what} is not UTF-8 text (byte {exc.start})") from None
    try:
        data = json.loads(text)
    except ValueError as exc:
        raise FolderError(path, f"{what} is not valid JSON (truncated or edited?): "
                                f"{getattr(exc, 'msg', exc)} at line {getattr(exc, 'lineno', '?')}"
                          ) from None
    if not isinstance(data, dict):
        raise FolderError(path, f"{what} holds a JSON {type(data).__name__}, not an object")
    return data


def need(path: str | Path, data: dict, key: str, types: tuple[type, ...], what: str) -> object:
    """``data[key]`` if it is one of ``types`` (a bool is no int unless ``bool`` is listed),
    else :class:`FolderError` naming the file, the field and what was expected."""
    v = data.get(key)
    if not isinstance(v, types) or isinstance(v, bool) and bool not in types:
        names = "/".join(t.__name__ for t in types)
        got = "missing" if key not in data else f"a {type(v).__name__}"
        raise FolderError(path, f"{what}: field {key!r} is {got}, expected {names}")
    return v
