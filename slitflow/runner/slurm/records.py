"""The study's ``slurm/`` folder: what was submitted, kept so that it can be read and redone.

``jobs.json`` lists every submission (n, job id, cases, time, options, command); ``cases_<n>.txt``
maps submission n's array indices to case ids and folders. Status, cancel and the next
submission read these, never Slurm's memory alone: the controller forgets finished jobs.
"""

from __future__ import annotations

import json
from pathlib import Path

from slitflow.atomic import atomic_write_text

SUBDIR = "slurm"
JOBS = "jobs.json"


def slurm_dir(study_dir: Path) -> Path:
    return Path(study_dir) / SUBDIR


def read_jobs(study_dir: Path) -> list[dict]:
    """Every recorded submission, oldest first; [] when there is none or the file is damaged."""
    try:
        data = json.loads((slurm_dir(study_dir) / JOBS).read_text())
    except (OSError, ValueError):
        return []
    return data if isinstance(data, list) else []


def write_jobs(study_dir: Path, jobs: list[dict]) -> None:
    atomic_write_text(slurm_dir(study_dir) / JOBS, json.dumps(jobs, indent=2) + "\n")


def cases_table(cases: list[dict]) -> str:
    """``cases_<n>.txt``: array index, case id, case folder, tab-separated, one line per task."""
    return "".join(f"{i}\t{c['id']}\t{c.get('dir', c['id'])}\n" for i, c in enumerate(cases))


def read_cases_table(path: Path) -> dict[int, str]:
    """{array index: case id} of a ``cases_<n>.txt``; {} when it cannot be read."""
    out = {}
    try:
        for line in Path(path).read_text().splitlines():
            parts = line.split("\t")
            if len(parts) >= 2 and parts[0].isdigit():
                out[int(parts[0])] = parts[1]
    except OSError:
        pass
    return out
