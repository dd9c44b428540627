"""What the write-ups quote from a case file beyond its metrics row.

``metrics.csv`` holds one number per metric and case; the prose of a finding often needs the
course of a run instead: how much had passed by 10 s or 40 s, when the last grain passed, when
each interval of the arch halted, where the deposit rests, how long the case took and in how
many attempts. These functions read that from the case file of an archive
(``docs/archive.md``: ``/series``, ``/passed``, ``/frames``, ``/final`` and the
``status_json`` and ``case_json`` attributes), each dataset decoded as the archive codes it,
so that the number printed is the archive's. Only the datasets a sentence needs are read,
once per process.

Times are simulation times from release (t = 0), as the series store them; masses are
percentages of the case's released mass (``derived.released_mass`` of its case.json), the
unit of ``pct_not_retained``.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import h5py
import numpy as np

from slitflow.archive.layout import decode_column, read_attrs
from slitflow.folders import Derived
from slitflow.metrics import core
from slitflow.metrics.config import DEFAULT
from slitflow.writeup.sources import Folder, SourceError


def _path(folder: Folder, case: str) -> str:
    return str(folder.path / "cases" / f"{case}.h5")


def _exists(path: str) -> None:
    if not Path(path).is_file():
        raise SourceError(f"{path}: no such case file (asked by a write-up template)")


@lru_cache(maxsize=4096)
def _column(path: str, group: str, name: str) -> np.ndarray | None:
    """One dataset of a case file, decoded (:func:`slitflow.archive.layout.decode_column`:
    delta coding and quantum undone); None when the file has no such group or dataset."""
    _exists(path)
    with h5py.File(path, "r") as h5:
        if group not in h5 or name not in h5[group]:
            return None
        return decode_column(h5[group][name])


def column(folder: Folder, case: str, group: str, name: str) -> np.ndarray:
    """Dataset ``group/name`` of the case's file, decoded; an error naming the file when the
    file or the dataset is missing."""
    v = _column(_path(folder, case), group, name)
    if v is None:
        raise SourceError(f"{folder.label}/cases/{case}.h5: no {group}/{name}")
    return np.asarray(v)



@lru_cache(maxsize=512)
def _attrs(path: str) -> tuple[dict, dict]:
    """(status.json, case.json) of a case file, from its attributes alone."""
    _exists(path)
    try:
        a = read_attrs(Path(path))
        status = json.loads(a["status_json"]) if a.get("status_json") else {}
        return status, json.loads(a["case_json"])
    except (OSError, ValueError, KeyError) as exc:
        raise SourceError(f"{path}: unreadable case attributes ({exc})") from None


def case_json(folder: Folder, case: str) -> dict:
    """The case's case.json as archived (parameters, derived values)."""
    return _attrs(_path(folder, case))[1]


def released_mass(folder: Folder, case: str) -> float:
    """The released mass [kg] of the case (its case.json)."""
    return float(Derived.of(case_json(folder, case)).released_mass)


def grain_mass(folder: Folder, case: str) -> float:
    """The mass of one grain [kg] (``derived.grain_mass``; the only size of a monodisperse
    case)."""
    return float(Derived.of(case_json(folder, case)).grain_mass)


def end_time(folder: Folder, case: str) -> float:
    """The last series time of the run [s]."""
    return float(column(folder, case, "series", "time")[-1])


def passed_pct_at(folder: Folder, case: str, time: float) -> float:
    """Percentage of the released mass past the gauge at simulation time ``time`` [s]: the
    series' ``passed_mass`` at its last row not after ``time`` (the run's last row when the
    run ended earlier)."""
    t = column(folder, case, "series", "time").astype(float)
    k = int(np.searchsorted(t, time + 1e-9, side="right")) - 1
    if k < 0:
        return 0.0
    pm = column(folder, case, "series", "passed_mass").astype(float)
    return 100.0 * float(pm[k]) / released_mass(folder, case)


def _passed_times(folder: Folder, case: str) -> np.ndarray:
    t = _column(_path(folder, case), "passed", "time")
    return np.array([]) if t is None else np.sort(np.asarray(t, float))


def passed_grains(folder: Folder, case: str, time: float = math.inf) -> int:
    """How many grains had crossed the gauge by ``time`` [s] (all of them by default)."""
    return int((_passed_times(folder, case) <= time + 1e-9).sum())


def first_pass(folder: Folder, case: str) -> float:
    """When the first grain crossed the gauge [s]; NaN when none did."""
    t = _passed_times(folder, case)
    return float(t[0]) if t.size else math.nan


def last_pass(folder: Folder, case: str) -> float:
    """When the last grain crossed the gauge [s]; NaN when none did."""
    t = _passed_times(folder, case)
    return float(t[-1]) if t.size else math.nan


def pauses(folder: Folder, case: str) -> list[dict]:
    """The quiet spells between successive grains crossing the gauge, longest first, each as
    ``start`` (the crossing before it) and ``length`` [s]: how a slit that passes grains in
    bursts alternates; the spell after the last crossing is :func:`quiet_at_end`."""
    t = _passed_times(folder, case)
    if t.size < 2:
        return []
    gaps = np.diff(t)
    order = np.argsort(gaps, kind="stable")[::-1]
    return [{"start": float(t[i]), "length": float(gaps[i])} for i in order]


def quiet_at_end(folder: Folder, case: str) -> float:
    """How long [s] no grain had crossed the gauge when the run ended (NaN when none did)."""
    return end_time(folder, case) - last_pass(folder, case)


def arch_stop_times(folder: Folder, case: str) -> list[float]:
    """t_stop - t0 [s] of each interval halted at the end, from the bed up: the markers of
    Figs. 2-3. The halted flags come from the per-frame tables with the default settings
    (those of the archives' reports, :func:`slitflow.metrics.core.halted_intervals`) and t0
    from the archive's ``metrics.csv``, as in :func:`slitflow.metrics.case.metrics_from_tables`.
    """
    cfg = DEFAULT
    times = column(folder, case, "frames", "time").astype(float)
    count = column(folder, case, "frames", "count")
    ke = column(folder, case, "frames", "ke")
    t0 = float(folder.metrics[case]["t0"])
    halted = core.halted_intervals(count, ke, cfg).reshape(-1, cfg.n_intervals)
    a = core.arch_from_history(times, halted, t0, cfg)
    return [float(v) for v, ok in zip(a.t_stop_minus_t0, a.halted_end, strict=True) if ok]


def _final(folder: Folder, case: str):
    """(x, radius, mass, barrier x) of the last frame's grains."""
    x = column(folder, case, "final", "x").astype(float)
    r = _column(_path(folder, case), "final", "radius")
    m = _column(_path(folder, case), "final", "mass")
    cj = case_json(folder, case)
    r = np.full(x.shape, 0.5 * float(cj["parameters"]["particles"]["diameter"])) \
        if r is None else np.asarray(r, float)
    m = np.full(x.shape, grain_mass(folder, case)) if m is None else np.asarray(m, float)
    return x, r, m, float(Derived.of(cj).barrier.x)


def front_x(folder: Folder, case: str) -> float:
    """The foremost grain surface upstream of the barrier plane in the last frame [m]."""
    x, r, _, bx = _final(folder, case)
    up = x < bx
    return float((x[up] + r[up]).max())


def grains_at_barrier(folder: Folder, case: str, gap: float = 1e-3) -> int:
    """How many grains of the last frame touch the barrier's upstream face: surface within
    ``gap`` [m] of the plane ``derived.barrier.x`` or beyond it (a pressed contact overlaps),
    centre in front of a panel, not of a slit (``derived.barrier.slits``)."""
    x, r, _, bx = _final(folder, case)
    y = column(folder, case, "final", "y").astype(float)
    face = np.ones(x.shape, bool)
    for lo, hi in Derived.of(case_json(folder, case)).barrier.slits:
        face &= ~((y > float(lo)) & (y < float(hi)))
    return int(((x < bx) & (x + r >= bx - gap) & face).sum())


def mass_near_barrier(folder: Folder, case: str, distance: float = 1.0) -> float:
    """Percentage of the released mass that rests, in the last frame, within ``distance`` [m]
    upstream of the barrier plane: how much of the deposit the barrier holds back directly."""
    x, _, m, bx = _final(folder, case)
    near = (x < bx) & (x >= bx - distance)
    return 100.0 * float(m[near].sum()) / released_mass(folder, case)


def upstream_quantile(folder: Folder, case: str, q: float) -> float:
    """The x [m] upstream of which the fraction ``q`` of the grains still upstream of the
    barrier rest in the last frame (a quantile of their centres)."""
    x, _, _, bx = _final(folder, case)
    return float(np.quantile(x[x < bx], q))


def attempts(folder: Folder, case: str) -> list[dict]:
    """The runs that made the case (its ``status_json``), each as ``mode`` (fresh or resume),
    ``from_time`` and ``to_time`` [s] (the step it started from and reached), ``reason`` (why
    it ended: ``interrupted``, ``quiescent``, ``end_time``) and ``minutes`` of wall time."""
    status, cj = _attrs(_path(folder, case))
    dt = float(Derived.of(cj).timestep)
    return [{"mode": a.get("mode", "fresh"), "from_time": float(a.get("from_step", 0)) * dt,
             "to_time": float(a.get("to_step", math.nan)) * dt, "reason": a.get("reason"),
             "minutes": float(a.get("wall_time_s", math.nan)) / 60.0}
            for a in status.get("attempts", [])]


def complete_record(folder: Folder, case: str) -> bool:
    """Whether the case file records every attempt from t = 0."""
    a = attempts(folder, case)
    return bool(a) and a[0]["mode"] == "fresh"


def wall_minutes(folder: Folder, case: str) -> float:
    """Wall time of the case [min], summed over its recorded attempts; NaN when the record
    starts with a resumed attempt (the run before it is not in the archive)."""
    if not complete_record(folder, case):
        return math.nan
    return float(sum(x["minutes"] for x in attempts(folder, case)))
