"""``slitflow status``: one table of the run state of every case of a study."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from slitflow.runner.progress import hms
from slitflow.runner.status import read_status
from slitflow.study.manifest import load_manifest


def add_parser(sub) -> None:
    p = sub.add_parser("status", help="show the run state of every case of a study",
                       description="Read every case's status.json and print one row per case.")
    p.add_argument("study_dir", type=Path, help="study folder")
    p.add_argument("--json", action="store_true", help="print the statuses as a JSON list")
    p.set_defaults(func=run)


def rows(study_dir: Path) -> list[dict]:
    study = load_manifest(study_dir)
    out = []
    for c in study.get("cases", []):
        st = read_status(Path(study_dir) / c.get("dir", c["id"])) or {
            "id": c["id"], "state": "pending", "reason": None}
        out.append(st)
    from slitflow.runner import slurm

    overlay = slurm.status_overlay(study_dir)  # {} without a Slurm call if never submitted
    return [dict(st, state=overlay[st["id"]]["state"], slurm=overlay[st["id"]])
            if st["id"] in overlay else st for st in out]


def run(args: argparse.Namespace) -> int:
    sts = rows(args.study_dir)
    if args.json:
        print(json.dumps(sts, indent=2))
        return 0
    print(f"{'case':24s} {'state':10s} {'reason':12s} {'sim time [s]':>16s} {'wall':>8s} "
          f"{'restarts':>8s}  error")
    for st in sts:
        tgt = st.get("target_step")
        sim = f"{st.get('sim_time') or 0:.3f}"
        if tgt:
            sim += f" ({100.0 * (st.get('step') or 0) / tgt:.0f}%)"
        print(f"{st['id']:24s} {st['state']:10s} {st.get('reason') or '-':12s} {sim:>16s} "
              f"{hms(st.get('wall_time_s')):>8s} {st.get('restarts', 0):>8d}  "
              f"{st.get('error') or ''}")
    counts: dict[str, int] = {}
    for st in sts:
        counts[st["state"]] = counts.get(st["state"], 0) + 1
    print(", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
    return 0
