"""Reading a case folder's ``case.json`` and ``status.json`` with one error policy.

Why one module: a study folder lives for days on shared disks, where files get truncated,
half-copied, edited by hand or deleted. Every command (``run``, ``status``, ``report``, the Slurm
backend) must then say the same thing about the same damage -- one line naming the file and what
is wrong -- instead of a traceback from one and a silent default from another. The loaders here
either return the parsed content or raise :class:`FolderError` with that line.

The other rule lives here too: a case whose ``status.json`` cannot be read but whose outputs
exist must not be run again from scratch without ``--force``, so nothing finished is thrown
away because one small file broke (:func:`rerun_refusal`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from slitflow.errors import SlitflowError

__all__ = ["FolderError", "CaseFolder", "StatusRead", "read_json_object", "has_finished_outputs",
           "rerun_refusal", "STATES"]

STATES = ("pending", "running", "done", "failed")
_MAX_JSON = 64 << 20  # no case.json or status.json is anywhere near this; refuse bigger files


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
        if path.stat().st_size > _MAX_JSON:
            raise FolderError(path, f"{what} is larger than {_MAX_JSON >> 20} MB")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise FolderError(path, f"{what} is missing") from None
    except IsADirectoryError:
        raise FolderError(path, f"{what} is a folder, not a file") from None
    except OSError as exc:
        raise FolderError(path, f"cannot read {what} ({exc.strerror or exc})") from None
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


def _need(path: Path, data: dict, key: str, types: tuple[type, ...], what: str) -> object:
    v = data.get(key)
    if not isinstance(v, types) or isinstance(v, bool) and bool not in types:
        names = "/".join(t.__name__ for t in types)
        got = "missing" if key not in data else f"a {type(v).__name__}"
        raise FolderError(path, f"{what}: field {key!r} is {got}, expected {names}")
    return v


@dataclass(frozen=True)
class StatusRead:
    """What is known of a case's run state: ``status`` (``None`` if none), or ``problem``."""

    status: dict | None
    problem: str | None = None

    @property
    def missing(self) -> bool:
        return self.status is None and self.problem is None

    @property
    def state(self) -> str:
        """``pending`` (never run), ``unknown`` (unreadable) or the recorded state."""
        if self.problem is not None:
            return "unknown"
        return self.status["state"] if self.status else "pending"


class CaseFolder:
    """One case folder (``docs/case-folder.md``) and typed loaders for its small files."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    @property
    def case_json_path(self) -> Path:
        return self.path / "case.json"

    @property
    def status_path(self) -> Path:
        return self.path / "status.json"

    def case_json(self) -> dict:
        """``case.json`` with the fields the runner relies on checked for type."""
        p = self.case_json_path
        if not self.path.is_dir():
            raise FolderError(self.path, "case folder is missing")
        data = read_json_object(p, "case.json")
        _need(p, data, "id", (str,), "case.json")
        derived = _need(p, data, "derived", (dict,), "case.json")
        _need(p, derived, "timestep", (int, float), "case.json derived")
        steps = _need(p, derived, "steps", (dict,), "case.json derived")
        for k in ("end", "chunk"):
            _need(p, steps, k, (int,), "case.json derived.steps")
        return data

    def status(self) -> dict | None:
        """``status.json``, or ``None`` if the case has none (never run); :class:`FolderError`
        if it exists but cannot be read or has no valid ``state``."""
        p = self.status_path
        if not p.exists() and not p.is_symlink():
            return None
        data = read_json_object(p, "status.json")
        state = data.get("state")
        if state not in STATES:
            raise FolderError(p, f"status.json: field 'state' is {state!r}, expected one of "
                                 f"{', '.join(STATES)}")
        for key, types in (("id", (str,)), ("attempts", (list,))):
            if key in data and not isinstance(data[key], types):
                raise FolderError(p, f"status.json: field {key!r} is a "
                                     f"{type(data[key]).__name__}, expected "
                                     f"{types[0].__name__}")
        for key in ("step", "target_step", "restarts"):
            if data.get(key) is not None and (not isinstance(data[key], int)
                                              or isinstance(data[key], bool)):
                raise FolderError(p, f"status.json: field {key!r} is not an integer")
        for key in ("sim_time", "wall_time_s"):
            if data.get(key) is not None and not isinstance(data[key], int | float):
                raise FolderError(p, f"status.json: field {key!r} is not a number")
        return data

    def read_status(self) -> StatusRead:
        """:meth:`status` without raising: the problem comes back as text."""
        try:
            return StatusRead(self.status())
        except FolderError as exc:
            return StatusRead(None, exc.reason)

    def outputs(self) -> list[Path]:
        """Files a run wrote (dumps, series, passed grains, restart files, LIGGGHTS logs)."""
        found = []
        for sub in ("post", "restart"):
            d = self.path / sub
            if d.is_dir():
                found += [p for p in sorted(d.rglob("*")) if p.is_file()]
        found += sorted(self.path.glob("log.liggghts*")) + sorted(self.path.glob("run.log"))
        return [p for p in found if _size(p) > 0]


def _size(p: Path) -> int:
    try:
        return p.stat().st_size
    except OSError:
        return 0


def has_finished_outputs(case_dir: str | Path) -> bool:
    """True if the case folder holds anything a run wrote (so a fresh start would lose it)."""
    return bool(CaseFolder(case_dir).outputs())


def rerun_refusal(case_dir: str | Path, force: bool = False) -> str | None:
    """Why the case must not be run now, or ``None`` if it may.

    A case whose ``status.json`` is missing or unreadable although the folder holds run output
    may be finished: running it would resume or restart it and overwrite that output. Unless
    ``force`` is given it is refused with a one-line reason that says what to do.
    """
    if force:
        return None
    folder = CaseFolder(case_dir)
    read = folder.read_status()
    if read.status is not None:
        return None
    if not folder.outputs():
        return None
    why = read.problem or "status.json is missing"
    return (f"{folder.path}: {why}, but the folder holds run output; not run again so that "
            f"nothing is lost (repair or delete status.json, or use --force to start it afresh)")
