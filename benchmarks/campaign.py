"""One queue for the full-scale work of several studies, longest case first, on N lanes.

    python benchmarks/campaign.py QUEUE.toml [--lanes 2] [--dry-run]

QUEUE.toml lists the studies, each with the study file, the run folder and its archive:

    [[study]]
    file = "docs/reproduction/paper.toml"   # or preset = "paper"
    archive = "docs/reproduction/paper"

Every study is prepared once per lane (``runs/campaign/laneK/<name>``: identical decks, since
``prepare`` is deterministic), because a study folder admits one runner at a time. The queue is
every case not yet archived with the current input hash, over all studies, ordered by
:func:`slitflow.runner.cost.longest_first` with the wall times measured in the archives (a
case's own, else those of its cell in any of the queue's archives). Each
lane takes the next case and runs ``slitflow run <lane's folder> --case ID --archive A
--update-archive``, so each case is archived (under the archive's lock) the moment it ends.
Stop with Ctrl-C or SIGTERM: the running cases are interrupted and resume from their restart
file when the queue is started again, on whichever lane takes them: a lane that takes a case
another lane's folder holds further advanced copies that case folder first.
"""

from __future__ import annotations

import argparse
import json
import shutil
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

from slitflow.runner.cost import case_minutes, makespan, measured_minutes, with_work
from slitflow.runner.plan import archived_cases

ROOT = Path(__file__).resolve().parent.parent


def slitflow(*args: str) -> list[str]:
    return [sys.executable, "-m", "slitflow.cli", *args]


def prepare(study: dict, out: Path) -> dict:
    src = ["--preset", study["preset"]] if "preset" in study else [str(ROOT / study["file"])]
    subprocess.run(slitflow("prepare", *src, "--out", str(out)), check=True,
                   stdout=subprocess.DEVNULL)
    return json.loads((out / "study.json").read_text())


def progress(case_dir: Path) -> float:
    """Simulated time [s] a case folder's restart files reach (0 without a status)."""
    try:
        status = json.loads((case_dir / "status.json").read_text())
    except (OSError, ValueError):
        return 0.0
    if status.get("state") == "done" or not any((case_dir / "restart").glob("restart_*.bin")):
        return 0.0
    return float(status.get("sim_time") or 0.0)


def adopt_progress(case_id: str, folders: list[Path], k: int) -> None:
    """Give lane ``k`` the most advanced copy of ``case_id`` among the lanes' folders, so a
    case interrupted on one lane resumes on another (the decks are identical)."""
    reached = {f: progress(f / case_id) for f in folders}
    best = max(folders, key=reached.get)
    if reached[best] <= reached[folders[k]]:
        return
    mine = folders[k] / case_id
    tmp = mine.with_name(mine.name + ".adopt")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(best / case_id, tmp, symlinks=True)
    shutil.rmtree(mine, ignore_errors=True)
    tmp.rename(mine)
    print(f"lane {k}: {case_id} resumes from {best / case_id} (t = {reached[best]:.1f} s)",
          flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("queue", type=Path)
    ap.add_argument("--lanes", type=int, default=2)
    ap.add_argument("--runs", type=Path, default=ROOT / "runs" / "campaign")
    ap.add_argument("--archive-root", type=Path, default=ROOT,
                    help="folder the archive paths are relative to (default: this checkout)")
    ap.add_argument("--by-study", action="store_true",
                    help="take the studies in the queue file's order, longest first within each")
    ap.add_argument("--first", action="append", default=[], metavar="STUDY/CASE",
                    help="start these cases before all others (e.g. one whose measured wall "
                         "time is from an early halt)")
    ap.add_argument("--dry-run", action="store_true")
    args = ap.parse_args()
    studies = tomllib.loads(args.queue.read_text())["study"]
    archives = [args.archive_root / s["archive"] for s in studies]
    # every archive's wall times price the cells of every study (replicates live in several)
    measured_in = {a.name: measured_minutes(a) for a in archives}
    queue = []
    for rank, (s, archive) in enumerate(zip(studies, archives, strict=True)):
        folders = [args.runs / f"lane{k}" / Path(s["archive"]).name for k in range(args.lanes)]
        listing = None
        for f in folders:
            listing = prepare(s, f)
        done = archived_cases(archive) if (archive / "archive.json").exists() else {}
        measured = measured_in[archive.name].with_cells_of(
            {n: m for n, m in measured_in.items() if n != archive.name})
        for c in with_work(listing["cases"], folders[0]):
            if done.get(c["id"]) == c.get("input_hash"):
                continue
            m = case_minutes(c, measured)
            queue.append(dict(c, minutes=m, folders=folders, archive=archive, rank=rank))
    first = set(args.first)
    queue.sort(key=lambda c: (f"{c['archive'].name}/{c['id']}" not in first,
                              c["rank"] if args.by_study else 0, -c["minutes"]))
    for c in queue:
        print(f"queue: {c['archive'].name}/{c['id']} ~{c['minutes']:.1f} min", flush=True)
    print(f"queue: {len(queue)} cases, expected makespan "
          f"{makespan([c['minutes'] for c in queue], args.lanes):.0f} min on {args.lanes} lanes",
          flush=True)
    if args.dry_run:
        return 0

    lock = threading.Lock()
    stop = threading.Event()
    procs: dict[int, subprocess.Popen] = {}

    def lane(k: int) -> None:
        while not stop.is_set():
            with lock:
                if not queue:
                    return
                c = queue.pop(0)
            t0 = time.time()
            adopt_progress(c["id"], c["folders"], k)
            print(f"lane {k}: start {c['archive'].name}/{c['id']}", flush=True)
            p = subprocess.Popen(slitflow("run", str(c["folders"][k]), "--case", c["id"],
                                          "--archive", str(c["archive"]), "--update-archive",
                                          "--jobs", "1", "--plain", "--interval", "600"))
            procs[k] = p
            rc = p.wait()
            print(f"lane {k}: end {c['archive'].name}/{c['id']} rc {rc} after "
                  f"{(time.time() - t0) / 60:.1f} min", flush=True)

    def on_signal(signum, _frame):
        stop.set()
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
    for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(s, on_signal)
    threads = [threading.Thread(target=lane, args=(k,)) for k in range(args.lanes)]
    for t in threads:
        t.start()
        time.sleep(1.0)
    for t in threads:
        t.join()
    return 0


if __name__ == "__main__":
    sys.exit(main())
