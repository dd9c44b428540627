"""The local backend: run the selected cases of a study on this machine, ``jobs`` at a time.

Each worker is a thread supervising one LIGGGHTS process (its own process group) through
:func:`slitflow.runner.case_runner.run_case`; the computing is done by LIGGGHTS, so threads cost
nothing and a signal reaches one place: SIGTERM/SIGINT set one stop event, every worker kills
its LIGGGHTS group and records its case as ``pending``/``interrupted`` for the next run.

The study is locked (:mod:`.lock`) and its cases planned (:mod:`.plan`) as for every backend.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from slitflow.runner.case_runner import run_case
from slitflow.runner.status import read_status


def run_pool(study_dir: Path, cases: list[dict], jobs: int, np: int = 1,
             timeout: float | None = None, force: bool = False, progress=None,
             stop: threading.Event | None = None) -> list[dict]:
    """Run ``cases`` ``jobs`` at a time; returns their final statuses (in ``cases`` order)."""
    stop = stop or threading.Event()

    def one(c):
        if stop.is_set():
            return read_status(Path(study_dir) / c.get("dir", c["id"])) or {
                "id": c["id"], "state": "pending", "reason": "interrupted"}
        if progress:
            progress({"id": c["id"], "state": "running", "step": 0})
        return run_case(Path(study_dir) / c.get("dir", c["id"]), np=np, timeout=timeout,
                        progress_cb=progress, stop=stop, fresh=force)

    with ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        return list(ex.map(one, cases))
