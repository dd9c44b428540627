"""A study folder: ``study.json`` (the list of cases ``prepare`` wrote), its case folders and the
files the later stages add (``docs/case-folder.md``).

Every command after ``prepare`` (run, status, report, cancel, the Slurm backend) starts here, so
a folder that is not a prepared study, or whose study.json is empty, truncated, not UTF-8, or
holds the wrong types, gets the same one-line error from all of them (checked here once, so no
command meets a case entry without an ``id`` later).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.folders.case import CaseFolder
from slitflow.folders.files import FolderError, read_json_object

#: The files of a study folder, relative to it.
STUDY_FILES = {
    "study_json": "study.json",
    "study_toml": "study.toml",
    "metrics_csv": "metrics.csv",
    "metrics_h5": "metrics.h5",
    "replicates_csv": "replicates.csv",
    "report_md": "report.md",
    "report_html": "report.html",
    "figures": "figures",
    "pictures": "pictures",
    "run_lock": ".slitflow-run.lock",
    "archive_index": "archive.json",
    "slurm": "slurm",
}


def _dir_of(entry: Mapping) -> str:
    """The folder of a ``study.json`` case entry, relative to the study: its ``dir``, else its
    ``id`` (the one place that rule is written)."""
    return entry.get("dir", entry["id"])


def load_manifest(study_dir: str | Path) -> dict:
    """The parsed ``study.json`` of a study folder; :class:`SlitflowError` if there is none."""
    path = Path(study_dir) / STUDY_FILES["study_json"]
    if not path.is_file():
        raise SlitflowError(f"{study_dir}: not a prepared study (no study.json); "
                            f"run `slitflow prepare` first")
    try:
        data = read_json_object(path, "study.json")
    except FolderError as exc:
        raise SlitflowError(f"{exc}; run `slitflow prepare` again to rewrite it") from None
    cases = data.get("cases")
    if not isinstance(cases, list):
        raise SlitflowError(f"{path}: study.json: field 'cases' is "
                            f"{'missing' if 'cases' not in data else 'a ' + type(cases).__name__}, "
                            f"expected a list; run `slitflow prepare` again to rewrite it")
    seen: set[str] = set()
    for k, c in enumerate(cases):
        if not isinstance(c, dict) or not isinstance(c.get("id"), str) or not c["id"]:
            raise SlitflowError(f"{path}: study.json: case {k + 1} has no 'id' string; "
                                f"run `slitflow prepare` again to rewrite it")
        d = _dir_of(c)
        if not isinstance(d, str) or not d or Path(d).is_absolute() or ".." in Path(d).parts:
            raise SlitflowError(f"{path}: study.json: case {c['id']!r}: 'dir' must be a folder "
                                f"name inside the study, not {d!r}")
        if c["id"] in seen:
            raise SlitflowError(f"{path}: study.json: case id {c['id']!r} appears twice")
        seen.add(c["id"])
    return data


class StudyFolder:
    """One study folder: the path of each of its files, its ``study.json`` (read once,
    checked by :func:`load_manifest`) and a :class:`CaseFolder` per case.

    Parameters
    ----------
    path : path
        The study folder (``slitflow prepare --out``) or an archive.

    Notes
    -----
    Every command after ``prepare`` starts here, so a folder that is not a study gets the
    same one-line error from all of them; it is also the one place that finds a case's
    folder from its ``study.json`` entry (:meth:`folder`).

    Examples
    --------
    >>> sf = StudyFolder("docs/reproduction/multislit_sp05")
    >>> sf.case_ids()
    ['theta30_Sr3', 'theta30_Sr4', 'theta40_Sr3', 'theta40_Sr4']
    >>> sf.case("theta30_Sr3").path.name
    'theta30_Sr3'
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._manifest: dict | None = None

    def __repr__(self) -> str:
        return f"StudyFolder({str(self.path)!r})"

    def __fspath__(self) -> str:
        return str(self.path)

    def file(self, key: str) -> Path:
        """The path of the file ``key`` of :data:`STUDY_FILES`."""
        return self.path / STUDY_FILES[key]

    @property
    def manifest(self) -> dict:
        """``study.json``, checked; :class:`SlitflowError` if the folder is not a study."""
        if self._manifest is None:
            self._manifest = load_manifest(self.path)
        return self._manifest

    @property
    def name(self) -> str:
        return str(self.manifest.get("name", self.path.name))

    def case_ids(self) -> list[str]:
        return [c["id"] for c in self.manifest["cases"]]

    def case_entries(self) -> list[dict]:
        """The case entries of ``study.json`` (``id``, ``dir`` and the swept parameters)."""
        return list(self.manifest["cases"])

    def case(self, case_id: str) -> CaseFolder:
        """The folder of one case.

        Parameters
        ----------
        case_id : str
            A case id of ``study.json``.

        Returns
        -------
        CaseFolder
            Its folder (its ``dir`` in ``study.json``, else its id, under the study).

        Raises
        ------
        SlitflowError
            The study has no such case.
        """
        for c in self.manifest["cases"]:
            if c["id"] == case_id:
                return self.folder(c)
        raise SlitflowError(f"{self.path}: no case {case_id!r} in study.json")

    def cases(self) -> list[CaseFolder]:
        """The folders of every case.

        Returns
        -------
        list of CaseFolder
            One per case of ``study.json``, in its order.
        """
        return [self.folder(c) for c in self.manifest["cases"]]

    def folder(self, entry: Mapping) -> CaseFolder:
        """The folder of a case entry of ``study.json`` (a mapping with ``id`` and perhaps
        ``dir``), whether or not the study lists it."""
        return CaseFolder(self.path / _dir_of(entry))

    def folders_by_id(self) -> dict[str, CaseFolder]:
        """Case id -> :class:`CaseFolder`, in ``study.json`` order."""
        return {c["id"]: self.folder(c) for c in self.manifest["cases"]}

    def case_dir_names(self) -> dict[str, str]:
        """Case id -> its folder's path relative to the study, in ``study.json`` order."""
        return {c["id"]: _dir_of(c) for c in self.manifest["cases"]}
