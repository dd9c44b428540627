"""One runner per study: the lock every backend holds while it decides and starts cases.

``.slitflow-run.lock`` in the study folder is held with ``fcntl.flock``: the kernel releases it
when the process dies, so a killed runner never leaves a stale lock behind. The file holds the
holder's pid, so that the refusal can say who is running the study. A local ``slitflow run``
holds it for the whole run; a Slurm submission holds it while it plans and submits, so the two
never start the same case twice.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

from slitflow.errors import SlitflowError

LOCK = ".slitflow-run.lock"


class StudyLock:
    """Exclusive, non-blocking lock on a study folder."""

    def __init__(self, study_dir: Path):
        self.path = Path(study_dir) / LOCK
        self.fd: int | None = None

    def __enter__(self):
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = os.read(fd, 64).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise SlitflowError(f"{self.path.parent}: another `slitflow run` (pid {pid}) is "
                                f"running this study; wait for it or stop it (lock {self.path})"
                                ) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            os.ftruncate(self.fd, 0)
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None
