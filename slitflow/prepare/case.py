"""One case: its geometry, derived quantities, rendered decks and the files of its folder.

:func:`build_case` is pure (no disk access): it turns a resolved case parameter set into the
bytes of every file the case folder holds, so that ``prepare`` can validate and hash
everything before it writes anything, and compare with what is already on disk. The decks are
rendered from :func:`slitflow.prepare.context.render_context`.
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

from slitflow import __version__, liggghts, mpi_grid, physics
from slitflow.folders.case import CASE_FILES
from slitflow.physics import GRAVITY
from slitflow.prepare import deck, fingerprint
from slitflow.prepare.barrier import Barrier, barrier_mesh, plane_mesh, write_stl
from slitflow.prepare.bed import append_bed, bed_positions
from slitflow.prepare.context import (
    BED_DUMP,
    DECK,
    FILES,
    RESUME_DECK,
    SETTLE_FILE,
    Grains,
    gauge_x,
    is_free_field,
    render_context,
    typed_case,
)
from slitflow.prepare.inflow import INFLOW_LOG, INLET_MESH, expected_grading, inflow_plan
from slitflow.prepare.packing import (
    block_positions,
    packing_fraction,
    poured_positions,
    settle_plan,
    write_data_file,
)
from slitflow.prepare.pour import poured_graded
from slitflow.prepare.user_mesh import check_user_mesh, read_user_mesh, shut_openings
from slitflow.study import grading
from slitflow.study import inflow as inflow_spec
from slitflow.study.derive import contact_times, timestep
from slitflow.study.load import StudyError
from slitflow.study.typed import Case

__all__ = ["CaseFiles", "barrier_surface", "build_case", "json_bytes", "make_barrier"]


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
    c = typed_case(case)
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


def _stl_bytes(points: np.ndarray, tris: np.ndarray) -> bytes:
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "m.stl"
        write_stl(p, points, tris)
        return p.read_bytes()


def _grains(case: dict, c: Case) -> Grains:
    """Initial grain centres: the lattice block, or the column poured for settling; for a
    distribution, the grains drawn to the target mass and poured. An inflow starts empty
    (a distribution's size classes are its atom types all the same)."""
    if inflow_spec.is_inflow(case):
        if not grading.is_graded(case["particles"]):
            return Grains(np.zeros((0, 3)))
        mass = sum(piece.mass for piece in inflow_spec.pieces(case))
        return Grains(np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=np.int64),
                      expected_grading(case["particles"], mass))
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
    if p.packing == "settled" and len(pos):  # a poured column may stand above the lid
        top = max(top, float(pos[:, 2].max()) + 1.5 * (grains.d_max or p.diameter))
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "particles.data"
        if grains.types is None:
            write_data_file(f, pos, p.diameter, p.density, (g.length, g.width, top))
        else:
            write_data_file(f, pos, grains.diameters, p.density, (g.length, g.width, top),
                            types=grains.types, ntypes=grains.wall_type)
        return f.read_bytes()


def build_case(case: dict) -> CaseFiles:
    """All files of one case folder, in memory.

    Parameters
    ----------
    case : dict
        One resolved case (an element of :func:`slitflow.study.expand`).

    Returns
    -------
    CaseFiles
        Relative path -> bytes of every file (decks, packing, meshes, ``case.json``) and the
        manifest (``case.json`` as a dict).

    Notes
    -----
    The steps: the barrier and the planes, the grains (and a rough bed under them), the settle
    plan, the decks rendered from one context, then ``case.json`` with what was derived and
    the input hash of everything else.
    """
    c = typed_case(case)
    dt, dt_how = timestep(case)
    barrier = make_barrier(c)
    cf = CaseFiles(c.case.id)
    _mesh_files(cf, c, barrier)
    grains = _grains(case, c)
    bed = _packing_files(cf, case, c, barrier, grains)
    plan = None
    inflow = inflow_plan(case, dt)
    if c.particles.packing == "settled" and inflow is None:
        plan = settle_plan(case, grains.positions, GRAVITY, c.case.slope, grains.diameters)
    ctx = render_context(case, dt, barrier, False, plan, grains, bed, inflow)
    cf.files[DECK] = deck.render("in.slitflow.j2", ctx).encode()
    cf.files[RESUME_DECK] = deck.render("in.resume.j2",
                                          dict(ctx, resume=True, settle=None)).encode()
    hashes = {name: hashlib.sha256(data).hexdigest() for name, data in sorted(cf.files.items())}
    manifest = {
        "id": cf.case_id,
        "slitflow_version": __version__,
        "liggghts_version": liggghts.version(),
        "parameters": {k: v for k, v in case.items() if k != "case"},
        "case": case["case"],
        "derived": _derived(case, c, dt, dt_how, ctx, barrier, grains, bed, plan),
        "files": {k: v for k, v in dict(FILES, deck=DECK, resume_deck=RESUME_DECK).items()
                  if k != "barrier" or FILES["barrier"] in cf.files},
        "hashes": hashes,
    }
    if plan is not None:
        manifest["files"]["settle"] = SETTLE_FILE
    if inflow is not None:
        manifest["files"].update(inlet=INLET_MESH, inflow=INFLOW_LOG)
    cf.manifest = manifest
    manifest["input_hash"] = cf.digest()
    cf.files[CASE_FILES["case_json"]] = (json.dumps(manifest, indent=2, sort_keys=False)
                                         + "\n").encode()
    return cf


def _mesh_files(cf: CaseFiles, c: Case, barrier: Barrier) -> None:
    """The barrier (none for a barrier-less case), the counting plane and (with a sink) the
    deleting plane, as STL."""
    g = c.geometry
    if not is_free_field(c):
        cf.files[FILES["barrier"]] = _stl_bytes(*barrier_surface(c, barrier))
    cf.files[FILES["gauge"]] = _stl_bytes(*plane_mesh(gauge_x(c), g.width, g.height))
    if inflow_spec.is_inflow(c.to_dict()):  # the insertion face: the inlet section
        cf.files[INLET_MESH] = _stl_bytes(*plane_mesh(inflow_spec.inlet_x(c.to_dict()), g.width,
                                                      c.release.depth))
    if c.run.delete_distance > 0:
        sink_x = gauge_x(c) + c.run.delete_distance
        cf.files[FILES["sink"]] = _stl_bytes(*plane_mesh(sink_x, g.width, g.height))


def _packing_files(cf: CaseFiles, case: dict, c: Case, barrier: Barrier,
                   grains: Grains) -> dict | None:
    """``particles.data``: the released grains, on top of a rough bed's fixed grains when
    there is one; returns the bed's record (None for the flat floor)."""
    g = c.geometry
    if g.bed != "rough":
        cf.files[FILES["data"]] = _data_bytes(c, grains)
        return None
    d_bed = g.bed_diameter or grading.reference_diameter(case["particles"])
    grains.positions[:, 2] += d_bed  # the released grains start on top of the bed
    sites = bed_positions(g.length, g.width, d_bed, g.bed_coverage,
                          (barrier.x, barrier.x + barrier.thickness), c.case.seed)
    data, first = append_bed(_data_bytes(c, grains), sites, d_bed, c.particles.density,
                             grains.wall_type)
    cf.files[FILES["data"]] = data
    return {"count": len(sites), "diameter": d_bed, "first_id": first,
            "last_id": first + len(sites) - 1, "coverage_target": g.bed_coverage,
            "coverage": len(sites) * math.pi * d_bed**2 / 4.0 / (g.length * g.width),
            "mass": len(sites) * physics.sphere_mass(d_bed, c.particles.density),
            "lift": d_bed, "dump": BED_DUMP, "atom_type": grains.wall_type}


def _derived(case: dict, c: Case, dt: float, dt_how: str, ctx: dict, barrier: Barrier,
             grains: Grains, bed: dict | None, plan: dict | None) -> dict:
    """``case.json: derived``, the table :class:`slitflow.folders.Derived` reads back."""
    settings = ctx["settings"]
    derived = {
        "timestep": dt,
        "timestep_choice": dt_how,
        "contact_times": contact_times(case, c.contact.model, c.case.slope),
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
    }
    if ctx["free_field"] is not None:  # no barrier: barrier is where it would stand
        derived["free_field"] = {k: ctx["free_field"][k] for k in ("lo", "hi", "length",
                                                                   "width", "radius")}
    if c.run.processor_grid == "auto":  # the grains' regions the runner chooses the grid from
        inflow = ctx["inflow"]
        if inflow is not None:
            d_max = inflow_spec.d_max(case["particles"])
        elif grains.diameters is not None:
            d_max = float(np.max(grains.diameters))
        else:
            d_max = c.particles.diameter
        derived["processor_grid"] = mpi_grid.record(mpi_grid.case_model(
            c, ctx["gauge"]["x"], ctx["neighbor_skin"], d_max,
            bed["lift"] if bed is not None else 0.0, inlet=inflow))
    if ctx["contacts"] is not None:  # output.contacts: what the deck dumps, column by column
        derived["contacts"] = ctx["contacts"]
    if ctx["barrier_pressure"] is not None:  # output.barrier_pressure: files and columns
        derived["barrier_pressure"] = ctx["barrier_pressure"]
    if bed is not None:  # not released mass: frozen, left out of every count
        derived["bed"] = bed
    if grains.summary is not None:
        # a distribution: the grains drawn to the target mass; grain_mass is the D50 sphere's
        # (the metrics' "one grain" tolerance), the per-grain masses are in the dump
        g = c.geometry
        derived["grading"] = grains.summary
        derived["released_mass"] = grains.summary["released_mass"]
        derived["grain_mass"] = physics.sphere_mass(grains.summary["d50"], c.particles.density)
        if plan is not None:
            derived["packing_fraction"] = plan["solid_volume"] / (
                g.block_length * g.block_width * g.block_height)
    if ctx["inflow"] is not None:
        derived.update(_inflow_record(ctx["inflow"]))
    if plan is not None:
        # planned here; measured when the gate opens, in post/settle.txt (SETTLE_FILE)
        st = ctx["settle"]
        derived["settle"] = dict(plan, min_steps=st["steps"]["min"], max_steps=st["steps"]["max"],
                                 ke=st["ke"], gravity=st["gravity"],
                                 gravity_vector=st["gravity_vector"])
    return derived


def _inflow_record(plan: dict) -> dict:
    """What ``case.json: derived`` says of an inflow: ``inflow`` (discharge, velocity, depth,
    Froude number and solid fraction at the inlet, the delivered mass, the insertion's end),
    and the released mass as the grains LIGGGHTS will insert (an inflow has no block, so no
    packing fraction)."""
    keep = ("x", "depth", "width", "area", "velocity", "froude", "discharge", "hydrograph",
            "hydrograph_shape", "solid_fraction", "insert_every", "extrude_length",
            "mean_grain_mass", "target_mass", "expected_mass", "expected_count", "start_time",
            "end_time", "end_step")
    record = {k: plan[k] for k in keep}
    record["inserts"] = [{k: i[k] for k in ("id", "start", "start_time", "end_time",
                                             "massrate", "mass", "count", "solid_fraction")}
                         for i in plan["inserts"]]
    return {"inflow": record, "released_mass": plan["expected_mass"],
            "packing_fraction": None}


def json_bytes(obj) -> bytes:
    buf = io.StringIO()
    json.dump(obj, buf, indent=2)
    buf.write("\n")
    return buf.getvalue().encode()
