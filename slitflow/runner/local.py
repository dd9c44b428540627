"""The local backend: run the selected cases of a study on this machine, ``jobs`` at a time.

Each worker is a thread supervising one LIGGGHTS process (its own process group) through
:func:`slitflow.runner.case_runner.run_case`; the computing is done by LIGGGHTS, so threads cost
nothing and a signal reaches one place: SIGTERM/SIGINT set one stop event, every worker kills
its LIGGGHTS group and records its case as ``pending``/``interrupted`` for the next run.

A study is run by one runner at a time: ``.slitflow-run.lock`` in the study folder is held with
``fcntl.flock`` (released by the kernel when the process dies, so a killed runner never leaves a
stale lock) and holds the runner's pid for the refusal message.
"""

from __future__ import annotations

import fcntl
import os
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.folders import rerun_refusal
from slitflow.runner.case_runner import run_case
from slitflow.runner.status import read_status

LOCK = ".slitflow-run.lock"
# --filter keys -> study.json case fields
ALIASES = {"theta": "slope", "sr": "slit_over_r", "s_r": "slit_over_r", "s": "slit_width",
           "rep": "replicate"}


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


def _match(case: dict, key: str, want: str) -> bool:
    field = ALIASES.get(key.lower(), key)
    if field not in case:
        raise SlitflowError(f"--filter {key}: unknown key; use one of "
                        f"{', '.join(sorted(set(case) - {'dir', 'input_hash'}))} or theta, Sr")
    have = case[field]
    if isinstance(have, bool):
        return str(have).lower() == want.lower() or want == str(int(have))
    if isinstance(have, int | float):
        try:
            return abs(float(have) - float(want)) <= 1e-9 * max(1.0, abs(float(have)))
        except ValueError:
            raise SlitflowError(f"--filter {key}={want}: not a number") from None
    return str(have) == want


def select_cases(study: dict, ids: list[str] | None, filters: list[str] | None) -> list[dict]:
    cases = study.get("cases", [])
    if ids:
        known = {c["id"] for c in cases}
        unknown = [i for i in ids if i not in known]
        if unknown:
            raise SlitflowError(f"--case {', '.join(unknown)}: no such case "
                            f"(known: {', '.join(sorted(known))})")
        cases = [c for c in cases if c["id"] in ids]
    for f in filters or []:
        if "=" not in f:
            raise SlitflowError(f"--filter {f}: expected KEY=VALUE, e.g. theta=30")
        key, want = f.split("=", 1)
        cases = [c for c in cases if _match(c, key.strip(), want.strip())]
    return cases


def archived_cases(archive_dir: Path | None) -> dict[str, str]:
    """{case id: input hash} of the cases an archive (``slitflow archive``) holds as done."""
    if archive_dir is None:
        return {}
    from slitflow.archive.read import archived_done
    return archived_done(archive_dir)


def plan(study_dir: Path, cases: list[dict], retry_failed: bool, force: bool,
         archived: dict[str, str] | None = None):
    """Split ``cases`` into (to run, skipped with the reason). A case in ``archived`` (done in
    an archive, with the same input hash as here) is skipped as ``archived``, even with
    ``force``: its results exist; run it here without ``--archive`` to redo it. A case whose
    status is unreadable while its folder holds output is refused (skipped as ``unknown``)
    unless ``force``: it may be finished, and running it would overwrite that output."""
    todo, skipped = [], []
    archived = archived or {}
    for c in cases:
        if c["id"] in archived and archived[c["id"]] == (c.get("input_hash") or ""):
            skipped.append((c, "archived"))
            continue
        case_dir = Path(study_dir) / c.get("dir", c["id"])
        why = rerun_refusal(case_dir, force)
        if why:
            print(f"refused: {why}", file=sys.stderr)
            skipped.append((c, "unknown"))
            continue
        st = read_status(case_dir)
        state = st["state"] if st else "pending"
        if force or state in ("pending", "running") or (state == "failed" and retry_failed):
            todo.append(c)
        else:
            skipped.append((c, state))
    return todo, skipped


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
