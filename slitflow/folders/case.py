"""A case folder: the one place that knows its layout and reads its ``case.json`` and
``status.json``.

Every module that touches a case folder (prepare, the runner and its resume logic, metrics,
archive, report, status) takes the file names from :class:`CaseFolder` (``docs/case-folder.md``
is the same table in words), and the loaders either return the parsed content or raise
:class:`~slitflow.folders.files.FolderError` with a one-line message.

The other rule lives here too: a case whose ``status.json`` cannot be read but whose outputs
exist must not be run again from scratch without ``--force``, so nothing finished is thrown
away because one small file broke (:func:`rerun_refusal`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from slitflow.folders.derived import Derived, check_runnable
from slitflow.folders.files import FolderError, need, read_json_object

__all__ = ["CASE_FILES", "CaseFolder", "StatusRead", "has_finished_outputs", "rerun_refusal",
           "STATES"]

STATES = ("pending", "running", "done", "failed")

#: Every file of a case folder, relative to it: what ``prepare`` writes (decks, packing,
#: meshes), what the deck writes (``post/``, ``restart/``), what the runner and the report add.
CASE_FILES = {
    "deck": "in.slitflow",
    "resume_deck": "in.resume",
    "case_json": "case.json",
    "status": "status.json",
    "data": "particles.data",
    "barrier": "meshes/barrier.stl",
    "gauge": "meshes/gauge.stl",
    "sink": "meshes/sink.stl",
    "inlet": "meshes/inlet.stl",
    "dump": "post/particles_*.dump",
    "contacts": "post/contacts_*.dump",
    "wall_contacts": "post/wall_contacts_*.dump",
    "wall_forces": "post/wall_forces_*.dump",
    "barrier_contacts": "post/barrier_contacts_*.dump",
    "barrier_mesh": "post/barrier_*.vtk",
    "series": "post/series.txt",
    "passed_particles": "post/passed_particles.txt",
    "settle": "post/settle.txt",
    "inflow": "post/inflow.txt",
    "bed_end": "post/bed_end.dump",
    "restart": "restart/restart_*.bin",
    "final_restart": "restart/final.bin",
    "restart_book": "restart/book.txt",
    "liggghts_log": "log.liggghts",
    "run_log": "run.log",
    "out": "out.txt",
    "case_h5": "case.h5",
    "paraview": "paraview",
    "fields": "fields",
}
#: The folders a run writes into.
OUTPUT_DIRS = ("post", "restart")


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
    """One case folder (``docs/case-folder.md``): the path of each of its files, and typed
    loaders for its small files.

    Parameters
    ----------
    path : path
        The case folder.

    Notes
    -----
    ``folder.file("series")`` is the path of any file named in :data:`CASE_FILES`; the
    common ones are properties as well. Reading through the folder object keeps one error
    policy: a damaged ``case.json`` or ``status.json`` is one line naming the file.

    Examples
    --------
    >>> case = CaseFolder("tests/data/liggghts_case")
    >>> case.case_id, case.file("series").name, len(case.dumps()), case.status()
    ('liggghts_case', 'series.txt', 8, None)
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def __repr__(self) -> str:
        return f"CaseFolder({str(self.path)!r})"

    def __fspath__(self) -> str:
        return str(self.path)

    @property
    def case_id(self) -> str:
        return self.path.name

    def file(self, key: str) -> Path:
        """The path of a file of the folder.

        Parameters
        ----------
        key : str
            A key of :data:`CASE_FILES` (``"series"``, ``"dump"``, ...).

        Returns
        -------
        Path
            The file (a glob pattern for dumps and restart files).
        """
        return self.path / CASE_FILES[key]

    @property
    def case_json_path(self) -> Path:
        return self.file("case_json")

    @property
    def status_path(self) -> Path:
        return self.file("status")

    @property
    def series_path(self) -> Path:
        return self.file("series")

    @property
    def passed_path(self) -> Path:
        return self.file("passed_particles")

    @property
    def restart_book_path(self) -> Path:
        return self.file("restart_book")

    @property
    def final_restart_path(self) -> Path:
        return self.file("final_restart")

    def dumps(self) -> list[Path]:
        """The frame dumps a run wrote.

        Returns
        -------
        list of Path
            ``post/particles_*.dump``, in file-name order.
        """
        return sorted(self.path.glob(CASE_FILES["dump"]))

    def restarts(self) -> list[Path]:
        """The periodic restart files (not ``final.bin``)."""
        return sorted(self.path.glob(CASE_FILES["restart"]))

    def logs(self) -> list[Path]:
        """LIGGGHTS' logs (``log.liggghts`` and the ones kept from earlier attempts)."""
        return sorted(self.path.glob(CASE_FILES["liggghts_log"] + "*"))

    def case_json(self) -> dict:
        """``case.json``, with the fields the runner relies on checked for type.

        Returns
        -------
        dict
            The parsed file.

        Raises
        ------
        FolderError
            The folder or file is missing or unreadable, or ``id``, ``derived.timestep`` or
            ``derived.steps.end``/``chunk`` is missing or of the wrong type.
        """
        p = self.case_json_path
        if not self.path.is_dir():
            raise FolderError(self.path, "case folder is missing")
        data = read_json_object(p, "case.json")
        need(p, data, "id", (str,), "case.json")
        check_runnable(p, need(p, data, "derived", (dict,), "case.json"))
        return data

    def derived(self) -> Derived:
        """What ``prepare`` derived for the case (``case.json: derived``), typed.

        Returns
        -------
        Derived
            The record (:class:`slitflow.folders.Derived`).

        Raises
        ------
        FolderError
            As :meth:`case_json`.
        """
        return Derived.of(self.case_json())

    def parameters(self):
        """The case's resolved parameters, typed.

        Returns
        -------
        Case
            From ``case.json``: its ``parameters`` sections and its ``case`` section
            (:class:`slitflow.study.Case`). A field an older slitflow did not write takes its
            schema default (``Study.from_dict(..., fill_defaults=True)``).

        Raises
        ------
        FolderError
            ``case.json`` is unreadable or has no ``parameters`` or ``case`` table.
        """
        from slitflow.study.typed import Case

        cj = self.case_json()
        params = cj.get("parameters")
        if not isinstance(params, dict) or not isinstance(cj.get("case"), dict):
            raise FolderError(self.case_json_path, "case.json: no 'parameters' or 'case' table")
        return Case.from_dict({**params, "case": cj["case"]}, fill_defaults=True)

    def status(self) -> dict | None:
        """``status.json``: how the case's runs went.

        Returns
        -------
        dict or None
            The parsed file, ``None`` if the case has none (never run).

        Raises
        ------
        FolderError
            It exists but cannot be read, or has no valid ``state``, or a field of the wrong
            type.
        """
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
        for sub in OUTPUT_DIRS:
            d = self.path / sub
            if d.is_dir():
                found += [p for p in sorted(d.rglob("*")) if p.is_file()]
        found += self.logs() + sorted(self.path.glob(CASE_FILES["run_log"]))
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
