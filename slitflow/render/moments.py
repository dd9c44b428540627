"""Which dump frames a case's pictures show: the first arrival, the peak load and the end.

The times come from the barrier force series (:func:`slitflow.metrics.core.force_metrics`, the
same t0 and t(F_max^N) the report's metrics give); the picture shows the dump frame nearest to
each, since dumps are written only every ``output.dump_interval`` (0.5 s in the paper preset)
while the series is sampled every few milliseconds. A caption gives both times.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["TITLES", "Moment", "pick_moments", "series_times"]

#: Moment name -> what a caption calls it.
TITLES = {"arrival": "first arrival", "peak": "peak load", "end": "end"}


@dataclass(frozen=True)
class Moment:
    name: str  # a key of TITLES
    target: float  # the time asked for [s] (NaN: none, e.g. no impact)
    step: int  # the dump frame shown
    time: float  # its time [s]

    @property
    def ends_later(self) -> bool:
        """The end of a run that went on after its last dump frame (by 5 ms or more)."""
        return self.name == "end" and self.target - self.time >= 0.005

    def time_text(self) -> str:
        """What the picture says of its time: the frame's, and for the end of a run that went
        on after its last dump, the run's end too."""
        if self.ends_later:
            return f"t = {self.time:.2f} s (last dump; run ended at {self.target:.2f} s)"
        return f"t = {self.time:.2f} s"

    def caption(self) -> str:
        title = TITLES[self.name]
        if self.ends_later:
            return (f"end of the run at t = {self.target:.2f} s (last dump frame "
                    f"t = {self.time:.2f} s)")
        if self.name == "end" or math.isnan(self.target):
            return f"{title}, t = {self.time:.2f} s"
        return (f"{title} (t = {self.target:.3f} s from the force series; "
                f"nearest dump frame t = {self.time:.2f} s)")


def series_times(series, cfg=None) -> tuple[float, float]:
    """(t0, t of F_max^N) [s] of a case's series (a DataFrame of ``post/series.txt``)."""
    from slitflow.metrics import core
    from slitflow.metrics.config import DEFAULT

    if series is None or len(series) == 0:
        return math.nan, math.nan
    fm = core.force_metrics(series["time"].to_numpy(float), series["fx"], series["fy"],
                            series["fz"], series["mx"], series["my"], cfg or DEFAULT)
    return fm.t0, fm.t_peak


def pick_moments(steps: Sequence[int], timestep: float, t0: float, t_peak: float,
                 names: Sequence[str] = ("arrival", "peak", "end"),
                 end_time: float = math.nan) -> list[Moment]:
    """The moments ``names`` among the dump frames ``steps``: the frame nearest to ``t0``, to
    ``t_peak``, and the last frame (whose target is the run's ``end_time``, when known: a run
    ends between two dumps as a rule). A moment whose time is unknown (NaN: the flow never
    reached the barrier) is left out; so is one that falls on the frame the end or an earlier
    moment shows."""
    if len(steps) == 0:
        return []
    s = np.asarray(sorted(steps), np.int64)
    times = s * float(timestep)
    targets = {"arrival": t0, "peak": t_peak, "end": float(end_time)}
    index = {}
    for name in names:
        target = float(targets[name])
        if name == "end":
            index[name] = len(s) - 1
        elif not math.isnan(target):
            index[name] = int(np.argmin(np.abs(times - target)))
    out: list[Moment] = []
    for name in names:
        if name not in index:
            continue
        i = index[name]
        if name != "end" and (any(m.step == int(s[i]) for m in out)
                              or index.get("end") == i):
            continue  # the end, or an earlier moment, shows this frame already
        out.append(Moment(name, float(targets[name]), int(s[i]), float(times[i])))
    return out
