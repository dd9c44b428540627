"""The ``derived`` part of ``case.json``, typed: what ``prepare`` computed for one case.

A study's parameters are typed by :mod:`slitflow.study.typed`; this is the same for what
``prepare`` derives from them (timestep, step counts, the barrier as built, the released mass,
a rough bed, a grain-size draw, a settle plan). Every reader of ``case.json`` -- the runner, the
metrics, the pictures, the ParaView state, the HDF5 writer, an archive read back -- goes through
:class:`Derived` (``CaseFolder(path).derived()`` or :meth:`Derived.of` on a ``case.json`` dict
from an archive), so a key is spelt in one place and a misspelt attribute is an
``AttributeError`` at once. Model: meshio's ``Mesh``, through which every writer reads.

The record is lenient, because case.json files come from every slitflow version and from other
people: a field an older slitflow did not write is ``None`` (or the default the readers have
always assumed, e.g. a barrier thickness of 0), and each reader checks what it needs
(:meth:`Derived.missing`). Values keep their JSON types (the readers convert, as before);
lists become tuples and tables read-only mappings, so a record cannot change behind its file.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from slitflow.folders.files import need

__all__ = ["BarrierRecord", "BedRecord", "Derived", "GradingRecord", "SizeClass", "StepCounts",
           "check_runnable"]


def _frozen(v: Any) -> Any:
    """JSON as immutable values: lists -> tuples, objects -> read-only mappings."""
    if isinstance(v, dict):
        return MappingProxyType({k: _frozen(x) for k, x in v.items()})
    if isinstance(v, list):
        return tuple(_frozen(x) for x in v)
    return v


def _table(d: Any) -> Mapping:
    return d if isinstance(d, Mapping) else {}


def _build(cls, d: Mapping, **override):
    """An instance of the record class ``cls`` from the keys of ``d`` named like its fields
    (absent keys take the field's default)."""
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    kw = {k: _frozen(v) for k, v in d.items() if k in names}
    kw.update(override)
    if "present" in {f.name for f in dataclasses.fields(cls)}:
        kw["present"] = frozenset(d)
    return cls(**kw)


@dataclass(frozen=True)
class StepCounts:
    """LIGGGHTS steps of the run (``derived.steps``): the end, the halt-check chunk, the
    halt window, and the intervals of dumps, series, thermo output and restart files."""

    end: int | None = None
    chunk: int | None = None
    halt: int = 0
    dump: int | None = None
    series: int | None = None
    thermo: int | None = None
    restart: int | None = None


@dataclass(frozen=True)
class BarrierRecord:
    """The barrier as built (``derived.barrier``, :meth:`slitflow.prepare.barrier.Barrier.
    describe`): lengths in m in the channel frame."""

    x: float | None = None  #: upstream face [m]
    width: float | None = None  #: channel width [m]
    height: float | None = None  #: barrier height [m]
    thickness: float = 0.0
    slit_width: float = 0.0  #: 0 for the closed barrier
    slit_count: int = 1
    slit_spacing: float = 0.0  #: centre to centre [m]
    slits: tuple = ()  #: (y_low, y_high) of each slit or opening
    panels: tuple = ()  #: (y_low, y_high) of the solid parts
    openings: tuple = ()  #: declared openings (y_low, y_high, z_low, z_high); () for slits
    mesh: str | None = None  #: the user's CAD file, when the barrier came from one
    #: the openings a closed reference shuts (its open barrier's, the same place and mesh)
    shut_openings: tuple = ()
    reference_point: tuple | None = None  #: of the barrier's torque [m]


@dataclass(frozen=True)
class BedRecord:
    """The fixed grains of a rough bed (``derived.bed``)."""

    count: int | None = None
    diameter: float | None = None  #: [m]
    first_id: int | None = None
    last_id: int | None = None
    coverage_target: float | None = None
    coverage: float | None = None  #: covered fraction of the floor
    mass: float | None = None  #: [kg]; frozen, in no count of the released mass
    lift: float = 0.0  #: the floor the released grains flow on [m]
    dump: str | None = None
    atom_type: int | None = None


@dataclass(frozen=True)
class SizeClass:
    """One size class of a grain-size draw (atom type ``type``)."""

    type: int | None = None
    diameter: float | None = None  #: [m]
    lo: float | None = None  #: class bounds [m]
    hi: float | None = None
    mass_fraction_curve: float | None = None
    count: int | None = None  #: grains drawn
    mass: float | None = None  #: [kg] drawn


@dataclass(frozen=True)
class GradingRecord:
    """The grains drawn for a grain-size distribution (``derived.grading``,
    :func:`slitflow.study.grading.summary`): percentiles by mass of the draw, and of the input
    curve in ``curve``."""

    distribution: str | None = None
    percentiles_by: str | None = None
    d10: float | None = None
    d50: float | None = None
    d90: float | None = None
    d_min: float | None = None
    d_max: float | None = None  #: the largest class released [m]
    curve: Mapping = field(default_factory=dict)  #: d10, d50, d90, d_min, d_max of the input
    target_mass: float | None = None
    released_mass: float | None = None
    count: int | None = None
    classes: tuple[SizeClass, ...] = ()

    @property
    def curve_d50(self) -> float | None:
        """The input curve's mass-median diameter D50 [m]."""
        return self.curve.get("d50")


@dataclass(frozen=True)
class Derived:
    """What ``prepare`` derived for one case (``case.json: derived``).

    Parameters
    ----------
    timestep : float
        LIGGGHTS timestep [s].
    timestep_choice : str
        How it was chosen (``docs/deck.md``).
    contact_times : mapping
        Contact durations [s] the timestep was chosen from.
    contact : mapping
        The contact law's derived constants (``mass`` [kg], ``radius`` [m], per pair).
    pair_style : str
        The deck's ``pair_style`` line.
    properties : tuple
        The ``fix property/global`` tables.
    steps : StepCounts
        Step counts of the run.
    gravity_vector : tuple of float
        Direction of gravity in the channel frame.
    barrier : BarrierRecord
        The barrier as built.
    gauge_x : float
        x of the counting plane [m].
    packing_fraction : float
        Solid fraction of the released block.
    released_mass : float
        Mass of the released grains [kg].
    grain_mass : float
        Mass of one grain [kg] (the D50 sphere's for a distribution).
    bed : BedRecord or None
        The rough bed, ``None`` for the flat floor.
    grading : GradingRecord or None
        The grain-size draw, ``None`` for one diameter.
    settle : mapping or None
        The settle plan of a settled packing, ``None`` for the lattice.
    contacts : mapping or None
        What the deck dumps of the contacts (``output.contacts``: files and columns),
        ``None`` without contact output.
    barrier_pressure : mapping or None
        What the deck dumps of the load on the barrier (``output.barrier_pressure``: files,
        interval in steps, columns), ``None`` without it.
    free_field : mapping or None
        The free-field gauge of a barrier-less case (``lo``, ``hi``, ``length``, ``width``,
        ``radius`` [m]), ``None`` for a barrier case.
    inflow : mapping or None
        An inflow release (``release.mode = "inflow"``, ``docs/inflow.md``): discharge,
        velocity, depth, Froude number and solid fraction at the inlet, the mass to deliver
        and the insertions; ``None`` for the released block.
    processor_grid : mapping or None
        The MPI grid model and the grids chosen for a few rank counts
        (``run.processor_grid = "auto"``, :mod:`slitflow.mpi_grid`), ``None`` for the deck
        that cuts the width.

    Notes
    -----
    Every field may be ``None`` in a case.json an older slitflow (or a hand) wrote; a reader
    that needs fields asks :meth:`missing` first and says which is absent.

    Examples
    --------
    >>> d = Derived.of({"derived": {"timestep": 8e-05, "steps": {"end": 1225000},
    ...                             "barrier": {"x": 10.0, "openings": [[0.1, 0.4, 0.0, 0.8]]}}})
    >>> d.timestep, d.steps.end, d.barrier.thickness, d.barrier.openings
    (8e-05, 1225000, 0.0, ((0.1, 0.4, 0.0, 0.8),))
    >>> d.bed_lift, d.grading is None, d.missing(("timestep", "gauge_x"))
    (0.0, True, ['gauge_x'])
    """

    timestep: float | None = None
    timestep_choice: str | None = None
    contact_times: Mapping = field(default_factory=dict)
    contact: Mapping = field(default_factory=dict)
    pair_style: str | None = None
    properties: tuple = ()
    steps: StepCounts = field(default_factory=StepCounts)
    gravity_vector: tuple | None = None
    barrier: BarrierRecord = field(default_factory=BarrierRecord)
    gauge_x: float | None = None
    packing_fraction: float | None = None
    released_mass: float | None = None
    grain_mass: float | None = None
    bed: BedRecord | None = None
    grading: GradingRecord | None = None
    settle: Mapping | None = None
    contacts: Mapping | None = None
    barrier_pressure: Mapping | None = None
    free_field: Mapping | None = None
    inflow: Mapping | None = None
    processor_grid: Mapping | None = None
    #: the keys the ``derived`` table held (what :meth:`missing` checks)
    present: frozenset = field(default=frozenset(), repr=False, compare=False)

    @classmethod
    def from_dict(cls, d: Mapping | None) -> Derived:
        """The record of a ``derived`` table (anything but a mapping reads as empty)."""
        d = _table(d)
        grading = d.get("grading")
        return _build(
            cls, d,
            steps=_build(StepCounts, _table(d.get("steps"))),
            barrier=_build(BarrierRecord, _table(d.get("barrier"))),
            bed=_build(BedRecord, d["bed"]) if isinstance(d.get("bed"), Mapping) else None,
            grading=None if not isinstance(grading, Mapping) or not grading else _build(
                GradingRecord, grading, curve=_frozen(dict(_table(grading.get("curve")))),
                classes=tuple(_build(SizeClass, _table(c))
                              for c in grading.get("classes") or ())),
        )

    @classmethod
    def of(cls, case_json: Mapping) -> Derived:
        """The record of a whole ``case.json`` (its ``derived`` table)."""
        return cls.from_dict(_table(case_json).get("derived"))

    def missing(self, names) -> list[str]:
        """Which of the fields ``names`` the ``derived`` table did not hold, or held as
        ``null``."""
        return [n for n in names if n not in self.present or getattr(self, n) is None]

    @property
    def contact_radius(self) -> float:
        """The contact law's grain radius [m] (0 when not recorded)."""
        return self.contact.get("radius", 0.0)

    @property
    def bed_lift(self) -> float:
        """Height [m] of the floor the released grains flow on: the top of a rough bed, 0 for
        the flat floor."""
        return self.bed.lift if self.bed is not None else 0.0

    @property
    def size_classes(self) -> tuple[SizeClass, ...]:
        """The size classes of a grain-size draw; () for one diameter."""
        return self.grading.classes if self.grading is not None else ()


def check_runnable(path: str | Path, derived: dict) -> None:
    """:class:`~slitflow.folders.files.FolderError` (naming ``path`` and the field) unless the
    ``derived`` table holds what running the case needs: the timestep and the end and chunk
    step counts, as numbers."""
    need(path, derived, "timestep", (int, float), "case.json derived")
    steps = need(path, derived, "steps", (dict,), "case.json derived")
    for k in ("end", "chunk"):
        need(path, steps, k, (int,), "case.json derived.steps")


#: Every key ``prepare`` writes into ``derived`` (the record's fields).
KEYS = frozenset(f.name for f in dataclasses.fields(Derived) if f.name != "present")
