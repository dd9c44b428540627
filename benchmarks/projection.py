"""The cost of a whole study from per-phase rates and the cases' simulated durations.

A case is modelled as its phases in sequence: ``flow`` from release to the first contact t0,
``impact`` for the first second after it, then ``rest`` (a closed or jammed case: a deposit
behind the barrier) or ``draining`` (grains still passing) until the case ends at ``t_end``.
Each phase costs its measured wall seconds per simulated second (``bench_fullscale.py``);
cases run ``jobs`` at a time on as many cores, so the study's wall time is the sum over cases
divided by ``jobs``, rounded up to whole batches by the longest-first packing below.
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


def project(phases: pd.DataFrame, metrics: pd.DataFrame, jobs: int = 2,
            old_end_time: float | None = None) -> str:
    """A text table: per setting the projected wall hours of the study in ``metrics``.

    ``phases`` has columns setting, phase, wall_per_sim_s; ``metrics`` one row per case with
    t0, t_end, closed and jammed. With ``old_end_time`` the setting named ``old`` is charged
    that end time for every case that was not jammed or closed (the halt on all grains never
    fires while passed grains move at the end wall).
    """
    lines = ["setting  cases  projected wall hours (2 cases at a time on 2 cores)"]
    for setting, grp in phases.groupby("setting"):
        rates = dict(zip(grp["phase"], grp["wall_per_sim_s"], strict=True))
        if not {"flow", "impact", "rest", "draining"} <= set(rates):
            continue
        secs = []
        for r in metrics.itertuples():
            settled = bool(r.closed) or bool(getattr(r, "jammed", False) is True)
            t_end = float(r.t_end)
            if setting == "old" and old_end_time and not settled:
                t_end = old_end_time
            secs.append(case_seconds(rates, float(r.t0), t_end, not settled))
        lines.append(f"{setting:16s} {len(secs):5d}  {pack(secs, jobs) / 3600.0:8.2f}")
    return "\n".join(lines)
