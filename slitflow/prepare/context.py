"""The context the deck templates are rendered from, and the names they share with a case.

:func:`render_context` is everything ``templates/in.slitflow.j2`` and ``in.resume.j2``
reference, computed from one resolved case: numbers stay numbers; the only strings are fixed
file names and the contact-model words assembled by :mod:`slitflow.prepare.contact`, marked
trusted (:func:`slitflow.prepare.deck.trusted`). A change to what a deck says to LIGGGHTS is a
change here (or in a partial), and shows in ``tests/decks/lattice_deck_hashes.json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slitflow import __version__, physics
from slitflow.folders.case import CASE_FILES
from slitflow.physics import GRAVITY
from slitflow.prepare import deck
from slitflow.prepare.barrier import Barrier
from slitflow.prepare.contact import contact_settings
from slitflow.prepare.contacts import contact_section
from slitflow.prepare.packing import footprint
from slitflow.prepare.pressure import interval_steps, pressure_section
from slitflow.study import grading
from slitflow.study.derive import (
    APPROACH_GAUGE_HALF_LENGTH_D,
    APPROACH_GAUGE_UPSTREAM_D,
    FREE_FIELD_GAUGE_MARGIN_D,
    contact_input,
    free_field_window,
    steps,
)
from slitflow.study.typed import Case

DECK = CASE_FILES["deck"]
RESUME_DECK = CASE_FILES["resume_deck"]
#: The files the deck reads and writes, as the templates and case.json name them.
FILES = {k: CASE_FILES[k] for k in ("data", "barrier", "gauge", "sink", "dump", "series",
                                    "passed_particles", "restart", "final_restart",
                                    "restart_book")}
SETTLE_FILE = CASE_FILES["settle"]  # settled packing: the block as measured when the gate opens
BED_DUMP = CASE_FILES["bed_end"]  # rough bed: the fixed grains at the end of the run


def typed_case(case: dict | Case) -> Case:
    return case if isinstance(case, Case) else Case.from_dict(case)


def gauge_x(c: Case) -> float:
    """x of the counting plane: ``gauge_offset`` downstream of the barrier's downstream face."""
    g = c.geometry
    return g.barrier_x + g.barrier_thickness + g.gauge_offset


@dataclass(frozen=True)
class Grains:
    """The released grains: centres, and for a distribution each grain's diameter and atom
    type (size class 1..K; the walls are type K + 1) with the record of the draw."""

    positions: np.ndarray
    diameters: np.ndarray | None = None
    types: np.ndarray | None = None
    summary: dict | None = None

    @property
    def wall_type(self) -> int:
        return 2 if self.types is None else len(self.summary["classes"]) + 1

    @property
    def d_max(self) -> float | None:
        return None if self.diameters is None else float(self.diameters.max())


def barrier_text(b: Barrier) -> str:
    if b.shut and b.mesh is not None:
        n = len(b.shut)
        return f"a user mesh with its {n} opening{'s' if n > 1 else ''} shut as the closed " \
               f"reference"
    if b.closed:
        return "no outlet as the closed reference"
    if b.openings:
        n = len(b.openings)
        what = "a user mesh" if b.mesh is not None else "a plate"
        return (f"{what} with {n} opening{'s' if n > 1 else ''} "
                + " and ".join(f"y {o[0]:g} to {o[1]:g} m z {o[2]:g} to {o[3]:g} m"
                               for o in b.openings))
    n = b.slit_count
    s = f"{n} slit{'s' if n > 1 else ''} of width {b.slit_width:g} m"
    return s + (f", centre spacing {b.slit_spacing:g} m" if n > 1 else "")


def _approach_section(case: dict, c: Case) -> dict:
    """The approach gauge written into the series (:data:`APPROACH_GAUGE_UPSTREAM_D` D upstream
    of the barrier, :data:`APPROACH_GAUGE_HALF_LENGTH_D` D either side; D50 for a
    distribution)."""
    d = grading.reference_diameter(case["particles"])
    xg = c.geometry.barrier_x - APPROACH_GAUGE_UPSTREAM_D * d
    half = APPROACH_GAUGE_HALF_LENGTH_D * d
    return {"lo": xg - half, "hi": xg + half, "radius": 0.5 * d}


def is_free_field(c: Case) -> bool:
    """True for a barrier-less case (``barrier.kind = "none"``): its deck loads no barrier."""
    return c.barrier.kind == "none"


def _free_field_section(case: dict, c: Case, bed: dict | None) -> dict | None:
    """The free-field gauge of a barrier-less case (None for a barrier case, whose deck has
    none): the window :func:`slitflow.study.derive.free_field_window` around the barrier's
    position over the channel's width, the grain radius added to the top grain's centre (D50
    for a distribution), the floor the depth of the solid fraction is measured from (a rough
    bed's top) and the grain density that turns the window's grain mass into volume."""
    if not is_free_field(c):
        return None
    g = c.geometry
    d = grading.reference_diameter(case["particles"])
    lo, hi = free_field_window(g.barrier_x, g.barrier_thickness, d)
    length = g.barrier_thickness + 2.0 * FREE_FIELD_GAUGE_MARGIN_D * d  # hi - lo, unrounded
    return {"lo": lo, "hi": hi, "length": length, "width": g.width, "radius": 0.5 * d,
            "lift": 0.0 if bed is None else bed["lift"], "density": c.particles.density}


def _settle_section(case: dict, c: Case, plan: dict | None, dt: float,
                    gravity_vector: list, grains: Grains | None = None) -> dict | None:
    """The settle stage of a settled packing (None for the lattice, whose deck has none).
    A distribution's mould margins and top use D_max, its kinetic-energy threshold the
    released mass x g x D50 and its core count the mean grain volume."""
    if plan is None:
        return None
    g, p = c.geometry, c.particles
    D, theta = p.diameter, math.radians(c.case.slope)
    grain_weight = physics.sphere_mass(D, p.density) * GRAVITY
    count = p.count
    grain_volume = math.pi * D**3 / 6.0
    d_ke = D
    if grains is not None and grains.diameters is not None:
        D = grains.d_max
        count, grain_weight = 1, grains.summary["released_mass"] * GRAVITY
        d_ke = grading.reference_diameter(case["particles"])
        grain_volume = plan["solid_volume"] / len(grains.diameters)
    normal = p.settle_gravity == "normal"

    def core(lo: float, hi: float) -> list[float]:  # one D in from the mould's faces
        return [lo + D, hi - D] if hi - lo > 3.0 * D else [lo, hi]

    return {
        "gate_x": plan["gate_x"], "rear_x": plan["rear_x"], "side_y": plan["side_y"],
        "steps": {"min": steps(plan["fall_time"], dt), "max": steps(p.settle_max_time, dt)},
        "ke": p.settle_ke * count * grain_weight * d_ke,
        "gravity": GRAVITY * math.cos(theta) if normal else GRAVITY,
        "gravity_vector": [0.0, 0.0, -1.0] if normal else gravity_vector,
        "switch_gravity": normal,
        "radius": 0.5 * D, "diameter": D, "grain_volume": grain_volume,
        "solid_volume": plan["solid_volume"], "area": plan["area"],
        "core": core(*footprint(case)[:2]) + core(*footprint(case)[2:]),
        "lid": g.height if g.lid else None,
    }


def render_context(case: dict, dt: float, barrier: Barrier, resume: bool,
                   settle: dict | None = None, grains: Grains | None = None,
                   bed: dict | None = None, inflow: dict | None = None) -> dict:
    """Everything the deck templates reference. Numbers stay numbers; the only strings are
    fixed file names and the contact-model words assembled by :mod:`slitflow.prepare.contact`.
    ``settle`` is the settled packing's plan (:func:`slitflow.prepare.packing.settle_plan`); the
    resume deck is rendered without it, because a case resumes only after its gate opened.
    ``bed`` is a rough bed's first and last grain id (:mod:`slitflow.prepare.bed`), None for the
    flat floor; with it the moving grains are the group ``flow``, else ``all``. ``inflow`` is
    an inflow release's plan (:func:`slitflow.prepare.inflow.inflow_plan`), None for the
    block: with it the deck starts empty and inserts the grains (``partials/inflow.j2``)."""
    c = typed_case(case)
    g, run, out = c.geometry, c.run, c.output
    theta = math.radians(c.case.slope)
    settings = contact_settings(contact_input(case, dt))
    gravity_vector = [math.sin(theta), 0.0, -math.cos(theta)]
    halt_steps = steps(run.halt_time, dt) if run.halt_time > 0 else 0
    return {
        "version": __version__,
        "resume": resume,
        "case": {"id": c.case.id, "slope": float(c.case.slope)},
        "dt": dt,
        "steps": {
            "end": steps(run.end_time, dt),
            "chunk": steps(run.check_interval, dt),
            "halt": halt_steps,
            "dump": steps(out.dump_interval, dt),
            "series": steps(out.series_interval, dt),
            "thermo": steps(out.thermo_interval, dt),
            "restart": steps(out.restart_interval, dt),
        },
        "halt": {"ke": run.halt_ke, "grains": run.halt_grains},
        "approach": _approach_section(case, c),
        "processors": None,
        "processor_grid": run.processor_grid,
        "neighbor_skin": run.neighbor_skin * grading.reference_diameter(case["particles"]),
        "wall_type": 2 if not grading.is_graded(case["particles"])
        else grading.grading(case["particles"]).classes + 1,
        "sort_atoms": run.sort_atoms,
        "gravity": GRAVITY,
        "gravity_vector": gravity_vector,
        "contact": {
            "models": deck.trusted(settings.models),
            "keywords": deck.trusted(settings.keywords),
            "properties": settings.properties,
        },
        "walls": {"lid": g.lid, "length": g.length, "width": g.width, "height": g.height},
        "barrier": {"reference_point": list(barrier.reference_point())},
        "barrier_text": deck.trusted(barrier_text(barrier).replace(",", "")),
        "free_field": _free_field_section(case, c, bed),
        "gauge": {"x": gauge_x(c)},
        "sink": ({"distance": run.delete_distance} if run.delete_distance > 0 else None),
        # grains deleted by the sink count as "lost" for LIGGGHTS; without a lid grains may
        # overtop and leave the box: neither is an error then (the books are kept by id)
        "lost": "warn" if (not g.lid or run.delete_distance > 0) else "error",
        "files": dict(FILES, settle=SETTLE_FILE),
        "settle": _settle_section(case, c, settle, dt, gravity_vector, grains),
        "bed": None if bed is None else dict(first=bed["first_id"], last=bed["last_id"],
                                             lift=bed["lift"], dump=BED_DUMP),
        "grains": "all" if bed is None else "flow",
        "contacts": contact_section(out.contacts, g.length, g.width, g.height, g.lid,
                                    barrier=not is_free_field(c)),
        # a barrier-less companion has no barrier to take the load
        "barrier_pressure": pressure_section(out.barrier_pressure and not is_free_field(c),
                                             interval_steps(
                out.barrier_pressure_interval, steps(out.dump_interval, dt),
                out.series_interval, steps(out.series_interval, dt), lambda s: steps(s, dt))),
        "inflow": inflow,
        "settings": settings,  # for the manifest; no template renders it
    }
