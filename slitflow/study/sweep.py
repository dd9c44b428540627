"""The Cartesian product of a study's sweep: one resolved parameter set per case.

Case ids are stable and readable (``theta30_Sr5``, ``theta30_closed``, ``theta30_Sr5_epsd``,
``theta30_Sr5_rep2``, ``theta30_Sr5_friction0.4``; ``theta30_open`` for a barrier given by its
openings) because users type them (``run --case``),
scripts parse them and the folders are named after them. A closed-barrier reference is added
per slope, contact setting and ``sweep.fields`` point unless ``sweep.closed_reference =
false``: the report needs it for F/F0. The ``sweep.fields`` points (:mod:`slitflow.study.axes`)
multiply the classic axes; a study without them expands exactly as before.

With ``sweep.free_field = true`` each distinct flow -- the cases that differ only in the barrier
(its outlet width, closed or open, the ``barrier.*`` fields a point sweeps) -- also gets one
barrier-less companion, ``theta30_free`` (``barrier.kind = "none"``), whose deck records the
undisturbed flow at the barrier's position; a study with ``barrier.kind = "none"`` has only
those cases.
"""

from __future__ import annotations

import copy
import itertools
from typing import Any

from slitflow.study import grading
from slitflow.study.axes import CASE_ID, apply_point, study_axes, sweep_points
from slitflow.study.derive import slit_widths
from slitflow.study.load import StudyError


def is_case_id(value) -> bool:
    """True if ``value`` is a case id (:data:`slitflow.study.axes.CASE_ID`, without ``..``):
    every id the sweep builds is one; it names a folder and an archive's case file, so it can
    never be a path."""
    return isinstance(value, str) and CASE_ID.fullmatch(value) is not None \
        and ".." not in value


#: The outlet-width slot of a barrier-less (free-field) case in the sweep.
FREE = "free"


def _flow_axes(axes, free: bool):
    """The axes that make a case's flow: all of them, but a free-field case has no barrier,
    so the ``barrier.*`` axes do not tell its companions apart."""
    return [a for a in axes if not (free and a.field.startswith("barrier."))]


def _g(x: float) -> str:
    return f"{x:.4g}"


def seeds(study: dict) -> list[int]:
    """Packing seeds of the replicates."""
    sw = study["sweep"]
    if sw["seeds"]:
        return list(sw["seeds"])
    base = study["particles"]["seed"]
    return [base + k for k in range(sw["replicates"])]


def expand(study: dict) -> list[dict[str, Any]]:
    """All cases of a resolved study, each a full parameter set plus a ``case`` section.

    Parameters
    ----------
    study : dict
        A resolved study (:func:`~slitflow.study.load_study`).

    Returns
    -------
    list of dict
        One dict per case, in study order: every section of the study and ``case`` (id,
        slope [deg], slit width S [m], S/r, closed, replicate, seed, model, rolling, the
        swept fields' values).

    Notes
    -----
    The outlet widths are taken at each ``sweep.fields`` point, as if its values were written
    in their sections: with ``slit_over_r`` and a swept diameter, S/r stays and S follows D.

    Examples
    --------
    >>> from slitflow.study import load_study
    >>> cases = expand(load_study(preset="smoke"))
    >>> [c["case"]["id"] for c in cases]
    ['theta40_closed', 'theta40_Sr4']
    """
    sw = study["sweep"]
    models = sw["model"] or [study["contact"]["model"]]
    rollings = sw["rolling"] or [study["contact"]["rolling"]]
    seed_list = seeds(study)
    in_metres = sw["slit_width"] is not None
    axes = study_axes(study)
    declared = bool(study["barrier"].get("openings"))  # one layout: the declared openings
    cases: list[dict[str, Any]] = []
    seen: dict[str, tuple] = {}
    for slope, model, rolling, point in itertools.product(
            sw["slopes"], models, rollings, sweep_points(study)):
        at_point = apply_point(study, point)
        r = 0.5 * grading.reference_diameter(at_point["particles"])
        for width, (rep, seed) in itertools.product(_widths(at_point),
                                                    enumerate(seed_list, start=1)):
            free = width == FREE
            flow = _flow_axes(axes, free)
            case_id = _case_id(slope, width, r, in_metres, declared,
                               model if len(models) > 1 else None,
                               rolling if len(rollings) > 1 else None,
                               [a.token(point[a.field]) for a in flow],
                               rep if len(seed_list) > 1 else None)
            key = (slope, model, rolling, width, seed,
                   tuple(point[a.field] for a in flow) if free else tuple(point.values()))
            if case_id in seen and seen[case_id] != key:
                raise StudyError([f"sweep: two cases would share the id {case_id!r}; make the "
                                  f"outlet widths or slopes differ by more than 4 digits"])
            if free and case_id in seen:
                continue  # this flow's companion, built at an earlier barrier.* point
            seen[case_id] = key
            cases.append(_case(at_point, case_id, slope, width, r, rep, seed, model, rolling,
                               {a.name: point[a.field] for a in flow}))
    return cases


def _widths(at_point: dict) -> list:
    """The outlet-width slots of one sweep point: None for the closed reference, a width S
    [m], or :data:`FREE` for the barrier-less case (the only one when ``barrier.kind`` is
    ``none``)."""
    if at_point["barrier"].get("kind") == "none":
        return [FREE]
    sw = at_point["sweep"]
    widths: list = list(slit_widths(at_point))
    if sw["closed_reference"]:
        widths = [None, *widths]
    if sw.get("free_field"):
        widths.append(FREE)
    return widths


def _case(at_point: dict, case_id: str, slope: float, width, r: float, rep: int, seed: int,
          model: str, rolling: str, axes: dict) -> dict[str, Any]:
    """One case: the point's sections with its contact setting and the ``case`` section; a
    free-field case has ``barrier.kind = "none"``, S = 0, is not closed and says
    ``free_field``."""
    free = width == FREE
    case = copy.deepcopy(at_point)
    case["contact"]["model"] = model
    case["contact"]["rolling"] = rolling
    if free:
        case["barrier"]["kind"] = "none"
    shut = width is None or free
    case["case"] = {
        "id": case_id,
        "slope": slope,
        "slit_width": 0.0 if shut else width,
        "slit_over_r": 0.0 if shut else width / r,
        "closed": width is None,
        "replicate": rep,
        "seed": seed,
        "model": model,
        "rolling": rolling,
    }
    if free:
        case["case"]["free_field"] = True
    if axes:
        case["case"]["axes"] = axes
    return case


def _case_id(slope: float, width: float | str | None, r: float, in_metres: bool, declared: bool,
             model: str | None, rolling: str | None, tokens: list[str], rep: int | None) -> str:
    """``theta40_Sr5[_hertz][_epsd][_friction0.4...][_rep2]``; parts of unswept axes left out.
    A barrier given by its openings (``declared``) has one outlet: ``theta40_open``."""
    parts = [f"theta{_g(slope)}"]
    if width == FREE:
        parts.append(FREE)
    elif width is None:
        parts.append("closed")
    elif declared:
        parts.append("open")
    elif in_metres:
        parts.append(f"S{_g(width)}m")
    else:
        parts.append(f"Sr{_g(width / r)}")
    parts += [p for p in (model, rolling) if p is not None] + tokens
    if rep is not None:
        parts.append(f"rep{rep}")
    case_id = "_".join(parts)
    if not CASE_ID.match(case_id) or ".." in case_id:
        raise StudyError([f"sweep: case id {case_id!r} is not a folder name of at most 128 "
                          f"letters, digits, '_', '.' or '-'; sweep fewer fields"])
    return case_id
