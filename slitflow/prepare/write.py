"""``slitflow prepare``: a resolved study becomes a study folder with one folder per case.

Nothing is written until every case has been built in memory, so a bad study leaves the disk
untouched. Each case folder is written under a temporary name and renamed into place, so an
interrupted ``prepare`` never leaves a half-written case. Re-running ``prepare`` is idempotent:
a case whose inputs hash the same as on disk is left alone (with its run results); a case whose
inputs changed is refused unless ``force``.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from slitflow import __version__
from slitflow.atomic import atomic_write_bytes, replace_folder
from slitflow.folders import OUTPUT_DIRS, STUDY_FILES, CaseFolder, FolderError, read_json_object
from slitflow.prepare.case import CaseFiles, build_case, json_bytes
from slitflow.study.axes import study_axes
from slitflow.study.load import StudyError
from slitflow.study.sweep import expand
from slitflow.study.toml_out import study_to_toml

STUDY_JSON = STUDY_FILES["study_json"]
STUDY_TOML = STUDY_FILES["study_toml"]


@dataclass
class PrepareResult:
    """What :func:`prepare` did.

    Attributes
    ----------
    out : Path
        The study folder.
    written, unchanged, replaced : list of str
        Case ids written anew, left as they were (same input hash), and replaced.
    cases : list of CaseFiles
        Every case's files in memory (:class:`slitflow.prepare.case.CaseFiles`).

    Examples
    --------
    >>> PrepareResult(Path("runs/s")).written
    []
    """

    out: Path
    written: list[str] = field(default_factory=list)
    unchanged: list[str] = field(default_factory=list)
    replaced: list[str] = field(default_factory=list)
    cases: list[CaseFiles] = field(default_factory=list)


def _existing_hash(case_dir: Path) -> str | None:
    """The input hash of the case already in ``case_dir``, or None if it has no readable one."""
    try:
        value = read_json_object(CaseFolder(case_dir).case_json_path, "case.json")["input_hash"]
    except (FolderError, KeyError):
        return None
    return value if isinstance(value, str) else None


def study_manifest(study: dict, cases: list[CaseFiles]) -> dict:
    out = {
        "name": study["study"]["name"],
        "description": study["study"]["description"],
        "slitflow_version": __version__,
        "cases": [
            dict(cf.manifest["case"], dir=cf.case_id, input_hash=cf.manifest["input_hash"])
            for cf in cases
        ],
    }
    axes = study_axes(study)
    if axes:  # the sweep.fields axes: what the report groups and plots by
        out["axes"] = [a.to_json() for a in axes]
    return out


def prepare(study: dict, out: Path, force: bool = False, dry_run: bool = False) -> PrepareResult:
    """Build every case in memory, then write the study folder (unless ``dry_run``).

    Parameters
    ----------
    study : dict
        A resolved study (:func:`slitflow.study.load_study`).
    out : path
        The study folder to write (created if missing).
    force : bool
        Replace case folders whose inputs changed even when they hold run output.
    dry_run : bool
        Build and check every case, write nothing.

    Returns
    -------
    PrepareResult
        The folder, the cases written, unchanged and replaced, and each case's files.

    Notes
    -----
    Every case is built and hashed before anything is written, so a study that fails to build
    leaves no half-written folder; a case whose input hash is what is on disk is left alone
    (its run output stays valid).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from slitflow.study import load_study
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     res = prepare(load_study(preset="smoke"), Path(tmp) / "smoke", dry_run=True)
    >>> [cf.case_id for cf in res.cases], res.written
    (['theta40_closed', 'theta40_Sr4'], ['theta40_closed', 'theta40_Sr4'])
    """
    cases = [build_case(c) for c in expand(study)]
    result = PrepareResult(out=out, cases=cases)
    conflicts = []
    for cf in cases:
        old = _existing_hash(out / cf.case_id)
        if old is None and (out / cf.case_id).exists() and any((out / cf.case_id).iterdir()):
            conflicts.append(f"{cf.case_id}: folder exists but holds no valid case.json")
        elif old is None:
            result.written.append(cf.case_id)
        elif old in (cf.manifest["input_hash"], cf.legacy_digest()):
            # the legacy form: a folder prepared before the decks were hashed normalized
            result.unchanged.append(cf.case_id)
        else:
            conflicts.append(f"{cf.case_id}: inputs changed since the last prepare")
            result.replaced.append(cf.case_id)
    if conflicts and not force:
        raise StudyError([f"{c}; use --force to replace it (its results are discarded)"
                          for c in conflicts], str(out))
    if dry_run:
        return result
    out.mkdir(parents=True, exist_ok=True)
    for cf in cases:
        if cf.case_id in result.unchanged:
            continue
        _write_case(out, cf)
    atomic_write_bytes(out / STUDY_TOML, study_to_toml(study).encode())
    atomic_write_bytes(out / STUDY_JSON, json_bytes(study_manifest(study, cases)))
    return result


def _write_case(out: Path, cf: CaseFiles) -> None:
    """Write one case folder under a temporary name, then swap it into place."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{cf.case_id}.", dir=out))
    try:
        for name, data in cf.files.items():
            p = tmp / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        for sub in OUTPUT_DIRS:
            (tmp / sub).mkdir(exist_ok=True)
        replace_folder(tmp, out / cf.case_id)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
