"""The study-file schema: every field with its type, unit, default, allowed range and meaning.

The schema is data, not code, so that validation, ``prepare --show`` and ``docs/study-file.md``
all come from one table and cannot drift apart. Defaults reproduce Table 1 of Marchelli,
Leonardi & Pirulli (see ``docs/study-file.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

ALL = object()  # marker: no bound


@dataclass(frozen=True)
class Field:
    """One study-file field. ``kind`` is one of float, int, bool, str, floats, ints, strs, seeds,
    rects (a list of {y = [lo, hi], z = [lo, hi]} tables), pairs (a list of [a, b] number
    pairs, each number >= ``lo``)."""

    path: str
    kind: str
    default: Any
    unit: str
    doc: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False  # lower bound excluded
    hi_open: bool = False
    choices: tuple[str, ...] | None = None
    optional: bool = False  # may be absent (None) after resolution

    @property
    def section(self) -> str:
        return self.path.split(".", 1)[0]

    @property
    def key(self) -> str:
        return self.path.split(".", 1)[1]

    def range_text(self) -> str:
        """The allowed range in words, for error messages and the docs."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "pairs":
            return "non-empty list of [time, discharge] pairs of numbers >= 0"
        if self.kind == "rects":
            return "non-empty list of {y = [lo, hi], z = [lo, hi]} inside the channel, not " \
                   "overlapping"
        if self.lo is None and self.hi is None:
            return {"bool": "true or false", "str": "any text"}.get(self.kind, "any value")
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        left = "(" if (self.lo_open or self.lo is None) else "["
        right = ")" if (self.hi_open or self.hi is None) else "]"
        return f"in {left}{lo}, {hi}{right}"


F = Field
SLOPES = [10.0, 20.0, 30.0, 35.0, 40.0]
SLIT_OVER_R = [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]

FIELDS: tuple[Field, ...] = (
    # ---- study ---------------------------------------------------------------------------
    F("study.name", "name", "paper", "-", "Study name (letters, digits, _ . -; at most 64); "
      "the default output folder is runs/<name>."),
    F("study.description", "str", "", "-", "Free text, copied into study.json (never a deck)."),
    # ---- geometry (Table 1) ----------------------------------------------------------------
    F("geometry.length", "float", 20.0, "m", "Domain length along the channel (x).",
      lo=0.0, lo_open=True),
    F("geometry.width", "float", 2.10, "m", "Channel width (y).", lo=0.0, lo_open=True),
    F("geometry.height", "float", 1.35, "m", "Domain height normal to the bed (z); the lid.",
      lo=0.0, lo_open=True),
    F("geometry.block_length", "float", 4.60, "m", "Released block length (x).",
      lo=0.0, lo_open=True),
    F("geometry.block_width", "float", 1.90, "m", "Released block width (y), centred.",
      lo=0.0, lo_open=True),
    F("geometry.block_height", "float", 1.00, "m", "Released block height (z), on the bed.",
      lo=0.0, lo_open=True),
    F("geometry.block_front", "float", 4.725, "m", "x of the block's downstream face.",
      lo=0.0, lo_open=True),
    F("geometry.barrier_x", "float", 8.00, "m", "x of the barrier's upstream face.",
      lo=0.0, lo_open=True),
    F("geometry.barrier_thickness", "float", 0.0, "m",
      "Barrier thickness; 0 is a thin plate (one surface).", lo=0.0),
    F("geometry.gauge_offset", "float", 0.5, "m",
      "Distance downstream of the barrier's face of the plane counting passed mass.",
      lo=0.0, lo_open=True),
    F("geometry.lid", "bool", True, "-",
      "Close the domain with a lid at z = height (without it grains overtop at 40 deg)."),
    F("geometry.bed", "str", "flat", "-",
      "The channel floor: the flat wall (flat) or a rough bed of fixed grains resting on it "
      "(rough): a monolayer of bed_diameter spheres at bed_coverage, seeded by the case's "
      "packing seed, frozen in place, with the walls' contact properties; they are not "
      "released, retained or passed mass (docs/deck.md).",
      choices=("flat", "rough")),
    F("geometry.bed_diameter", "float", None, "m",
      "Rough bed: diameter of the fixed grains; absent = particles.diameter (D50 for a "
      "distribution).",
      lo=0.0, lo_open=True, optional=True),
    F("geometry.bed_coverage", "float", 0.5, "-",
      "Rough bed: fraction of the floor's area covered by the fixed grains' projected discs "
      "(0.9069 is the hexagonal close packing the grains are drawn from).",
      lo=0.0, lo_open=True, hi=0.9069),
    # ---- barrier outlets -------------------------------------------------------------------
    F("barrier.slit_count", "int", 1, "-", "Number of slits, placed symmetrically about the "
      "channel centre.", lo=1, hi=20),
    F("barrier.slit_spacing", "float", 0.0, "m",
      "Centre-to-centre spacing of adjacent slits (needed when slit_count > 1).", lo=0.0),
    F("barrier.openings", "rects", None, "m",
      "Openings as rectangles in the barrier's plane, a list of {y = [y_low, y_high], z = "
      "[z_low, z_high]} (y across the channel, z above the bed): a bottom slot, a window, "
      "slits of unequal width. Replaces slit_count/slit_spacing and the sweep's outlet widths "
      "(one open case per slope and contact setting, id theta<slope>_open); the plate is "
      "geometry.barrier_thickness thick and spans the channel's width and height.",
      optional=True),
    F("barrier.mesh", "str", None, "-",
      "A barrier mesh from CAD: an STL file (ASCII or binary, metres, the channel frame), "
      "relative to the study file's folder; its openings must be declared in "
      "barrier.openings. prepare checks that it loads, lies inside the domain downstream of "
      "the block and upstream of the gauge plane, that its upstream face and thickness are "
      "geometry.barrier_x and geometry.barrier_thickness (within 1 % of D), and that no "
      "triangle crosses an opening. The closed reference is the same mesh with its openings "
      "shut (a lid over each in the plane of its upstream face).",
      optional=True),
    F("barrier.kind", "str", "rigid", "-",
      "rigid: the barrier described above stands at geometry.barrier_x. none: no barrier, "
      "the flow passes freely over the whole channel (the free-field flow): the deck has no "
      "barrier mesh, keeps the counting gauge and the sink, and records the free-field gauge "
      "around geometry.barrier_x in the series (docs/metrics.md); the sweep's outlet widths "
      "and closed reference then give one case per slope, contact setting, sweep.fields "
      "point and replicate, id theta<slope>_free.", choices=("rigid", "none")),
    # ---- particles -------------------------------------------------------------------------
    F("particles.count", "int", 7640, "-", "Number of monodisperse spheres released.",
      lo=1, hi=10_000_000),
    F("particles.diameter", "float", 0.1, "m", "Sphere diameter D.", lo=0.0, lo_open=True),
    F("particles.density", "float", 2500.0, "kg/m3", "Grain density.", lo=0.0, lo_open=True),
    F("particles.jitter", "float", 0.0, "-",
      "Random displacement of each lattice site, as a fraction of the gap between spheres.",
      lo=0.0, hi=1.0),
    F("particles.seed", "int", 12345, "-",
      "Base seed of the packing (lattice-site deletion and jitter, or the poured positions); "
      "replicate k adds k.", lo=1, hi=2**31 - 1),
    F("particles.packing", "str", "lattice", "-",
      "Released block: a cubic lattice with seeded deletions (exact, instant, but its bottom "
      "layer rolls on the bed like a bearing) or grains poured in random layers above the "
      "block's footprint and settled by LIGGGHTS behind a gate at block_front, removed at "
      "t = 0 (a random packing in contact with the bed, at the cost of a settle stage).",
      choices=("lattice", "settled")),
    F("particles.settle_gravity", "str", "normal", "-",
      "Settled packing: settle under the bed-normal part g cos(theta) of gravity, the "
      "downslope part switched on as the gate opens (a flat-topped block of the same shape at "
      "every slope, like the lattice), or under the full tilted gravity (above the angle of "
      "repose the column slumps against the gate into a wedge, which may not fit under the "
      "lid).", choices=("normal", "tilted")),
    F("particles.settle_ke", "float", 1.0e-5, "-",
      "Settled packing: the gate opens once the grains' mean kinetic energy is below this "
      "fraction of m g D (1e-5: an rms speed of 1.4 % of sqrt(g D)), checked every "
      "run.check_interval after the poured column's free fall.", lo=0.0, lo_open=True, hi=1.0),
    F("particles.settle_max_time", "float", 5.0, "s",
      "Settled packing: longest settling; the gate opens then even if settle_ke is not "
      "reached (post/settle.txt records the kinetic energy it opened at).",
      lo=0.0, lo_open=True),
    F("particles.distribution", "str", "monodisperse", "-",
      "Grain sizes: one diameter (monodisperse), or a curve of mass fraction passing: "
      "uniform in [d_min, d_max], lognormal (d50, spread, truncated to [d_min, d_max]) or a "
      "laboratory sieve curve (sieve_sizes, sieve_passing), drawn in size_classes classes "
      "(atom types 1..K). A released block of a distribution needs packing = 'settled'.",
      choices=("monodisperse", "uniform", "lognormal", "sieve")),
    F("particles.mass", "float", None, "kg", "Distribution: the released mass the grains are "
      "drawn to (the count follows); absent = count spheres of diameter (Table 1: 10 000 kg).",
      lo=0.0, lo_open=True, optional=True),
    F("particles.d_min", "float", None, "m", "Distribution (uniform, lognormal): smallest "
      "grain diameter.", lo=0.0, lo_open=True, optional=True),
    F("particles.d_max", "float", None, "m", "Distribution (uniform, lognormal): largest "
      "grain diameter.", lo=0.0, lo_open=True, optional=True),
    F("particles.d50", "float", None, "m", "Lognormal: the mass-median diameter D50.",
      lo=0.0, lo_open=True, optional=True),
    F("particles.spread", "float", None, "-", "Lognormal: standard deviation of ln D by mass "
      "(0.5: D84/D50 = 1.65).", lo=0.0, lo_open=True, hi=3.0, optional=True),
    F("particles.sieve_sizes", "floats", None, "m", "Sieve curve: the sieve sizes, strictly "
      "increasing; the first and last bound the distribution.", lo=0.0, lo_open=True,
      optional=True),
    F("particles.sieve_passing", "floats", None, "-", "Sieve curve: mass fraction passing "
      "each sieve size, strictly increasing (rescaled to 0 at the first size and 1 at the "
      "last; interpolated in log size).", lo=0.0, hi=1.0, optional=True),
    F("particles.size_classes", "int", 8, "-", "Distribution: number of size classes "
      "(geometric in size; each one diameter and one LIGGGHTS atom type, so that every pair "
      "of sizes has its exact contact damping).", lo=2, hi=30),
    # ---- release: the block, or an inflow through an inlet section (docs/inflow.md) --------
    F("release.mode", "str", "block", "-",
      "How the grains enter: the released block of [geometry] and [particles] (block), or a "
      "prescribed approach flow inserted through the inlet section at release.inlet_x into an "
      "empty channel (inflow: LIGGGHTS fix insert/stream; docs/inflow.md).",
      choices=("block", "inflow")),
    F("release.inlet_x", "float", None, "m",
      "Inflow: x of the inlet section (the insertion face, y across the channel, z from the "
      "bed to release.depth; the grains are placed in the volume extruded upstream of it); "
      "absent = 5 D_max, the insertion volume's length (4 D_max) plus one grain.",
      lo=0.0, lo_open=True, optional=True),
    F("release.depth", "float", None, "m", "Inflow: flow depth h at the inlet (required).",
      lo=0.0, lo_open=True, optional=True),
    F("release.velocity", "float", None, "m/s",
      "Inflow: velocity v of the inserted grains, along the bed (x); give it or "
      "release.froude, not both.", lo=0.0, lo_open=True, optional=True),
    F("release.froude", "float", None, "-",
      "Inflow: Froude number at the inlet, Fr = v / sqrt(g h cos theta), from which v "
      "follows at each slope; give it or release.velocity, not both.",
      lo=0.0, lo_open=True, optional=True),
    F("release.discharge", "float", None, "kg/s",
      "Inflow: mass discharge Q through the inlet, constant for the event (or give "
      "release.hydrograph).", lo=0.0, lo_open=True, optional=True),
    F("release.duration", "float", None, "s",
      "Inflow: length of the event at release.discharge; give at most one of duration, "
      "mass and volume (none: the mass of the Table-1 block, particles.count spheres of "
      "particles.diameter, or particles.mass for a distribution).",
      lo=0.0, lo_open=True, optional=True),
    F("release.mass", "float", None, "kg",
      "Inflow: total mass the event delivers at release.discharge (see release.duration).",
      lo=0.0, lo_open=True, optional=True),
    F("release.volume", "float", None, "m3",
      "Inflow: total solid volume the event delivers (mass / particles.density; see "
      "release.duration).", lo=0.0, lo_open=True, optional=True),
    F("release.hydrograph", "pairs", None, "s, kg/s",
      "Inflow: a hydrograph instead of release.discharge and the amount: a list of [time, "
      "discharge] pairs, times strictly increasing from >= 0, discharges >= 0; the event "
      "ends at the last time and delivers the integral (see release.hydrograph_shape).",
      lo=0.0, optional=True),
    F("release.hydrograph_shape", "str", "steps", "-",
      "Inflow: how the hydrograph's discharge runs between two times: piecewise constant "
      "(steps: each pair's discharge holds until the next time; the last pair's is not used) "
      "or piecewise linear (linear: inserted as 4 constant pieces per interval, each with "
      "the mass of the linear law over it).", choices=("steps", "linear")),
    # ---- contact -----------------------------------------------------------------------
    F("contact.model", "str", "hooke", "-", "Normal contact law: linear spring-dashpot "
      "(model hooke/stiffness) or Hertz (model hertz); tangential history always.",
      choices=("hooke", "hertz")),
    F("contact.kn", "float", 1.0e6, "N/m", "Normal stiffness kN (hooke).",
      lo=0.0, lo_open=True),
    F("contact.kt_over_kn", "float", 2.0 / 7.0, "-", "Tangential stiffness kS as a fraction "
      "of kN (hooke).", lo=0.0, lo_open=True, hi=10.0),
    F("contact.restitution", "float", 0.2, "-", "Particle-particle restitution coefficient.",
      lo=0.0, lo_open=True, hi=1.0),
    F("contact.restitution_wall", "float", 0.2, "-", "Particle-wall restitution coefficient.",
      lo=0.0, lo_open=True, hi=1.0),
    F("contact.friction", "float", 0.577, "-", "Particle-particle sliding friction mu_s.",
      lo=0.0, hi=10.0),
    F("contact.friction_wall", "float", 0.577, "-", "Particle-wall (and barrier) sliding "
      "friction.", lo=0.0, hi=10.0),
    F("contact.rolling", "str", "cdt", "-", "Rolling resistance model; cdt is the paper's "
      "Eq. 1.", choices=("off", "cdt", "epsd", "epsd2", "epsd3")),
    F("contact.rolling_friction", "float", 0.0678, "-",
      "Particle-particle rolling friction mu_r.", lo=0.0, hi=10.0),
    F("contact.rolling_friction_wall", "float", 0.1356, "-",
      "Particle-wall rolling friction (2 x particle-particle in the paper).", lo=0.0, hi=10.0),
    F("contact.rolling_viscous_damping", "float", 0.3, "-",
      "EPSD/EPSD3 viscous damping ratio eta_r.", lo=0.0, hi=10.0),
    F("contact.rolling_stiffness", "float", 2.25, "-",
      "EPSD3 rolling-stiffness prefactor (2.25 reproduces EPSD, Ai et al. 2011).",
      lo=0.0, lo_open=True, hi=100.0),
    F("contact.youngs_modulus", "float", 1.0e8, "Pa", "Grain Young's modulus (hertz).",
      lo=5.0e6, lo_open=True),
    F("contact.poisson_ratio", "float", 0.25, "-", "Grain Poisson's ratio (hertz).",
      lo=0.0, hi=0.5, hi_open=True),
    F("contact.wall_youngs_modulus", "float", 1.0e8, "Pa", "Wall Young's modulus (hertz).",
      lo=5.0e6, lo_open=True),
    F("contact.wall_poisson_ratio", "float", 0.25, "-", "Wall Poisson's ratio (hertz).",
      lo=0.0, hi=0.5, hi_open=True),
    F("contact.tangential_damping", "bool", True, "-",
      "Tangential dashpot (gamma_t = gamma_n) on or off."),
    F("contact.limit_force", "bool", False, "-", "Forbid attractive normal forces; raises the "
      "effective restitution (0.32 instead of 0.2 at e = 0.2), so off by default."),
    # ---- sweep ----------------------------------------------------------------------------
    F("sweep.slopes", "floats", SLOPES, "deg", "Channel inclinations theta.",
      lo=0.0, hi=90.0, hi_open=True),
    F("sweep.slit_over_r", "floats", SLIT_OVER_R, "-",
      "Outlet widths as S/r (r = D/2). Give this or slit_width, not both.",
      lo=0.0, lo_open=True, optional=True),
    F("sweep.slit_width", "floats", None, "m", "Outlet widths S in metres.",
      lo=0.0, lo_open=True, optional=True),
    F("sweep.rolling", "strs", None, "-", "Sweep the rolling model too (overrides "
      "contact.rolling).", choices=("off", "cdt", "epsd", "epsd2", "epsd3"), optional=True),
    F("sweep.model", "strs", None, "-", "Sweep the normal contact law too (overrides "
      "contact.model).", choices=("hooke", "hertz"), optional=True),
    F("sweep.closed_reference", "bool", True, "-",
      "Add a closed-barrier (S = 0) case per slope and contact setting, for F/F0."),
    F("sweep.free_field", "bool", False, "-",
      "Add a barrier-less companion (barrier.kind = 'none', id theta<slope>_free) per "
      "distinct flow: every case with the same inputs but the barrier (slope, contact "
      "setting, the sweep.fields point without its barrier.* fields, replicate) shares one. "
      "The report pairs each barrier case with it for the impact coefficients of the "
      "undisturbed flow at the barrier's position (alpha_ff, kappa_ff; docs/metrics.md)."),
    F("sweep.replicates", "int", 1, "-", "Repeat each case with packing seeds seed, seed+1, ...",
      lo=1, hi=1000),
    F("sweep.seeds", "ints", None, "-", "Explicit packing seeds of the replicates (overrides "
      "replicates).", lo=1, hi=2**31 - 1, optional=True),
    F("sweep.fields", "table", {}, "-",
      "Sweep any scalar field of the other sections too: a table of dotted field names and "
      "their values, e.g. \"contact.friction\" = [0.4, 0.577, 0.7]; each value is checked as if "
      "written in its own section. Not for the fields the axes above sweep (contact.model, "
      "contact.rolling, particles.seed) nor for [study] and [sweep]."),
    F("sweep.combine", "str", "product", "-",
      "How the sweep.fields axes combine with each other: every combination (product) or the "
      "i-th value of each together (zip: all of the same length). Either way the result "
      "multiplies the slopes x outlet widths x model x rolling x replicates.",
      choices=("product", "zip")),
    # ---- run control ----------------------------------------------------------------------
    F("run.end_time", "float", 60.0, "s", "Simulated time at which a case stops at the latest.",
      lo=0.0, lo_open=True),
    F("run.timestep", "float", None, "s", "Integration timestep; absent = derived from the "
      "damped contact time.", lo=0.0, lo_open=True, optional=True),
    F("run.timestep_factor", "float", 35.0, "-", "Steps per shortest contact duration when the "
      "timestep is derived (dt = t_c,min / factor). 35 is the coarsest whose Table-1 metrics "
      "stay inside the seed-to-seed spread at 50 and 100 (docs/performance.md); 20 does not.",
      lo=10.0, hi=10000.0),
    F("run.restitution_correction", "bool", True, "-", "Solve the linear law's damping so that "
      "the restitution of the contact as integrated at the chosen timestep equals the input "
      "(the closed form holds only as dt -> 0; the gap is 3 % at t_c/50, 8 % at t_c/20)."),
    F("run.halt_ke", "float", 1.0e-3, "J", "Halt when the kinetic energy of the grains in the "
      "domain stays below this ...", lo=0.0),
    F("run.halt_grains", "str", "retained", "-", "Which grains the halt watches: those upstream "
      "of the gauge (retained; passed grains piling up downstream keep moving long after the "
      "deposit is at rest) or all in the domain.", choices=("retained", "all")),
    F("run.halt_time", "float", 1.0, "s", "... for this long (0 switches the halt off).",
      lo=0.0),
    F("run.check_interval", "float", 0.1, "s", "Simulated time between two halt checks "
      "(one LIGGGHTS run chunk).", lo=0.0, lo_open=True),
    F("run.delete_distance", "float", 0.0, "m", "Delete grains this far downstream of the "
      "gauge plane (0 = keep them); they stay counted as passed.", lo=0.0),
    F("run.sort_atoms", "bool", False, "-", "Sort the atoms in space every 1000 steps "
      "(atom_modify sort). Runs with the mesh fixes of LIGGGHTS 3.8 and gives the same flow "
      "statistics; 13 % less CPU late in a full-scale case, where the grains have mixed in "
      "memory (docs/performance.md). Off by default so that every case of a study renders the "
      "same deck as the cases already run and archived."),
    F("run.neighbor_skin", "float", 0.2, "-", "Neighbour-list skin as a fraction of D.",
      lo=0.01, hi=2.0),
    F("run.processor_grid", "str", "width", "-", "MPI processor grid of `slitflow run --np "
      "K`: cut the width into K slabs (width: processors 1 K 1, the deck of every case before "
      "it) or let the runner choose Px x Py x 1 from where the grains go and K (auto: "
      "slitflow/mpi_grid.py; LIGGGHTS 3.8 cannot re-balance, so the cuts are even and fixed). "
      "auto adds the -var px/py/pz lines to the deck and the model and choices to case.json "
      "(derived.processor_grid); the grid of each run is in status.json.",
      choices=("width", "auto")),
    # ---- output -------------------------------------------------------------------------
    F("output.dump_interval", "float", 0.5, "s", "Simulated time between particle dumps.",
      lo=0.0, lo_open=True),
    F("output.series_interval", "float", 0.005, "s",
      "Simulated time between rows of the force / passed-mass series.", lo=0.0, lo_open=True),
    F("output.thermo_interval", "float", 0.05, "s",
      "Simulated time between LIGGGHTS thermo lines (progress).", lo=0.0, lo_open=True),
    F("output.restart_interval", "float", 5.0, "s", "Simulated time between restart files.",
      lo=0.0, lo_open=True),
    F("output.contacts", "bool", False, "-", "Dump every contact force at each particle dump "
      "for the contact stress of slitflow fields (docs/fields.md): grain pairs "
      "(post/contacts_<step>.dump), grains on the barrier (post/wall_contacts_<step>.dump) "
      "and the force of each plane wall on each grain (post/wall_forces_<step>.dump). Off: "
      "the deck is the one without it, line for line."),
    F("output.barrier_pressure", "bool", False, "-", "Dump the load on the barrier face for "
      "the load-distribution metrics (docs/metrics.md): every grain contact on the barrier "
      "mesh with its point and force (post/barrier_contacts_<step>.dump) and the per-triangle "
      "force per area of fix mesh/surface/stress (post/barrier_<step>.vtk, also shown by "
      "slitflow paraview). Off: the deck is the one without it, line for line."),
    F("output.barrier_pressure_interval", "float", 0.0, "s", "Simulated time between two "
      "barrier-load dumps of output.barrier_pressure; 0 dumps them with the particles "
      "(output.dump_interval). A multiple of output.series_interval puts a dump on the step of "
      "the series' F_max.", lo=0.0),
)

BY_PATH: dict[str, Field] = {f.path: f for f in FIELDS}
SECTIONS: tuple[str, ...] = tuple(dict.fromkeys(f.section for f in FIELDS))


def defaults() -> dict[str, dict[str, Any]]:
    """The study every file starts from: Table 1 of the paper."""
    out: dict[str, dict[str, Any]] = {s: {} for s in SECTIONS}
    for f in FIELDS:
        value = f.default
        if isinstance(value, list):
            value = list(value)
        elif isinstance(value, dict):
            value = dict(value)
        out[f.section][f.key] = value
    return out
