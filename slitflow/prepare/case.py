"""One case: its geometry, derived quantities, rendered decks and the files of its folder.

:func:`build_case` is pure (no disk access): it turns a resolved case parameter set into the
bytes of every file the case folder holds, so that ``prepare`` can validate and hash
everything before it writes anything, and compare with what is already on disk.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from slitflow import __version__, liggghts, physics
from slitflow.folders.case import CASE_FILES
from slitflow.prepare import deck, fingerprint
from slitflow.prepare.barrier import Barrier, barrier_mesh, plane_mesh, write_stl
from slitflow.prepare.bed import append_bed, bed_positions
from slitflow.prepare.contact import contact_settings
from slitflow.prepare.contacts import contact_section
from slitflow.prepare.packing import (
    block_positions,
    footprint,
    packing_fraction,
    poured_positions,
    settle_plan,
    write_data_file,
)
from slitflow.prepare.pour import poured_graded
from slitflow.prepare.user_mesh import check_user_mesh, read_user_mesh, shut_openings
from slitflow.study import grading
from slitflow.study.derive import (
    APPROACH_GAUGE_HALF_LENGTH_D,
    APPROACH_GAUGE_UPSTREAM_D,
    GRAVITY,
    contact_input,
    contact_times,
    steps,
    timestep,
)
from slitflow.study.load import StudyError
from slitflow.study.typed import Case

DECK = CASE_FILES["deck"]
RESUME_DECK = CASE_FILES["resume_deck"]
#: The files the deck reads and writes, as the templates and case.json name them.
FILES = {k: CASE_FILES[k] for k in ("data", "barrier", "gauge", "sink", "dump", "series",
                                    "passed_particles", "restart", "final_restart",
                                    "restart_book")}
SETTLE_FILE = CASE_FILES["settle"]  # settled packing: the block as measured when the gate opens
BED_DUMP = CASE_FILES["bed_end"]  # rough bed: the fixed grains at the end of the run


@dataclass
class CaseFiles:
    """Everything a case folder holds after ``prepare``: relative path -> bytes."""

    case_id: str
    files: dict[str, bytes] = field(default_factory=dict)
    manifest: dict = field(default_factory=dict)

    def digest(self) -> str:
        """The input hash (:func:`slitflow.prepare.fingerprint.input_digest`): the decks as
        LIGGGHTS reads them, every other file as bytes, case.json left out."""
        return fingerprint.input_digest(self.files)

    def legacy_digest(self) -> str:
        """The earlier input hash (every file as bytes), which older archives hold."""
        return fingerprint.legacy_digest(self.files)


def make_barrier(case: dict | Case) -> Barrier:
    """The case's barrier: slits, or the declared openings. The closed reference is the
    generated closed plate, or for a user mesh that mesh with its openings shut; a user mesh's
    x span is its own (which :func:`_user_mesh` checks against ``geometry.barrier_x`` and
    ``geometry.barrier_thickness``)."""
    c = _typed(case)
    g, b = c.geometry, c.barrier
    if b.mesh is not None:
        x, x_end = _user_mesh(c)[2]
        closed = c.case.closed
        return Barrier(x=x, width=g.width, height=g.height, thickness=x_end - x,
                       slit_width=c.case.slit_width, slit_count=len(b.openings),
                       openings=() if closed else tuple(b.openings), mesh=b.mesh,
                       shut=tuple(b.openings) if closed else ())
    if b.openings and not c.case.closed:
        return Barrier(x=g.barrier_x, width=g.width, height=g.height,
                       thickness=g.barrier_thickness, slit_width=c.case.slit_width,
                       slit_count=len(b.openings), openings=tuple(b.openings))
    return Barrier(x=g.barrier_x, width=g.width, height=g.height,
                   thickness=g.barrier_thickness, slit_width=c.case.slit_width,
                   slit_count=b.slit_count, slit_spacing=b.slit_spacing,
                   shut=tuple(b.openings) if b.openings else ())


#: How far [D, D50 for a distribution] a user mesh's upstream face and thickness may be from
#: geometry.barrier_x and geometry.barrier_thickness (CAD rounding, float32 STL).
MESH_POSITION_TOLERANCE_D = 0.01


def _user_mesh(c: Case) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """The user's barrier mesh, read and checked against the case's domain, position and
    openings."""
    g = c.geometry
    points, tris = read_user_mesh(c.barrier.mesh)
    d = grading.reference_diameter(c.to_dict()["particles"])
    span = check_user_mesh(c.barrier.mesh, points, tris, length=g.length, width=g.width,
                           height=g.height, block_front=g.block_front, gauge_x=gauge_x(c),
                           openings=c.barrier.openings, barrier_x=g.barrier_x,
                           thickness=g.barrier_thickness,
                           position_tolerance=MESH_POSITION_TOLERANCE_D * d)
    return points, tris, span


def barrier_surface(c: Case, barrier: Barrier) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of the barrier the deck loads: the user's mesh (its openings
    shut for the closed reference) or the generated."""
    if barrier.mesh is not None:  # vertices a hair outside (float32 STL) onto the box's faces
        g = c.geometry
        points, tris = _user_mesh(c)[:2]
        if barrier.shut:
            points, tris = shut_openings(points, tris, barrier.shut)
        return np.clip(points, 0.0, [g.length, g.width, g.height]), tris
    return barrier_mesh(barrier)


def _typed(case: dict | Case) -> Case:
    return case if isinstance(case, Case) else Case.from_dict(case)


def gauge_x(c: Case) -> float:
    """x of the counting plane: ``gauge_offset`` downstream of the barrier's downstream face."""
    g = c.geometry
    return g.barrier_x + g.barrier_thickness + g.gauge_offset


def _stl_bytes(points: np.ndarray, tris: np.ndarray) -> bytes:
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "m.stl"
        write_stl(p, points, tris)
        return p.read_bytes()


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


def _grains(case: dict, c: Case) -> Grains:
    """Initial grain centres: the lattice block, or the column poured for settling; for a
    distribution, the grains drawn to the target mass and poured."""
    if grading.is_graded(case["particles"]):
        classes = grading.draw(case["particles"], c.case.seed)
        if not np.any(classes == 0):
            # LIGGGHTS 3.8 refuses a granular system whose lowest atom type is not 1
            raise StudyError([f"particles.size_classes = {c.particles.size_classes}: the "
                              f"smallest size class drew no grain in case {c.case.id} "
                              f"(LIGGGHTS needs atom type 1); use fewer classes or a larger "
                              f"particles.mass"])
        sizes = np.asarray(grading.grading(case["particles"]).diameters)
        pos, order = poured_graded(case, c.case.seed, sizes[classes])
        classes = classes[order]
        return Grains(pos, sizes[classes], classes + 1,
                      grading.summary(case["particles"], classes))
    if c.particles.packing == "settled":
        return Grains(poured_positions(case, c.case.seed))
    return Grains(block_positions(case, c.case.seed))


def _data_bytes(c: Case, grains: Grains) -> bytes:
    g, p = c.geometry, c.particles
    pos = grains.positions
    top = g.height if g.lid else 3.0 * g.height
    if p.packing == "settled":  # the poured column may stand above the lid until it settles
        top = max(top, float(pos[:, 2].max()) + 1.5 * (grains.d_max or p.diameter))
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "particles.data"
        if grains.types is None:
            write_data_file(f, pos, p.diameter, p.density, (g.length, g.width, top))
        else:
            write_data_file(f, pos, grains.diameters, p.density, (g.length, g.width, top),
                            types=grains.types, ntypes=grains.wall_type)
        return f.read_bytes()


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
                   bed: dict | None = None) -> dict:
    """Everything the deck templates reference. Numbers stay numbers; the only strings are
    fixed file names and the contact-model words assembled by :mod:`slitflow.prepare.contact`.
    ``settle`` is the settled packing's plan (:func:`slitflow.prepare.packing.settle_plan`); the
    resume deck is rendered without it, because a case resumes only after its gate opened.
    ``bed`` is a rough bed's first and last grain id (:mod:`slitflow.prepare.bed`), None for the
    flat floor; with it the moving grains are the group ``flow``, else ``all``."""
    c = _typed(case)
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
        "contacts": contact_section(out.contacts, g.length, g.width, g.height, g.lid),
        "settings": settings,  # for the manifest; no template renders it
    }


def build_case(case: dict) -> CaseFiles:
    """All files of one case folder, in memory."""
    c = _typed(case)
    g = c.geometry
    dt, dt_how = timestep(case)
    barrier = make_barrier(c)
    cf = CaseFiles(c.case.id)
    cf.files[FILES["barrier"]] = _stl_bytes(*barrier_surface(c, barrier))
    cf.files[FILES["gauge"]] = _stl_bytes(*plane_mesh(gauge_x(c), g.width, g.height))
    if c.run.delete_distance > 0:
        sink_x = gauge_x(c) + c.run.delete_distance
        cf.files[FILES["sink"]] = _stl_bytes(*plane_mesh(sink_x, g.width, g.height))
    grains = _grains(case, c)
    bed = None
    if g.bed == "rough":
        d_bed = g.bed_diameter or grading.reference_diameter(case["particles"])
        grains.positions[:, 2] += d_bed  # the released grains start on top of the bed
        sites = bed_positions(g.length, g.width, d_bed, g.bed_coverage,
                              (barrier.x, barrier.x + barrier.thickness), c.case.seed)
        data, first = append_bed(_data_bytes(c, grains), sites, d_bed, c.particles.density,
                                 grains.wall_type)
        cf.files[FILES["data"]] = data
        bed = {"count": len(sites), "diameter": d_bed, "first_id": first,
               "last_id": first + len(sites) - 1, "coverage_target": g.bed_coverage,
               "coverage": len(sites) * math.pi * d_bed**2 / 4.0 / (g.length * g.width),
               "mass": len(sites) * physics.sphere_mass(d_bed, c.particles.density),
               "lift": d_bed, "dump": BED_DUMP, "atom_type": grains.wall_type}
    else:
        cf.files[FILES["data"]] = _data_bytes(c, grains)
    plan = None
    if c.particles.packing == "settled":
        plan = settle_plan(case, grains.positions, GRAVITY, c.case.slope, grains.diameters)
    ctx = render_context(case, dt, barrier, False, plan, grains, bed)
    cf.files[DECK] = deck.render("in.slitflow.j2", ctx).encode()
    cf.files[RESUME_DECK] = deck.render("in.resume.j2",
                                          dict(ctx, resume=True, settle=None)).encode()
    settings = ctx["settings"]
    times = contact_times(case, c.contact.model, c.case.slope)
    hashes = {name: hashlib.sha256(data).hexdigest() for name, data in sorted(cf.files.items())}
    manifest = {
        "id": cf.case_id,
        "slitflow_version": __version__,
        "liggghts_version": liggghts.version(),
        "parameters": {k: v for k, v in case.items() if k != "case"},
        "case": case["case"],
        "derived": {
            "timestep": dt,
            "timestep_choice": dt_how,
            "contact_times": times,
            "contact": settings.derived,
            "pair_style": f"gran {settings.models} {settings.keywords}",
            "properties": [{"name": p.name, "style": p.style, "values": list(p.values)}
                           for p in settings.properties],
            "steps": ctx["steps"],
            "gravity_vector": ctx["gravity_vector"],
            "barrier": barrier.describe(),
            "gauge_x": ctx["gauge"]["x"],
            "packing_fraction": packing_fraction(case),
            "released_mass": c.particles.count * settings.derived["mass"],
            "grain_mass": settings.derived["mass"],
        },
        "files": dict(FILES, deck=DECK, resume_deck=RESUME_DECK),
        "hashes": hashes,
    }
    if ctx["contacts"] is not None:  # output.contacts: what the deck dumps, column by column
        manifest["derived"]["contacts"] = ctx["contacts"]
    if bed is not None:  # not released mass: frozen, left out of every count
        manifest["derived"]["bed"] = bed
    if grains.summary is not None:
        # a distribution: the grains drawn to the target mass; grain_mass is the D50 sphere's
        # (the metrics' "one grain" tolerance), the per-grain masses are in the dump
        manifest["derived"]["grading"] = grains.summary
        manifest["derived"]["released_mass"] = grains.summary["released_mass"]
        manifest["derived"]["grain_mass"] = physics.sphere_mass(
            grains.summary["d50"], c.particles.density)
        manifest["derived"]["packing_fraction"] = plan["solid_volume"] / (
            g.block_length * g.block_width * g.block_height)
    if plan is not None:
        # planned here; measured when the gate opens, in post/settle.txt (SETTLE_FILE)
        manifest["derived"]["settle"] = dict(
            plan, min_steps=ctx["settle"]["steps"]["min"], max_steps=ctx["settle"]["steps"]["max"],
            ke=ctx["settle"]["ke"], gravity=ctx["settle"]["gravity"],
            gravity_vector=ctx["settle"]["gravity_vector"])
        manifest["files"]["settle"] = SETTLE_FILE
    cf.manifest = manifest
    manifest["input_hash"] = cf.digest()
    cf.files[CASE_FILES["case_json"]] = (json.dumps(manifest, indent=2, sort_keys=False)
                                         + "\n").encode()
    return cf


def json_bytes(obj) -> bytes:
    buf = io.StringIO()
    json.dump(obj, buf, indent=2)
    buf.write("\n")
    return buf.getvalue().encode()
