"""Expected wall time of a case, so that a runner can start the longest cases first.

With ``jobs`` lanes, the makespan of a study is at least the longest case and at least the
total over ``jobs``; starting the cases in an arbitrary order can leave the last hour to one
long case on one core. The longest-processing-time-first rule (Graham 1969, "Bounds on
multiprocessing timing anomalies", SIAM J. Appl. Math. 17, 416) keeps the makespan within
4/3 - 1/(3 jobs) of the optimum.

The cost of a case is, in this order of preference:

1. the wall time measured for a case of the same id in an archive (``status_json`` of its
   case file; an earlier deck of the same case costs about the same, since the halt forms
   differ only in when a quiet run stops);
2. the longest measured case of the same cell (slope, outlet kind and S/r: a replicate of a
   measured case, in this archive or in another one the caller pools with
   :meth:`Measured.with_cells_of`), else the longest of the measured neighbours, S/r one step
   either side (a new S/r in a measured family); each scaled by the work of the case over the
   work of the measured one (:func:`relative_work`), so a graded cell does not price a
   monodisperse one;
3. otherwise the regime model :func:`model_minutes`, built from the Table-1 campaign's measured
   times (``docs/performance.md``): a closed or narrow outlet jams within seconds of impact;
   outlets near the jamming transition (S/r 5-9) clog late or drain slowly to the end time
   and cost the most, the more so on gentle slopes; wide outlets drain quickly on steep ones.

Costs are relative (minutes for the Table-1 block on one core), scaled by the work of the
case against the Table-1 one (:func:`relative_work`): the grain count times the steps per
simulated second. A graded block has more grains for the same mass and its timestep follows
its smallest grain (a lognormal block with D_max/D_min = 3: 1.4 times the grains at half the
timestep, about 2.8 times the work).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

from slitflow.folders import Derived, StudyFolder

#: grains of the Table-1 block, to which :func:`relative_work` refers
REFERENCE_GRAINS = 7640
#: the Table-1 deck's timestep [s] (t_c/35 of the 0.1 m grain, ``derived.timestep``)
REFERENCE_TIMESTEP = 8.159e-5


def relative_work(case_json: Mapping) -> float:
    """Grains x steps per simulated second of a case (its ``case.json``) over the Table-1
    case's; 1.0 where the case does not say."""
    derived = Derived.of(case_json)
    count = (derived.grading.count if derived.grading is not None else None) or (
        case_json.get("parameters") or {}).get("particles", {}).get("count") or REFERENCE_GRAINS
    dt = derived.timestep or REFERENCE_TIMESTEP
    try:
        return float(count) / REFERENCE_GRAINS * REFERENCE_TIMESTEP / float(dt)
    except (TypeError, ValueError, ZeroDivisionError):
        return 1.0


def with_work(cases: Iterable[Mapping], study_dir: Path) -> list[dict]:
    """The ``study.json`` case entries with ``work`` (:func:`relative_work`) read from each
    case folder's ``case.json``; a folder that cannot be read leaves the entry as it is."""
    import json

    out = []
    for c in cases:
        c = dict(c)
        try:
            cj = json.loads(StudyFolder(study_dir).folder(c).case_json_path.read_text())
            c["work"] = relative_work(cj)
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            pass
        out.append(c)
    return out


def model_minutes(slope: float | None, slit_over_r: float | None, closed: bool,
                  end_time: float = 100.0, work: float = 1.0) -> float:
    """A Table-1 case's wall time on one core [min], by regime (see the module docstring),
    times ``work`` (:func:`relative_work`: grains x steps per second against Table 1)."""
    scale = min(end_time, 100.0) / 100.0 * work
    if closed or slit_over_r is None:
        base = 3.0
    elif slit_over_r <= 4.0:
        base = 3.5
    elif slit_over_r <= 9.0:
        steep = 1.0 if slope is None else max(0.0, min(1.0, (float(slope) - 20.0) / 20.0))
        # 20 deg: 30 min (long lulls, runs to the end time); 40 deg: 12 min
        base = 30.0 - 18.0 * steep
    else:
        base = 10.0
    if slope is not None and float(slope) < 15.0:
        base = min(base, 12.0)  # a creeping mass comes to rest within 20-45 s
    return base * scale


class Measured(dict):
    """{case id: wall time [min]}, with each case's (slope, S/r, closed) in ``where`` and its
    :func:`relative_work` in ``work``."""

    def __init__(self, minutes=(), where=None, work=None):
        super().__init__(minutes)
        self.where: dict[str, tuple] = dict(where or {})
        self.work: dict[str, float] = dict(work or {})

    def with_cells_of(self, others: Mapping[str, Measured]) -> Measured:
        """These times plus the cases of other archives' ``{name: Measured}``, the latter under
        ``name/id`` keys: they price cells (rule 2) but never match a case by its id."""
        out = Measured(self, self.where, self.work)
        for name, m in others.items():
            for cid, minutes in m.items():
                key = f"{name}/{cid}"
                if key in out or cid not in m.where:
                    continue
                out[key] = minutes
                out.where[key] = m.where[cid]
                if cid in m.work:
                    out.work[key] = m.work[cid]
        return out


def measured_minutes(archive: str | Path | None) -> Measured:
    """The wall times [min] of the cases an archive holds as done (any input hash)."""
    if archive is None or not Path(archive).exists():
        return Measured()
    import json

    from slitflow.archive.layout import read_attrs
    from slitflow.archive.read import ArchiveError, case_path, read_index
    try:
        idx = read_index(archive)
    except ArchiveError:
        return Measured()
    out = Measured()
    for cid in idx["cases"]:
        try:
            a = read_attrs(case_path(archive, cid))
            st = json.loads(a.get("status_json") or "{}")
        except (OSError, ValueError, TypeError, ArchiveError):
            continue
        wall = st.get("wall_time_s") if isinstance(st, dict) else None
        if a.get("state") == "done" and isinstance(wall, int | float) and wall > 0:
            out[cid] = float(wall) / 60.0
            try:
                cj = json.loads(a.get("case_json") or "{}")
                c = cj.get("case", {})
                out.where[cid] = (float(c["slope"]), float(c.get("slit_over_r") or 0.0),
                                  bool(c.get("closed")))
                out.work[cid] = relative_work(cj)
            except (ValueError, TypeError, KeyError, AttributeError):
                pass
    return out


def case_minutes(case: Mapping, measured: Mapping[str, float] | None = None) -> float:
    """Expected wall time of a ``study.json`` case entry [min] (measured, else modelled)."""
    if measured and case.get("id") in measured:
        return measured[case["id"]]
    near = _neighbours(case, measured)
    if near:
        return max(near)
    return model_minutes(case.get("slope"), case.get("slit_over_r"), bool(case.get("closed")),
                         float(case.get("end_time") or 100.0),
                         float(case.get("work") or 1.0))


def _neighbours(case: Mapping, measured: Mapping[str, float] | None) -> list[float]:
    """Rule 2 of the module docstring: the work-scaled times of the measured cases of the
    case's cell, else of its S/r neighbours one step either side."""
    where = getattr(measured, "where", None)
    if not where or case.get("slope") is None:
        return []
    sr, closed = float(case.get("slit_over_r") or 0.0), bool(case.get("closed"))
    work = float(case.get("work") or 1.0)
    done_work = getattr(measured, "work", {})
    same, near = [], []
    for cid, (slope, s, c) in where.items():
        if abs(slope - float(case["slope"])) > 1e-9 or c != closed or cid not in measured:
            continue
        gap = 0.0 if closed else abs(s - sr)
        if gap > 1.0 + 1e-9:
            continue
        minutes = measured[cid] * work / (done_work.get(cid) or 1.0)
        (same if gap < 1e-6 else near).append(minutes)
    return same or near


def longest_first(cases: Iterable[Mapping], measured: Mapping[str, float] | None = None
                  ) -> list:
    """``cases`` ordered by expected wall time, longest first (stable for equal costs)."""
    cases = list(cases)
    return sorted(cases, key=lambda c: -case_minutes(c, measured))


def makespan(minutes: Iterable[float], jobs: int) -> float:
    """Makespan [min] of cases started in the given order on ``jobs`` lanes (greedy list
    scheduling, as the local runner does: each free lane takes the next case)."""
    lanes = [0.0] * max(1, jobs)
    for m in minutes:
        i = lanes.index(min(lanes))
        lanes[i] += m
    return max(lanes)
