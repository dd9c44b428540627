"""Reading ``study.json``, the list of cases ``prepare`` wrote (``docs/case-folder.md``).

Every command after ``prepare`` (run, status, report, cancel, the Slurm backend) starts here, so
a folder that is not a prepared study gets the same one-line error from all of them.
"""

from __future__ import annotations

import json
from pathlib import Path

from slitflow.errors import UserError


def load_manifest(study_dir: str | Path) -> dict:
    """The parsed ``study.json`` of a study folder; :class:`UserError` if there is none."""
    path = Path(study_dir) / "study.json"
    if not path.is_file():
        raise UserError(f"{study_dir}: not a prepared study (no study.json); "
                        f"run `slitflow prepare` first")
    try:
        data = json.loads(path.read_text())
        if not isinstance(data.get("cases"), list):
            raise ValueError("no list of cases")
    except (ValueError, AttributeError) as exc:
        raise UserError(f"{path}: unreadable ({exc})") from None
    return data
