"""Typed, frozen views of a resolved study and of one case, generated from the schema.

A resolved study is a nested dict (TOML in, JSON out, hashed for ``case.json``); code that reads
it as ``study["run"]["delete_distance"]`` fails late and silently on a typo. The classes here
are built from :data:`slitflow.study.schema.FIELDS` -- one frozen dataclass per section, one
attribute per field, with the field's unit and meaning in its metadata -- so that
``Study.from_dict(d).run.delete_distance`` is checked when the view is made, a misspelt
attribute is an ``AttributeError`` at once, and the public API documents itself
(``help(slitflow.study.RunSection)``). Lists become tuples, so a view is hashable and cannot be
changed behind the dict it came from.

>>> from slitflow.study import load_study, Study
>>> s = Study.from_dict(load_study(preset="paper"))
>>> s.particles.diameter, s.sweep.slopes[:2]
(0.1, (10.0, 20.0))
"""

from __future__ import annotations

import dataclasses
from typing import Any

from slitflow.study.load import StudyError
from slitflow.study.schema import FIELDS, SECTIONS, Field

_SCALAR = {"float": float, "int": int, "bool": bool, "str": str, "name": str}


def _python_type(f: Field) -> Any:
    if f.kind == "rects":  # ((y_low, y_high, z_low, z_high), ...)
        return tuple[tuple[float, float, float, float], ...] | None
    if f.kind == "pairs":  # ((a, b), ...)
        return tuple[tuple[float, float], ...] | None
    if f.kind == "table":  # sweep.fields: ((dotted name, (values, ...)), ...)
        return tuple[tuple[str, tuple], ...]
    t: Any = tuple[_SCALAR[f.kind[:-1]], ...] if f.kind.endswith("s") else _SCALAR[f.kind]
    return t | None if f.optional else t


def _class_name(section: str) -> str:
    return section.capitalize() + "Section"


def _section_class(section: str) -> type:
    fields = [f for f in FIELDS if f.section == section]
    spec = [(f.key, _python_type(f),
             dataclasses.field(metadata={"unit": f.unit, "doc": f.doc, "path": f.path}))
            for f in fields]
    doc = (f"The ``[{section}]`` section of a resolved study; each attribute is the study-file "
           f"field of the same name (units and meaning in ``docs/study-file.md``).\n\n"
           + "\n".join(f"- ``{f.key}`` [{f.unit}]: {f.doc}" for f in fields))
    cls = dataclasses.make_dataclass(_class_name(section), spec, frozen=True,
                                     namespace={"__doc__": doc})
    cls.__module__ = __name__
    return cls


SECTION_CLASSES: dict[str, type] = {s: _section_class(s) for s in SECTIONS}
StudySection = SECTION_CLASSES["study"]
GeometrySection = SECTION_CLASSES["geometry"]
BarrierSection = SECTION_CLASSES["barrier"]
ParticlesSection = SECTION_CLASSES["particles"]
ReleaseSection = SECTION_CLASSES["release"]
ContactSection = SECTION_CLASSES["contact"]
SweepSection = SECTION_CLASSES["sweep"]
RunSection = SECTION_CLASSES["run"]
OutputSection = SECTION_CLASSES["output"]


@dataclasses.dataclass(frozen=True)
class CaseSection:
    """The ``case`` section ``expand`` adds to each case: what varies across the sweep."""

    id: str
    slope: float  #: channel inclination theta [deg]
    slit_width: float  #: S [m] (0 for the closed reference)
    slit_over_r: float  #: S / r [-]
    closed: bool
    replicate: int
    seed: int
    model: str
    rolling: str
    #: the ``sweep.fields`` values of this case by axis name (``{"friction": 0.4}``), as
    #: ``((name, value), ...)``; empty when the study sweeps no field
    axes: tuple[tuple[str, Any], ...] = ()
    #: a barrier-less companion of the study's barrier cases (``sweep.free_field``)
    free_field: bool = False


def _freeze(value: Any) -> Any:
    if isinstance(value, list) and value and isinstance(value[0], dict):  # rects
        return tuple((*r["y"], *r["z"]) for r in value)
    if isinstance(value, list) and value and isinstance(value[0], list):  # pairs
        return tuple(tuple(r) for r in value)
    if isinstance(value, dict):
        return tuple((k, _freeze(v)) for k, v in value.items())
    return tuple(value) if isinstance(value, list) else value


#: Schema default by section and key of every field that has one (what a field added later
#: falls back to).
_DEFAULTS = {(f.section, f.key): f.default for f in FIELDS
             if f.default is not None or f.optional}


def _section(cls: type, data: Any, where: str, fill_defaults: bool = False) -> Any:
    if data is None and fill_defaults and where in _ADDED_SECTIONS:
        data = {}  # a section added later: a case.json from before it is all defaults
    if not isinstance(data, dict):
        raise StudyError([f"section [{where}] is missing or not a table"])
    if fill_defaults:
        data = {**{k: v for (s, k), v in _DEFAULTS.items() if s == where}, **data}
    names = {f.name for f in dataclasses.fields(cls)}
    required = {f.name for f in dataclasses.fields(cls)
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    unknown = sorted(set(data) - names)
    missing = sorted(required - set(data))
    problems = [f"{where}.{k}: unknown field" for k in unknown] + \
               [f"{where}.{k}: missing" for k in missing]
    if problems:
        raise StudyError(problems)
    return cls(**{k: _freeze(v) for k, v in data.items()})


#: Sections added after the first case.json files were written.
_ADDED_SECTIONS = frozenset({"release"})


def _thaw(value: Any) -> Any:
    if isinstance(value, tuple) and value and isinstance(value[0], tuple) and len(value[0]) == 2:
        return [list(r) for r in value]  # pairs
    if isinstance(value, tuple) and value and isinstance(value[0], tuple):  # rects
        return [{"y": [r[0], r[1]], "z": [r[2], r[3]]} for r in value]
    return list(value) if isinstance(value, tuple) else value


_MAPPINGS = {("sweep", "fields"), ("case", "axes")}  # frozen as ((key, value), ...)


def _as_dict(obj: Any, section: str) -> dict:
    out = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        out[f.name] = ({k: _thaw(v) for k, v in value} if (section, f.name) in _MAPPINGS
                       else _thaw(value))
    return out


@dataclasses.dataclass(frozen=True)
class Study:
    """A resolved study (every field present, checked), section by section."""

    study: StudySection
    geometry: GeometrySection
    barrier: BarrierSection
    particles: ParticlesSection
    release: ReleaseSection
    contact: ContactSection
    sweep: SweepSection
    run: RunSection
    output: OutputSection

    @classmethod
    def from_dict(cls, data: dict, *, fill_defaults: bool = False) -> Study:
        """The typed view of a resolved study dict (:func:`~slitflow.study.load_study`).

        Parameters
        ----------
        data : dict
            A resolved study (or a case: see :meth:`Case.from_dict`).
        fill_defaults : bool
            A field the dict lacks takes its schema default: the policy for a ``case.json``
            or archive written by an older slitflow, where every field added since defaults
            to the behaviour from before it existed (the preset deck hashes pin that).

        Returns
        -------
        Study
            One frozen dataclass per section, one attribute per field (units in the
            field's metadata).

        Raises
        ------
        StudyError
            A section or field is missing, or not in the schema (an unknown field is an
            error even with ``fill_defaults``).

        Examples
        --------
        >>> from slitflow.study import load_study
        >>> s = Study.from_dict(load_study(preset="smoke"))
        >>> s.run.end_time > 0, s.particles.diameter
        (True, 0.1)
        """
        extra = sorted(set(data) - set(SECTIONS) - {"case"})
        if extra:
            raise StudyError([f"[{k}]: unknown section" for k in extra])
        return cls(**{s: _section(SECTION_CLASSES[s], data.get(s), s, fill_defaults)
                      for s in SECTIONS})

    def to_dict(self) -> dict:
        """The plain nested dict again (lists for tuples), as ``load_study`` returns it."""
        return {s: _as_dict(getattr(self, s), s) for s in SECTIONS}


@dataclasses.dataclass(frozen=True)
class Case(Study):
    """One case of a study (an item of ``expand``): the study's sections plus ``case``."""

    case: CaseSection = None  # type: ignore[assignment]

    @classmethod
    def from_dict(cls, data: dict, *, fill_defaults: bool = False) -> Case:
        """The typed view of one case (an item of :func:`~slitflow.study.expand`).

        Parameters
        ----------
        data : dict
            A case: the study's sections plus ``case``.
        fill_defaults : bool
            As for :meth:`Study.from_dict` (a ``case.json`` of an older slitflow).

        Returns
        -------
        Case
            The sections of :class:`Study` and ``case`` (:class:`CaseSection`).

        Examples
        --------
        >>> from slitflow.study import expand, load_study
        >>> c = Case.from_dict(expand(load_study(preset="smoke"))[1])
        >>> c.case.id, c.case.slope, c.case.slit_over_r
        ('theta40_Sr4', 40.0, 4.0)
        """
        base = Study.from_dict(data, fill_defaults=fill_defaults)
        case = _section(CaseSection, data.get("case"), "case")
        return cls(**{s: getattr(base, s) for s in SECTIONS}, case=case)

    def to_dict(self) -> dict:
        out = super().to_dict()
        out["case"] = _as_dict(self.case, "case")
        if not out["case"]["axes"]:
            del out["case"]["axes"]  # a study without sweep.fields: the case section of before
        if not out["case"]["free_field"]:
            del out["case"]["free_field"]  # a barrier case: the case section of before
        return out
