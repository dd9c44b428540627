"""``slitflow status``: one table of the run state of every case of a study.

Everything comes from the case folders (``status.json``, which the runner rewrites every few
seconds while a case runs), so the table is the same from any shell or host, with or without
the ``slitflow run`` that started the cases. A ``status.json`` that cannot be read shows as
``unknown`` with the reason, never as ``pending``: a finished case must not look unstarted.
On an archive the rows are the archived states, followed by the done cases that are stale
against what ``prepare`` renders now (:mod:`slitflow.archive.stale`).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from slitflow.folders import CaseFolder, StudyFolder, load_manifest
from slitflow.runner.progress import hms

ENDED = ("done", "failed", "unknown")


def add_parser(sub) -> None:
    p = sub.add_parser("status", help="show the run state of every case of a study",
                       description="Read every case's status.json and print one row per case.")
    p.add_argument("study_dir", type=Path, help="study folder")
    p.add_argument("--json", action="store_true", help="print the statuses as a JSON list")
    p.add_argument("--study", dest="study_file", type=Path, default=None, metavar="FILE",
                   help="on an archive: the study file whose rendering its finished cases "
                        "are checked against (default: DIR/study.toml)")
    p.add_argument("--watch", nargs="?", type=float, const=2.0, default=None, metavar="SECONDS",
                   help="print the table again every SECONDS (default 2) until no case is "
                        "running or queued")
    p.add_argument("--filter", action="append", default=None, metavar="KEY=VALUE",
                   help="only the cases with this parameter, as for run: theta=30, Sr=6, "
                        "closed=true, friction=0.4 (a swept field) ...; repeatable, all must "
                        "hold")
    p.set_defaults(func=run)


def _row(case_dir: Path, case_id: str) -> dict:
    read = CaseFolder(case_dir).read_status()
    if read.problem is not None:
        if not case_dir.is_dir():
            problem = f"{case_dir}: case folder is missing"
        else:
            problem = f"{case_dir / 'status.json'}: {read.problem}"
        return {"id": case_id, "state": "unknown", "reason": "unreadable", "error": problem}
    if read.status is None:
        if CaseFolder(case_dir).outputs():
            return {"id": case_id, "state": "unknown", "reason": "no_status",
                    "error": f"{case_dir / 'status.json'}: status.json is missing but the "
                             "folder holds run output"}
        reason = None if case_dir.is_dir() else "no case folder"
        return {"id": case_id, "state": "pending", "reason": reason}
    return dict(read.status, id=str(read.status.get("id") or case_id))


def _archived_rows(root: Path) -> list[dict]:
    """The states an archive (``slitflow archive``, ``docs/archive.md``) records, case by
    case, with the sim time, wall time and restarts of the status.json archived with each."""
    from slitflow.archive.read import archived_statuses, read_index, read_manifest

    cases = read_index(root)["cases"]
    study = read_manifest(root)
    stored = archived_statuses(root)
    out = []
    for c in study["cases"]:
        entry = cases.get(c["id"])
        entry = entry if isinstance(entry, dict) else {}
        st = {k: v for k, v in stored.get(c["id"], {}).items() if k != "progress"}
        reason = entry.get("reason") or ("status only" if entry else "not archived")
        out.append(dict(st, id=c["id"], state=entry.get("state", "pending"), reason=reason))
    return out


def rows(study_dir: Path) -> list[dict]:
    if StudyFolder(study_dir).file("archive_index").is_file():
        return _archived_rows(Path(study_dir))
    out = [_row(f.path, cid) for cid, f in StudyFolder(study_dir).folders_by_id().items()]
    from slitflow.runner import slurm

    overlay = slurm.status_overlay(study_dir)  # {} without a Slurm call if never submitted
    return [dict(st, state=overlay[st["id"]]["state"], slurm=overlay[st["id"]])
            if st["id"] in overlay and st["state"] != "unknown" else st for st in out]


def stale_text(root: Path, study_file: Path | None) -> str:
    """The finished cases of an archive that ``prepare`` renders otherwise now, with the
    lines that differ (:mod:`slitflow.archive.stale`)."""
    from slitflow.archive.stale import stale_cases
    from slitflow.errors import SlitflowError

    try:
        rep = stale_cases(root, study_file)
    except SlitflowError as exc:
        return f"stale cases not checked: {exc}"
    head = (f"against {rep.study}: {len(rep.stale)} of {rep.checked} done case(s) stale "
            "(run --archive runs them again)")
    return "\n".join([head] + [f"  {c.id}:\n" + "\n".join(f"    {line}" for line in c.lines)
                               for c in rep.stale])


def _sim(st: dict) -> str:
    tgt = st.get("target_step")
    sim = f"{st.get('sim_time') or 0:.3f}"
    if isinstance(tgt, int) and tgt > 0:
        sim += f" ({100.0 * (st.get('step') or 0) / tgt:.0f}%)"
    return sim


def _wall(st: dict) -> float | None:
    wall = st.get("wall_time_s") or 0.0
    prog = st.get("progress") if st.get("state") == "running" else None
    if isinstance(prog, dict) and isinstance(prog.get("run_wall_s"), int | float):
        wall += prog["run_wall_s"]
    return wall


HEADERS = ("case", "state", "reason", "sim time [s]", "wall", "steps/s", "ETA", "restarts")
RIGHT = {3, 4, 5, 6, 7}  # the numbers, right-aligned


def _cells(st: dict) -> list[str]:
    """The cells of one row (without the error, which ends the line)."""
    state, reason = st["state"], st.get("reason") or "-"
    if state == "unknown":
        return [st["id"], state, reason, "-", "-", "-", "-", "-"]
    prog = st.get("progress") if state == "running" else None
    rate = eta = "-"
    if isinstance(prog, dict):
        rate = f"{prog.get('steps_per_s') or 0:.0f}"
        eta = hms(prog.get("eta_s"))
    restarts = st.get("restarts", 0)
    return [st["id"], state, reason, _sim(st), hms(_wall(st)), rate, eta,
            str(restarts if isinstance(restarts, int) else 0)]


def table(sts: list[dict]) -> str:
    """One row per case, every column as wide as its widest cell (long case ids included),
    then the count per state."""
    rows = [list(HEADERS)] + [_cells(st) for st in sts]
    errors = ["error"] + [st.get("error") or "" for st in sts]
    widths = [max(len(r[k]) for r in rows) for k in range(len(HEADERS))]
    lines = []
    for r, err in zip(rows, errors, strict=True):
        cells = [v.rjust(w) if k in RIGHT else v.ljust(w)
                 for k, (v, w) in enumerate(zip(r, widths, strict=True))]
        lines.append((" ".join(cells) + (f"  {err}" if err else "")).rstrip())
    counts: dict[str, int] = {}
    for st in sts:
        counts[st["state"]] = counts.get(st["state"], 0) + 1
    lines.append(", ".join(f"{v} {k}" for k, v in sorted(counts.items())) or "no case")
    return "\n".join(lines)


def selected(study_dir: Path, filters: list[str] | None) -> set[str] | None:
    """The ids of the cases matching every ``--filter`` (as ``run --filter``), None for all."""
    if not filters:
        return None
    from slitflow.runner.plan import select_cases

    if StudyFolder(study_dir).file("archive_index").is_file():
        from slitflow.archive.read import read_manifest

        manifest = read_manifest(Path(study_dir))
    else:
        manifest = load_manifest(study_dir)
    return {c["id"] for c in select_cases(manifest, None, filters)}


def run(args: argparse.Namespace) -> int:
    watch = getattr(args, "watch", None)
    if watch is not None and not watch > 0:
        from slitflow.errors import SlitflowError

        raise SlitflowError(f"--watch must be a positive number of seconds, not {watch}")
    stale = None
    wanted = selected(args.study_dir, getattr(args, "filter", None))
    while True:
        sts = rows(args.study_dir)
        if wanted is not None:
            sts = [st for st in sts if st["id"] in wanted]
        archive = StudyFolder(args.study_dir).file("archive_index").is_file()
        if archive and stale is None and not args.json:
            stale = stale_text(args.study_dir, getattr(args, "study_file", None))
        if args.json:
            print(json.dumps(sts, indent=2), flush=True)
        else:
            if watch is not None and sys.stdout.isatty():
                print("\033[H\033[J", end="")
            print(table(sts) + (f"\n{stale}" if stale else ""), flush=True)
        if watch is None or all(st["state"] in ENDED for st in sts):
            return 0
        queued = any(isinstance(st.get("slurm"), dict) and st["state"] in ("pending", "queued")
                     for st in sts)
        if not any(_live(st) for st in sts) and not queued and \
                not _runner_active(args.study_dir):
            return 0
        time.sleep(watch)
        if not sys.stdout.isatty():
            print(flush=True)


def _live(st: dict) -> bool:
    """A ``running`` case whose process still exists (as far as this host can tell)."""
    import os
    import socket

    if st.get("state") != "running":
        return False
    pid = st.get("pid")
    if st.get("host") == socket.gethostname() and isinstance(pid, int) and pid > 0:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except OSError:
            return True
    return True


def _runner_active(study_dir: Path) -> bool:
    """True while a ``slitflow run`` holds the study's lock (its queued cases have no status
    yet, so only the lock tells that more will start)."""
    import fcntl
    import os

    try:
        fd = os.open(StudyFolder(study_dir).file("run_lock"), os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        os.close(fd)  # closing drops a lock we may have taken
    return False
