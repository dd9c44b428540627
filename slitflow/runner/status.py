"""A case's ``status.json``: the one machine-readable record of where its run stands.

Every writer replaces the file atomically (temp file in the same folder + ``os.replace``), so a
reader (``slitflow status``, the Slurm backend, a report) never sees half a file, even when the
runner is killed mid-write.
"""

from __future__ import annotations

import json
import socket
from datetime import UTC, datetime
from pathlib import Path

from slitflow.atomic import atomic_write_text
from slitflow.folders.case import CASE_FILES

STATUS = CASE_FILES["status"]
STATES = ("pending", "running", "done", "failed")


def now() -> str:
    """ISO 8601 UTC timestamp, seconds resolution."""
    return datetime.now(UTC).replace(microsecond=0).isoformat()


def new_status(case_id: str) -> dict:
    """The status of a case that has never run."""
    return {
        "id": case_id, "state": "pending", "reason": None, "started": None, "finished": None,
        "wall_time_s": 0.0, "exit_code": None, "error": None, "sim_time": 0.0, "step": 0,
        "target_step": None, "restarts": 0, "np": 1, "host": socket.gethostname(),
        "attempts": [],
    }


def read_status(case_dir: Path) -> dict | None:
    """The case's status, or None when it has none (never run) or it is unreadable.

    Callers that must tell the two apart (``slitflow status``, ``run``'s refusal to overwrite
    a finished case) use :meth:`slitflow.folders.CaseFolder.read_status` instead.
    """
    from slitflow.folders import CaseFolder

    return CaseFolder(case_dir).read_status().status


def write_status(case_dir: Path, status: dict) -> None:
    atomic_write_text(Path(case_dir) / STATUS, json.dumps(status, indent=2) + "\n")
