"""A tiny real LIGGGHTS run whose output the ``slitflow.io`` tests parse.

Why a real run: the parser must read what LIGGGHTS actually writes (trailing spaces, ``%g``
numbers, zero-atom frames, shrinking counts as ``fix massflow/mesh ... delete_atoms yes`` removes
grains), not what we believe it writes. Its output is committed as a case folder
(docs/case-folder.md) in ``tests/data/liggghts_case`` (:data:`DATA_CASE`, made with
``python -m tests.io_fixtures tests/data/liggghts_case``), so the io tests read it without the
binary; ``tests/test_io_data.py`` runs the deck again and checks LIGGGHTS still writes exactly
those bytes. The run (108 grains, 7000 steps, under a second) produces:

* ``post/particles_<step>.dump`` every 1000 steps (contract columns), steps 0..7000; grains are
  deleted at the gauge (the grains that start between barrier and gauge go first); at step
  6000 all grains but one are deleted and the dump is restricted to ``id > 1``, so step 7000 is
  a frame with zero atoms;
* ``post/downstream.dump``: one file with many frames, another column order, only grains with
  ``vx > 0.5`` (``dump_modify thresh``), so the first frames (at rest) hold zero atoms;
* ``post/series.txt`` (``fix print``) and ``post/passed_particles.txt`` (``massflow/mesh file``);
* ``meshes/barrier.stl``, ``meshes/gauge.stl`` and a ``case.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from slitflow import liggghts
from slitflow.prepare import deck

DATA_CASE = Path(__file__).resolve().parent / "data" / "liggghts_case"
TIMESTEP = 5e-5
#: The steps of ``post/particles_<step>.dump`` and of the frames of ``post/downstream.dump``.
STEPS = list(range(0, 7001, 1000))
#: The files the run writes (the outputs committed in :data:`DATA_CASE`).
OUTPUTS = [f"post/particles_{s}.dump" for s in STEPS] + [
    "post/downstream.dump", "post/series.txt", "post/passed_particles.txt"]
DUMP_COLUMNS = "id type x y z vx vy vz omegax omegay omegaz radius mass".split()

#: After the header every deck shares (templates/partials/header.j2, no atom sorting); a
#: ``str.format`` template (``{dt}``), hence the doubled braces of the LIGGGHTS variables.
BODY = """\
read_data particles.data
neighbor 0.02 bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 2 1e6 1e6 1e6 1e6
fix m2 all property/global kt peratomtypepair 2 2.857e5 2.857e5 2.857e5 2.857e5
fix m3 all property/global gamman peratomtypepair 2 1000 700 700 700
fix m4 all property/global gammat peratomtypepair 2 1000 700 700 700
fix m5 all property/global coefficientFriction peratomtypepair 2 0.577 0.577 0.577 0.577
fix m6 all property/global coefficientRollingFriction peratomtypepair 2 0.0678 0.1356 0.1356 0.1356
pair_style gran model hooke/stiffness tangential history rolling_friction cdt
pair_coeff * *
timestep {dt}
fix grav all gravity 9.81 vector 0.5 0 -0.866
fix wfloor all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type 2 zplane 0.0
fix wlid all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type 2 zplane 1.35
fix wy0 all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type 2 yplane 0.0
fix wy1 all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type 2 yplane 2.1
fix wx0 all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type 2 xplane 0.0
fix wx1 all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type 2 xplane 3.0
fix barrier all mesh/surface/stress file meshes/barrier.stl type 2 reference_point 1.0 1.05 0.0
fix wbar all wall/gran model hooke/stiffness tangential history rolling_friction cdt mesh n_meshes 1 meshes barrier
fix gauge all mesh/surface file meshes/gauge.stl type 2
fix passed all massflow/mesh mesh gauge vec_side 1 0 0 count once delete_atoms yes file post/passed_particles.txt writeTime
fix integr all nve/sphere
thermo_style custom step time atoms ke f_barrier[1] f_passed[1] f_passed[2]
thermo 1000
thermo_modify lost ignore norm no
variable t equal time
variable fx equal f_barrier[1]
variable fy equal f_barrier[2]
variable fz equal f_barrier[3]
variable mx equal f_barrier[4]
variable my equal f_barrier[5]
variable mz equal f_barrier[6]
variable pm equal f_passed[1]
variable pn equal f_passed[2]
variable ke equal ke
variable na equal atoms
fix fout all print 100 "$(step) ${{t}} ${{fx}} ${{fy}} ${{fz}} ${{mx}} ${{my}} ${{mz}} ${{pm}} ${{pn}} ${{ke}} ${{na}}" file post/series.txt screen no title "step time fx fy fz mx my mz passed_mass passed_count ke natoms"
dump d all custom 1000 post/particles_*.dump id type x y z vx vy vz omegax omegay omegaz radius mass
dump d2 all custom 1000 post/downstream.dump x y z id radius vx vy vz type mass
dump_modify d2 thresh vx > 0.5
run 6000
group keep id 1
group rest subtract all keep
delete_atoms group rest
dump_modify d thresh id > 1
run 1000
"""


def _stl(name: str, tris: list[tuple[tuple[float, float, float], ...]],
         normal: tuple[float, float, float]) -> str:
    out = [f"solid {name}"]
    for tri in tris:
        out += [f" facet normal {normal[0]} {normal[1]} {normal[2]}", "  outer loop"]
        out += [f"   vertex {x} {y} {z}" for x, y, z in tri]
        out += ["  endloop", " endfacet"]
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def _rect_x(x: float, y0: float, y1: float, z0: float, z1: float):
    return [((x, y0, z0), (x, y1, z0), (x, y1, z1)), ((x, y0, z0), (x, y1, z1), (x, y0, z1))]


def write_case(root: Path) -> Path:
    """Write the inputs of the fixture run into ``root`` and return it."""
    (root / "meshes").mkdir(parents=True, exist_ok=True)
    (root / "post").mkdir(exist_ok=True)
    # barrier at x = 1 with one slit 0.925 < y < 1.175; gauge plane at x = 1.5
    barrier = _rect_x(1.0, 0.0, 0.925, 0.0, 1.35) + _rect_x(1.0, 1.175, 2.1, 0.0, 1.35)
    (root / "meshes/barrier.stl").write_text(_stl("barrier", barrier, (-1, 0, 0)))
    (root / "meshes/gauge.stl").write_text(_stl("gauge", _rect_x(1.5, 0, 2.1, 0, 1.35),
                                                (-1, 0, 0)))
    atoms = []
    for i in (5, 6, 7, 10, 11, 12):  # 3 layers before the barrier, 3 between barrier and gauge
        for j in range(7, 13):  # 0.85 <= y <= 1.35: around the slit
            for k in range(3):
                x, y, z = 0.15 + 0.1 * i, 0.15 + 0.1 * j, 0.05 + 0.1 * k
                atoms.append(f"{len(atoms) + 1} 1 0.1 2500 {x:.4f} {y:.4f} {z:.4f}")
    (root / "particles.data").write_text(
        "LIGGGHTS data\n\n"
        f"{len(atoms)} atoms\n2 atom types\n\n"
        "0 3.0 xlo xhi\n0 2.1 ylo yhi\n0 1.35 zlo zhi\n\nAtoms\n\n" + "\n".join(atoms) + "\n"
    )
    header = deck.render("partials/header.j2", {"atom_sort": "off"})
    (root / "in.slitflow").write_text(header + BODY.format(dt=TIMESTEP))
    case = {
        "case_id": "io_fixture",
        "parameters": {"theta_deg": 30.0, "slit": {"width": 0.25, "count": 1}},
        "derived": {"timestep": TIMESTEP, "barrier": {"reference_point": [1.0, 1.05, 0.0]}},
        "tags": ["fixture", "io"],
    }
    (root / "case.json").write_text(json.dumps(case, indent=2))
    return root


def run_case(root: Path) -> Path:
    """Run LIGGGHTS on the deck written by :func:`write_case` (raises
    :class:`slitflow.liggghts.LiggghtsError` if it fails)."""
    liggghts.run("in.slitflow", root, output="out.txt", timeout=300)
    return root


_RUN: dict[str, Path] = {}


@pytest.fixture(scope="session")
def data_case() -> Path:
    """The committed case folder :data:`DATA_CASE` (read-only: copy it before changing it)."""
    return DATA_CASE


@pytest.fixture(scope="session")
def liggghts_case(tmp_path_factory) -> Path:
    """Case folder with LIGGGHTS output written now (see module docstring). Skips without
    LIGGGHTS.

    Read-only for tests: copy it before changing anything. Each test module binds this
    fixture under its own name, which pytest treats as separate fixtures, so the run itself is
    cached here to happen once per session.
    """
    if not liggghts.available():
        pytest.skip("liggghts binary not found")
    if "case" not in _RUN:
        _RUN["case"] = run_case(write_case(tmp_path_factory.mktemp("io_case")))
    return _RUN["case"]


if __name__ == "__main__":  # python -m tests.io_fixtures DIR: inputs and outputs of the run
    import sys

    if not liggghts.available():
        sys.exit("liggghts binary not found")
    out = run_case(write_case(Path(sys.argv[1])))
    print(f"{out}: " + ", ".join(f"{p} {(out / p).stat().st_size} B" for p in OUTPUTS))
