"""The measured cost of a campaign, case by case, from its archives alone.

    python benchmarks/campaign_times.py docs/reproduction/campaign.toml [--current] [--md]

For every case an archive of the queue file holds as done: its wall time, simulated time and
steps per second as the runner recorded them (``status_json`` of the case file: the attempts,
fresh or resumed from a restart file), whether it carries the deck ``prepare`` renders now
(``--current`` keeps only those), and per study the total. ``--md`` prints Markdown tables
(``docs/performance.md``). A resumed case's wall time is that of its attempts recorded in the
archive; an attempt of an earlier run folder that was not carried over is not in it, which is
why such a case is marked.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import tomllib
from pathlib import Path

from slitflow.archive.layout import read_attrs
from slitflow.archive.read import ArchiveError, case_path, read_index

sys.path.insert(0, str(Path(__file__).resolve().parent))
from makespan_replay import ROOT, listing  # noqa: E402


def case_rows(archive: Path, current: dict[str, str]) -> list[dict]:
    rows = []
    for cid in sorted(read_index(archive)["cases"]):
        try:
            a = read_attrs(case_path(archive, cid))
            st = json.loads(a.get("status_json") or "{}")
        except (OSError, ValueError, ArchiveError):
            continue
        if a.get("state") != "done" or not isinstance(st, dict):
            continue
        attempts = st.get("attempts") or []
        wall = float(st.get("wall_time_s") or 0.0)
        steps = sum(int(t.get("to_step") or 0) - int(t.get("from_step") or 0) for t in attempts)
        resumed = any(t.get("mode") == "resume" for t in attempts) or int(
            st.get("restarts") or 0) > 0
        rows.append(dict(
            study=archive.name, case=cid, current=current.get(cid) == a.get("input_hash"),
            mode="resumed" if resumed else "fresh", wall_min=wall / 60.0,
            sim_s=float(st.get("sim_time") or 0.0), reason=st.get("reason"),
            steps_per_s=(steps or int(st.get("step") or 0)) / wall if wall > 0 else 0.0,
            started=st.get("started"), finished=st.get("finished")))
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("queue", type=Path)
    ap.add_argument("--current", action="store_true", help="only cases with main's deck")
    ap.add_argument("--md", action="store_true", help="Markdown tables")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in tomllib.loads(args.queue.read_text())["study"]:
            archive = ROOT / s["archive"]
            if not (archive / "archive.json").is_file():
                continue
            now = {c["id"]: c["input_hash"] for c in listing(s, Path(tmp))["cases"]}
            rows += [r for r in case_rows(archive, now) if r["current"] or not args.current]
    studies: dict[str, list[dict]] = {}
    for r in rows:
        studies.setdefault(r["study"], []).append(r)
    if not args.md:
        print(json.dumps(rows, indent=1))
        return 0
    print("| study/case | deck | run | stop | simulated [s] | wall [min] | steps/s |")
    print("|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["study"], -r["wall_min"])):
        print(f"| {r['study']}/{r['case']} | {'main' if r['current'] else 'earlier'} | "
              f"{r['mode']} | {r['reason']} | {r['sim_s']:.1f} | {r['wall_min']:.1f} | "
              f"{r['steps_per_s']:.0f} |")
    print()
    print("| study | cases | case time [min] | longest [min] | resumed |")
    print("|---|---|---|---|---|")
    for name, rs in studies.items():
        print(f"| {name} | {len(rs)} | {sum(r['wall_min'] for r in rs):.0f} | "
              f"{max(r['wall_min'] for r in rs):.1f} | "
              f"{sum(r['mode'] == 'resumed' for r in rs)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
