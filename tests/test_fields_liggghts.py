"""Fields of real LIGGGHTS runs with contact output (``output.contacts = true``).

* The contact output changes no trajectory, and LIGGGHTS still writes the contact files of
  ``tests/data/contacts_case`` byte for byte (the smoke preset's closed case).
* Statics, on a layer of 1150 grains settled between the back wall and a closed barrier at
  15 deg (1 s of simulated time): the bed-normal stress at the bed, averaged over the
  deposit, equals the weight per unit area ``rho_b g h cos(theta)`` within 3 %, and the
  barrier-normal stress integrated over the barrier's face equals the force LIGGGHTS reports
  on the barrier (``fix mesh/surface/stress``, the series' ``fx`` at the same step) within 5 %.
  The numbers are quoted in ``docs/fields.md``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from slitflow import liggghts
from slitflow.fields import Options, compute, open_source, plan
from slitflow.io import read_series
from tests.conftest import prepared_study

pytestmark = [pytest.mark.liggghts, pytest.mark.slow]

DATA = Path(__file__).parent / "data" / "contacts_case"

SMOKE_CONTACTS = """preset = "smoke"
[output]
contacts = true
"""

#: A layer at rest: the block fills the channel from the back wall to the closed barrier, so
#: it settles into a layer of uniform depth held by the barrier (no free slope at either end).
DEPOSIT = """[study]
name = "deposit"
description = "a layer of grains at rest between the back wall and a closed barrier"
[geometry]
length = 1.2
width = 0.4
height = 0.4
block_length = 0.98
block_width = 0.4
block_height = 0.2
block_front = 0.99
barrier_x = 1.0
gauge_offset = 0.1
[particles]
count = 1150
diameter = 0.04
[sweep]
slopes = [15.0]
slit_over_r = [2.0]
[run]
end_time = 1.0
timestep = 2.0e-5
halt_time = 0.0
check_interval = 0.05
[output]
dump_interval = 0.5
series_interval = 0.005
thermo_interval = 0.05
restart_interval = 0.5
contacts = true
"""


@pytest.fixture(scope="module")
def smoke_contacts(has_liggghts, tmp_path_factory) -> Path:
    study = prepared_study(tmp_path_factory.mktemp("smokec"), "smoke", SMOKE_CONTACTS)
    case = study / "theta40_closed"
    liggghts.run("in.slitflow", case, output="out.txt", timeout=300)
    return case


@pytest.fixture(scope="module")
def deposit(has_liggghts, tmp_path_factory) -> Path:
    study = prepared_study(tmp_path_factory.mktemp("deposit"), "deposit", DEPOSIT)
    case = study / "theta15_closed"
    liggghts.run("in.slitflow", case, output="out.txt", timeout=900)
    return case


def test_contact_output_changes_no_trajectory(smoke_contacts, smoke_ran):
    plain = smoke_ran / "theta40_closed"
    dumps = sorted(p.name for p in (plain / "post").glob("particles_*.dump"))
    assert dumps
    for name in dumps:
        assert (smoke_contacts / "post" / name).read_bytes() == \
            (plain / "post" / name).read_bytes(), name
    assert (smoke_contacts / "post/series.txt").read_bytes() == \
        (plain / "post/series.txt").read_bytes()
    assert not list((plain / "post").glob("contacts_*"))


def test_liggghts_still_writes_the_committed_contact_files(smoke_contacts):
    for f in sorted((DATA / "post").glob("*.dump")):
        assert (smoke_contacts / "post" / f.name).read_bytes() == f.read_bytes(), f.name
    assert (smoke_contacts / "in.slitflow").read_text() == (DATA / "in.slitflow").read_text()


def _fields(case: Path, kernel: str, width: float):
    src = open_source(case)
    p = plan(src, Options(dims="xz", kernel=kernel, width=width, cell=(width / 4,),
                          times=("last",)))
    return p, compute(p)


@pytest.mark.parametrize("kernel", ["gauss", "lucy", "heaviside"])
def test_mass_and_momentum_of_a_real_deposit(deposit, kernel):
    p, fs = _fields(deposit, kernel, 0.04)
    dv = p.grid.cell_volume
    assert fs.variables["density"][0].sum() * dv == pytest.approx(fs.totals["mass"][0],
                                                                  rel=5e-3)
    rho = fs.variables["density"][0]
    mom = [np.nansum(rho * fs.variables[f"velocity_{c}"][0]) * dv for c in "xyz"]
    want = fs.totals["momentum"][0]
    assert mom == pytest.approx(want, rel=5e-3, abs=5e-3 * np.abs(want).max())


@pytest.mark.parametrize("kernel", ["lucy", "heaviside"])
def test_the_bed_carries_the_weight_of_the_layer(deposit, kernel):
    p, fs = _fields(deposit, kernel, 0.02)  # w = a grain radius
    weight = fs.columns["normal_weight"][0][:, 0]
    bed = fs.columns["bed_normal_stress"][0][:, 0]
    foot = fs.columns["depth"][0][:, 0] > 0
    assert foot.sum() * p.grid.cell[0] > 0.9  # the layer covers the bed up to the barrier
    assert bed[foot].mean() == pytest.approx(weight[foot].mean(), rel=0.03)
    # at rest: the contacts carry the load, the velocity fluctuations next to nothing
    kin = fs.variables["kinetic_stress_zz"][0][:, 0, 0]
    assert np.abs(kin[foot]).max() < 0.01 * bed[foot].mean()


@pytest.mark.parametrize("kernel,width", [("gauss", 0.02), ("gauss", 0.04), ("lucy", 0.02),
                                          ("lucy", 0.04), ("heaviside", 0.02),
                                          ("heaviside", 0.04)])
def test_the_stress_on_the_barrier_face_is_the_force_liggghts_reports(deposit, kernel, width):
    p, fs = _fields(deposit, kernel, width)
    g = p.grid
    face = int(np.searchsorted(g.edges(0), 1.0)) - 1  # the cells just upstream of the face
    assert g.edges(0)[face + 1] == pytest.approx(1.0)
    force = fs.variables["stress_xx"][0][face].sum() * g.cell[1] * g.cell[2]
    series = read_series(deposit / "post/series.txt")
    fx = float(series.loc[series["step"] == fs.steps[0], "fx"].iloc[0])
    assert fx > 100.0  # the layer leans on the barrier
    assert force == pytest.approx(fx, rel=0.05)


ROUGH_SETTLED = """preset = "smoke"
[geometry]
bed = "rough"
height = 0.7
[particles]
packing = "settled"
[output]
contacts = true
"""


def test_a_rough_bed_is_a_wall_of_fixed_grains(has_liggghts, tmp_path):
    """The settled packing's deck (lid made after settling) and a rough bed both dump their
    contacts; a contact with a fixed bed grain is a wall contact, its branch one radius from
    the flowing grain's centre towards the bed grain, and the bed carries no mass."""
    from slitflow.fields.contacts import KINDS, read_contacts

    study = prepared_study(tmp_path, "smoke", ROUGH_SETTLED)
    case = study / "theta40_closed"
    liggghts.run("in.slitflow", case, output="out.txt", timeout=600)
    src = open_source(case)
    ref = src.frames[-1]
    g = src.grains(ref)
    assert len(g.ids) == 150  # the flowing grains only
    c = read_contacts(case, ref.step, src.contacts, g.ids, g.pos, g.radius)
    bed = c.kind == KINDS.index("bed")
    assert bed.sum() > 10
    branch = c.end[bed] - c.start[bed]
    assert np.allclose(np.linalg.norm(branch, axis=1), g.radius[0], rtol=1e-6)
    # the bed grain lies below, or beside a grain that fell between bed grains
    assert np.max(c.start[bed, 2] - c.end[bed, 2]) < 0.02 * g.radius[0], np.sort(c.start[bed, 2] - c.end[bed, 2])[-3:]
    assert c.force[bed, 2].sum() > 0  # and carries the flow
    top = src.bed_top
    p = plan(src, Options(dims="xz", times=("last",), ranges={"z": (top, 0.7)}))
    fs = compute(p)
    assert "bed_normal_stress" in fs.columns
    inside = g.pos[:, 2] >= top
    assert fs.variables["density"][0].sum() * p.grid.cell_volume == pytest.approx(
        g.mass[inside].sum(), rel=5e-3)


def test_the_contact_case_data_is_what_prepare_renders(tmp_path):
    """The committed deck is the one slitflow renders now (so the byte check above means the
    current template)."""
    study = prepared_study(tmp_path, "smoke", SMOKE_CONTACTS)
    assert (study / "theta40_closed/in.slitflow").read_text() == \
        (DATA / "in.slitflow").read_text()
    shutil.rmtree(study)
