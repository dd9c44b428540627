"""The cost of a whole study from per-phase rates and the cases' simulated durations.

A case is modelled as its phases in sequence: ``flow`` from release to the first contact t0,
``impact`` for the first second after it, then ``rest`` (a closed or jammed case: a deposit
behind the barrier) or ``draining`` (grains still passing) until the case ends at ``t_end``.
Each phase costs its measured wall seconds per simulated second (``bench_fullscale.py``, one
window at a time), times the slowdown of running beside a second case that the paired windows
measured; cases run ``jobs`` at a time, packed longest first.
"""

from __future__ import annotations

import heapq
import math

import pandas as pd

IMPACT_SPAN = 1.0  # s after t0 counted at the impact rate


def case_seconds(rates: dict[str, float], t0: float, t_end: float, draining: bool) -> float:
    """Wall seconds of one case from phase rates [wall s / simulated s]."""
    if math.isnan(t0) or t0 >= t_end:
        return t_end * rates["flow"]
    after = t_end - t0
    impact = min(IMPACT_SPAN, after)
    late = "draining" if draining else "rest"
    return t0 * rates["flow"] + impact * rates["impact"] + (after - impact) * rates[late]


def pack(seconds: list[float], jobs: int) -> float:
    """Makespan of running the cases ``jobs`` at a time, longest first."""
    lanes = [0.0] * jobs
    heapq.heapify(lanes)
    for s in sorted(seconds, reverse=True):
        heapq.heappush(lanes, heapq.heappop(lanes) + s)
    return max(lanes)


def paired_slowdown(phases: pd.DataFrame, base: str = "f35") -> dict[str, float]:
    """Per phase, how much slower a case runs beside a second one than alone (``<base>_pair``
    reports half its wall time per case, so the slowdown is twice that over ``<base>``)."""
    rate = {(r.setting, r.phase): r.wall_per_sim_s for r in phases.itertuples()}
    return {ph: 2.0 * rate[(f"{base}_pair", ph)] / rate[(base, ph)]
            for (s, ph) in rate if s == base and (f"{base}_pair", ph) in rate}


def _settled(r) -> bool:
    return str(getattr(r, "closed", "")).lower() == "true" or \
        str(getattr(r, "jammed", "")).lower() == "true"


def project(phases: pd.DataFrame, metrics: pd.DataFrame, jobs: int = 2,
            old_end_time: float | None = None, pending_end_time: float | None = None) -> str:
    """A text table: per setting the projected wall hours of the study in ``metrics``.

    ``phases`` has columns setting, phase, wall_per_sim_s; ``metrics`` one row per case with
    state, t0, t_end, closed and jammed. A finished case costs its phases up to its ``t_end``.
    With ``pending_end_time`` a case that has not finished is charged as draining to that end
    time (an upper bound), with the median t0 of the finished ones. With ``old_end_time`` the
    setting named ``old`` is charged that end time for every case but the closed ones: its
    halt watched all grains at every check, and the passed grains at the end wall and the
    twitching deposit kept it from firing (``docs/performance.md``).
    """
    lines = ["setting  cases  projected wall hours (2 cases at a time on 2 cores)"]
    slow = paired_slowdown(phases)
    done = metrics[metrics["state"] == "done"]
    t0_typ = float(done["t0"].median()) if len(done) else 1.0
    for setting, grp in phases.groupby("setting"):
        if setting.endswith(("_pair", "_np2")):
            continue
        rates = dict(zip(grp["phase"], grp["wall_per_sim_s"], strict=True))
        rates = {k: v * slow.get(k, 1.0) for k, v in rates.items()}
        if not {"flow", "impact", "rest", "draining"} <= set(rates):
            continue
        secs = []
        for r in metrics.itertuples():
            if r.state == "done":
                t0, t_end, draining = float(r.t0), float(r.t_end), not _settled(r)
            elif pending_end_time:
                t0, t_end, draining = t0_typ, pending_end_time, True
            else:
                continue
            closed = str(getattr(r, "closed", "")).lower() == "true"
            if setting == "old" and old_end_time and not closed:
                t_end = max(t_end, old_end_time)
            secs.append(case_seconds(rates, t0, t_end, draining))
        lines.append(f"{setting:16s} {len(secs):5d}  {pack(secs, jobs) / 3600.0:8.2f}")
    return "\n".join(lines)


def measured(metrics: pd.DataFrame, study_dir, jobs: int = 2) -> tuple[float, int]:
    """Makespan [s] of the cases of ``metrics`` that ran, from their ``status.json`` wall
    times in ``study_dir`` (a run folder or an archive), and how many there were."""
    import json
    from pathlib import Path

    secs = []
    for r in metrics.itertuples():
        if r.state != "done":
            continue
        path = Path(study_dir) / r.case / "status.json"
        try:
            secs.append(float(json.loads(path.read_text())["wall_time_s"]))
        except (OSError, ValueError, KeyError):
            continue
    return pack(secs, jobs), len(secs)


def main(argv=None) -> int:
    import argparse

    p = argparse.ArgumentParser(description="Project a study's cost from per-phase rates.")
    p.add_argument("--phases", required=True, help="phases.csv of bench_fullscale.py")
    p.add_argument("--metrics", required=True, help="metrics.csv of the study")
    p.add_argument("--runs", help="run folder of the study, for the measured wall times")
    p.add_argument("--old-end-time", type=float, default=100.0)
    p.add_argument("--end-time", type=float, default=100.0,
                   help="end time charged to an unfinished case")
    args = p.parse_args(argv)
    phases = pd.read_csv(args.phases)
    metrics = pd.read_csv(args.metrics)
    done = metrics[metrics["state"] == "done"]
    print(f"{len(done)} finished cases of {len(metrics)}; the finished cases:")
    print(project(phases, done, old_end_time=args.old_end_time))
    print(f"all {len(metrics)} cases, the unfinished ones draining to {args.end_time:g} s:")
    print(project(phases, metrics, old_end_time=args.old_end_time,
                  pending_end_time=args.end_time))
    if args.runs:
        span, n = measured(done, args.runs)
        print(f"measured: {n} cases, {span / 3600.0:.2f} h as run 2 at a time")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
