"""Reading ``study.json``, the list of cases ``prepare`` wrote (``docs/case-folder.md``).

Every command after ``prepare`` (run, status, report, cancel, the Slurm backend) starts here, so
a folder that is not a prepared study, or whose study.json is empty, truncated, not UTF-8, or
holds the wrong types, gets the same one-line error from all of them (checked here once, so no
command meets a case entry without an ``id`` later).
"""

from __future__ import annotations

from pathlib import Path

from slitflow.errors import SlitflowError


def load_manifest(study_dir: str | Path) -> dict:
    """The parsed ``study.json`` of a study folder; :class:`SlitflowError` if there is none."""
    path = Path(study_dir) / "study.json"
    if not path.is_file():
        raise SlitflowError(f"{study_dir}: not a prepared study (no study.json); "
                        f"run `slitflow prepare` first")
    from slitflow.folders import FolderError, read_json_object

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
        d = c.get("dir", c["id"])
        if not isinstance(d, str) or not d or Path(d).is_absolute() or ".." in Path(d).parts:
            raise SlitflowError(f"{path}: study.json: case {c['id']!r}: 'dir' must be a folder "
                            f"name inside the study, not {d!r}")
        if c["id"] in seen:
            raise SlitflowError(f"{path}: study.json: case id {c['id']!r} appears twice")
        seen.add(c["id"])
    return data
