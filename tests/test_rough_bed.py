"""A rough bed of fixed grains, on real LIGGGHTS runs: a grain rebounds from a bed grain with
the wall restitution, and in the smoke case the bed grains do not move and are no part of the
released, retained or passed mass, the dumps or the halt."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from slitflow import liggghts
from slitflow.metrics.case import case_metrics
from slitflow.prepare import deck, prepare
from slitflow.prepare.barrier import Barrier
from slitflow.prepare.bed import HEX_COVERAGE, bed_positions
from slitflow.prepare.context import render_context
from slitflow.study.derive import contact_times
from slitflow.study.load import StudyError, resolve
from slitflow.study.sweep import expand

ROUGH = 'preset = "smoke"\n[geometry]\nbed = "rough"\nbed_coverage = 0.6\n'
DECKS = Path(__file__).parent / "decks"


@pytest.mark.liggghts
@pytest.mark.parametrize("model", ["hooke", "hertz"])
def test_a_grain_rebounds_from_a_bed_grain_with_the_wall_restitution(tmp_path, has_liggghts,
                                                                      model):
    """A frozen grain has infinite mass for LIGGGHTS' pair style, so the contact has the
    effective mass of a wall contact; the bed grains carry the walls' type, whose damping is
    solved for that mass: the rebound is ``restitution_wall`` (0.5 here, grain-grain 0.2)."""
    study = resolve(f'[contact]\nmodel = "{model}"\nrestitution = 0.2\n'
                    'restitution_wall = 0.5\n')
    study["case"] = dict(expand(study)[0]["case"], id="impact", slope=0.0)
    tc = contact_times(study, model, 0.0)["particle_wall"]
    dt, v = tc / 2000.0, 0.5
    d_lift = study["particles"]["diameter"]
    ctx = render_context(study, dt, Barrier(x=1.0, width=1.0, height=1.0), False,
                         bed={"first_id": 2, "last_id": 2, "lift": d_lift})
    d = study["particles"]["diameter"]
    gap = 40.5 * v * dt
    text = deck.render("bed_impact.j2", {
        "contact": ctx["contact"], "dt": dt, "skin": 0.2 * d, "diameter": d,
        "density": study["particles"]["density"], "z1": d + gap, "v": v,
        "steps": int((gap / v + 3.0 * tc) / dt), "bed": ctx["bed"],
        "wall_type": ctx["wall_type"]}, extra=(DECKS,))
    (tmp_path / "in.bed").write_text(text)
    out = liggghts.run("in.bed", tmp_path, log="log.bed", output="out.bed", timeout=120)
    vz1, x2, y2, z2, vz2 = map(float, re.search(r"^RESULT (.+)$", out, re.M).group(1).split())
    assert vz1 / v == pytest.approx(0.5, rel=0.02)
    assert (x2, y2, z2, vz2) == (0.0, 0.0, 0.0, 0.0)


def test_bed_covers_the_asked_fraction_and_keeps_off_the_barrier():
    d, gap = 0.1, (1.6, 1.64)
    bed = bed_positions(3.0, 0.6, d, 0.6, gap, seed=7)
    assert np.all(bed[:, 2] == 0.05)
    assert np.all((bed[:, 0] <= gap[0] - 0.05) | (bed[:, 0] >= gap[1] + 0.05))
    assert bed[:, 1].min() >= 0.05 - 1e-12 and bed[:, 1].max() <= 0.55 + 1e-12
    gaps = np.linalg.norm(bed[:, None, :2] - bed[None, :, :2], axis=2) + np.eye(len(bed))
    assert gaps.min() >= d - 1e-12  # a monolayer: no two bed grains overlap
    full = bed_positions(3.0, 0.6, d, HEX_COVERAGE, gap, seed=7)
    assert len(bed) == round(0.6 / HEX_COVERAGE * len(full))
    assert np.array_equal(bed, bed_positions(3.0, 0.6, d, 0.6, gap, seed=7))


def test_a_block_that_does_not_fit_above_the_bed_is_refused():
    with pytest.raises(StudyError, match="geometry.bed_diameter"):
        resolve(ROUGH + "bed_diameter = 0.2\n")


@pytest.mark.liggghts
def test_fixed_grains_stay_fixed_and_are_not_counted(tmp_path, has_liggghts):
    prepare(resolve(ROUGH), tmp_path / "study")
    case = tmp_path / "study" / "theta40_Sr4"
    cj = json.loads((case / "case.json").read_text())
    bed = cj["derived"]["bed"]
    n_flow = cj["parameters"]["particles"]["count"]
    assert bed["first_id"] == n_flow + 1 and bed["count"] > 50
    data = (case / "particles.data").read_text().splitlines()
    atoms = [ln.split() for ln in data[data.index("Atoms") + 2:]]
    start = {int(a[0]): [float(v) for v in a[4:7]] for a in atoms if int(a[0]) > n_flow}
    assert len(start) == bed["count"]
    # the released grains start on top of the bed
    assert min(float(a[6]) for a in atoms if int(a[0]) <= n_flow) >= bed["diameter"]
    liggghts.run("in.slitflow", case, output="out.txt", timeout=120)
    end = (case / "post" / "bed_end.dump").read_text().splitlines()
    rows = [ln.split() for ln in end[9:]]
    assert len(rows) == bed["count"]
    for r in rows:  # the dump prints 6 digits; a velocity of exactly 0 is never integrated
        assert [float(v) for v in r[1:4]] == pytest.approx(start[int(r[0])], abs=1e-5)
        assert all(float(v) == 0.0 for v in r[4:7])
    # the dumps, the passed list and the series know the released grains only
    frame = (case / "post" / "particles_0.dump").read_text().splitlines()
    assert int(frame[3]) == n_flow
    passed = [ln.split() for ln in (case / "post" / "passed_particles.txt").read_text()
              .splitlines() if ln.strip() and not ln.startswith("#")]
    assert passed and all(int(p[0]) <= n_flow for p in passed)
    header, *lines = (case / "post" / "series.txt").read_text().splitlines()
    natoms = header.split().index("natoms")
    assert {int(float(ln.split()[natoms])) for ln in lines} == {n_flow}
    r = case_metrics(case)
    assert r.ok, r.flags
    grain = cj["derived"]["grain_mass"]
    assert r.row["released_mass"] == pytest.approx(n_flow * grain)
    # the dump prints masses to 6 digits; one bed grain counted would be a whole grain off
    assert abs(r.row["mass_balance_error"]) < 0.01 * grain
    assert r.row["passed_mass"] == pytest.approx(len(passed) * grain)
    assert math.isfinite(r.row["F_max_N"])


GRADED_ROUGH = """
preset = "smoke"
[study]
name = "gradedbed"
[geometry]
bed = "rough"
[particles]
packing = "settled"
distribution = "lognormal"
d50 = 0.1
spread = 0.4
d_min = 0.06
d_max = 0.16
size_classes = 3
[sweep]
slit_over_r = [6.0]
closed_reference = false
"""


def test_graded_rough_bed_grains_are_the_walls_type():
    """With K size classes the walls are type K + 1, and so are the bed grains: the data file
    declares K + 1 types, every bed atom has type K + 1, the deck groups that type as the bed
    and the per-type-pair tables have K + 1 rows, so a grain-bed pair is a grain-wall entry."""
    from slitflow.prepare.case import build_case

    case = expand(resolve(GRADED_ROUGH))[0]
    cf = build_case(case)
    k = case["particles"]["size_classes"]
    data = cf.files["particles.data"].decode().splitlines()
    assert f"{k + 1} atom types" in data
    manifest = json.loads(cf.files["case.json"])
    bed = manifest["derived"]["bed"]
    first, last = bed["first_id"], bed["last_id"]
    atoms = data[data.index("Atoms # sphere") + 2:] if "Atoms # sphere" in data else None
    rows = [ln.split() for ln in (atoms or data) if ln.split() and ln.split()[0].isdigit()
            and len(ln.split()) == 7]
    types = {int(r[0]): int(r[1]) for r in rows}
    assert {types[i] for i in range(first, last + 1)} == {k + 1}
    assert max(t for i, t in types.items() if i < first) <= k
    deck_text = cf.files["in.slitflow"].decode()
    assert f"group bed type {k + 1}" in deck_text
    tables = re.findall(r"property/global \w+ peratomtypepair (\d+)", deck_text)
    assert tables and {int(n) for n in tables} == {k + 1}
