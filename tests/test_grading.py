"""Grain-size distributions: the curves, the size classes, the seeded draw to the target mass,
the graded pour, the contact tables and timestep, and the one-line errors of bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slitflow import physics
from slitflow.prepare.case import build_case
from slitflow.prepare.contact import contact_settings
from slitflow.prepare.damping import discrete_restitution
from slitflow.prepare.pour import poured_graded
from slitflow.study import grading
from slitflow.study.derive import contact_input, timestep
from slitflow.study.load import StudyError, resolve
from slitflow.study.sweep import expand
from tests.conftest import slitflow_cli

SMOKE = """
preset = "smoke"
[particles]
packing = "settled"
{dist}
[sweep]
slit_over_r = [6.0]
"""
LOGNORMAL = ('distribution = "lognormal"\nd50 = 0.1\nspread = 0.4\nd_min = 0.06\n'
             'd_max = 0.16\nsize_classes = 4')
SIEVE = ('distribution = "sieve"\nsieve_sizes = [0.05, 0.08, 0.1, 0.14]\n'
         'sieve_passing = [0.0, 0.3, 0.5, 1.0]\nsize_classes = 5')
UNIFORM = 'distribution = "uniform"\nd_min = 0.06\nd_max = 0.12\nsize_classes = 3'


def _study(dist: str, extra: str = "") -> dict:
    return resolve(SMOKE.format(dist=dist) + extra)


def test_curves_pass_from_zero_to_one_and_the_sieve_is_interpolated_in_log_size():
    for dist in (LOGNORMAL, SIEVE, UNIFORM):
        p = _study(dist)["particles"]
        lo, hi = grading.bounds(p)
        f = grading.passing(p, np.geomspace(lo, hi, 50))
        assert f[0] == 0.0 and f[-1] == pytest.approx(1.0) and np.all(np.diff(f) > 0)
    p = _study(SIEVE)["particles"]
    assert grading.curve_percentile(p, 0.5) == pytest.approx(0.1, rel=1e-3)
    mid = math.sqrt(0.08 * 0.1)
    assert grading.passing(p, np.array([mid]))[0] == pytest.approx(0.4)
    u = _study(UNIFORM)["particles"]
    assert grading.passing(u, np.array([0.09]))[0] == pytest.approx(0.5)
    # a lognormal with bounds symmetric in log size keeps its D50
    sym = _study('distribution = "lognormal"\nd50 = 0.1\nspread = 0.5\nd_min = 0.06\n'
                 f'd_max = {0.1 / 0.06 * 0.1}')["particles"]
    assert grading.curve_percentile(sym, 0.5) == pytest.approx(0.1, rel=1e-3)


def test_classes_keep_the_mass_and_number_of_the_curve():
    p = _study(LOGNORMAL)["particles"]
    g = grading.grading(p)
    assert g.classes == 4 and sum(g.mass_fractions) == pytest.approx(1.0)
    for k in range(4):
        assert g.edges[k] < g.diameters[k] < g.edges[k + 1]
    # number-weighted volume mean: fine quadrature of the class gives the same D_k^3
    a, b = g.edges[0], g.edges[1]
    d = np.geomspace(a, b, 20001)
    df = np.diff(grading.passing(p, d))
    mid = np.sqrt(d[1:] * d[:-1])
    assert g.diameters[0] ** 3 == pytest.approx(df.sum() / (df / mid**3).sum(), rel=1e-5)


def test_draw_reaches_the_target_mass_seeded_and_reproducible():
    p = _study(LOGNORMAL)["particles"]
    target = grading.target_mass(p)
    assert target == pytest.approx(150 * physics.sphere_mass(0.1, 2500.0))
    a, b, c = grading.draw(p, 7), grading.draw(p, 7), grading.draw(p, 8)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    g = grading.grading(p)
    m = np.array([physics.sphere_mass(d, 2500.0) for d in g.diameters])
    mass = m[a].sum()
    assert target <= mass < target + m.max()
    assert mass - m[a[-1]] < target  # the last grain is the one that reaches the target
    s = grading.summary(p, a)
    assert s["count"] == len(a) == sum(c["count"] for c in s["classes"])
    assert s["released_mass"] == pytest.approx(mass)
    assert s["d10"] < s["d50"] < s["d90"] and s["percentiles_by"] == "mass"
    assert s["d50"] == pytest.approx(s["curve"]["d50"], rel=0.05)
    explicit = _study(LOGNORMAL.replace("size_classes = 4", "size_classes = 4\nmass = 50.0"))
    assert grading.target_mass(explicit["particles"]) == 50.0


def test_graded_pour_has_no_overlap_and_stays_in_the_footprint():
    study = _study(LOGNORMAL)
    p = study["particles"]
    d = np.asarray(grading.grading(p).diameters)[grading.draw(p, 3)]
    pos, order = poured_graded(study, 3, d)
    dd = d[order]
    assert sorted(order.tolist()) == list(range(len(d)))
    gap = np.sqrt(((pos[:, None] - pos[None]) ** 2).sum(-1)) - 0.5 * (dd[:, None] + dd[None])
    np.fill_diagonal(gap, 1.0)
    assert gap.min() >= 0.0
    g = study["geometry"]
    x0 = g["block_front"] - g["block_length"]
    y0 = 0.5 * (g["width"] - g["block_width"])
    r = 0.5 * dd
    assert np.all(pos[:, 0] - r >= x0 - 1e-12) and np.all(pos[:, 0] + r <= g["block_front"])
    assert np.all(pos[:, 1] - r >= y0 - 1e-12)
    assert np.all(pos[:, 1] + r <= y0 + g["block_width"] + 1e-12)
    assert np.all(pos[:, 2] - r >= 0.0)


def test_a_batch_keeps_a_candidate_whose_only_overlap_was_rejected():
    from slitflow.prepare.pour import _sequential_keep

    # disks of radius 0.5 in a row 0.8 apart: 0 overlaps 1, 1 overlaps 2, 0 and 2 are clear;
    # sequential addition keeps 0, rejects 1, and so keeps 2; 3 overlaps the kept 2
    cand = np.array([[0.0, 0.0], [0.8, 0.0], [1.6, 0.0], [2.4, 0.0], [9.0, 9.0]])
    r = np.full(5, 0.5)
    assert _sequential_keep(cand, r, np.arange(5)).tolist() == [0, 2, 4]
    # a candidate not offered (it overlapped a placed disk) blocks nothing
    assert _sequential_keep(cand, r, np.array([1, 2, 3, 4])).tolist() == [1, 3, 4]
    assert _sequential_keep(cand, r, np.array([], dtype=int)).tolist() == []


def test_case_files_of_a_graded_case():
    case = expand(_study(LOGNORMAL))[1]
    cf = build_case(case)
    manifest = json.loads(cf.files["case.json"])
    gr = manifest["derived"]["grading"]
    for key in ("d10", "d50", "d90", "d_min", "d_max"):
        assert gr[key] > 0.0
    assert [c["type"] for c in gr["classes"]] == [1, 2, 3, 4]
    data = cf.files["particles.data"].decode().splitlines()
    assert "5 atom types" in data
    atoms = np.array([line.split() for line in data[11:]], float)
    assert len(atoms) == gr["count"]
    for c in gr["classes"]:
        rows = atoms[atoms[:, 1] == c["type"]]
        assert len(rows) == c["count"] and np.all(rows[:, 2] == c["diameter"])
    deck = cf.files["in.slitflow"].decode()
    assert "peratomtypepair 5 " in deck and " type 2 " not in deck
    assert "primitive type 5 zplane 0.0" in deck and "type 5 reference_point" in deck
    # the timestep is the smallest class's particle-particle contact over the factor
    m1 = physics.sphere_mass(gr["classes"][0]["diameter"], 2500.0)
    tc = physics.hooke_contact_time(1.0e6, m1 / 2.0, 0.2)
    assert manifest["derived"]["timestep"] == pytest.approx(tc / 35.0)
    # slit widths in D50 (S/r with r = D50 / 2)
    assert case["case"]["slit_width"] == pytest.approx(3.0 * gr["curve"]["d50"])


def test_every_pair_of_classes_has_its_own_damping_for_the_input_restitution():
    case = expand(_study(LOGNORMAL))[1]
    dt, _ = timestep(case)
    s = contact_settings(contact_input(case, dt))
    props = {p.name: p for p in s.properties}
    table = np.array(props["gamman"].values).reshape(5, 5)
    assert np.allclose(table, table.T) and len(set(np.round(table[:4, :4].ravel(), 6))) == 10
    for pair in s.derived["pairs"]:
        i, j = pair["types"]
        assert table[i - 1, j - 1] == pair["gamma_n"]
        w0 = math.sqrt(pair["kn"] / pair["m_eff"])
        e = discrete_restitution(w0 * dt, pair["gamma_n"] / (2.0 * w0)).mean()
        # the phase mean is a step function of the damping (whole steps in contact), so the
        # solve lands on a step's edge: within 0.2 %, as for one size
        assert e == pytest.approx(0.2, rel=2e-3)
        assert pair["restitution_correction"]["restitution_discrete"] == pytest.approx(e)


@pytest.mark.parametrize("dist, message", [
    (LOGNORMAL.replace('packing = "settled"', ""), None),
    ('distribution = "sieve"\nsieve_sizes = [0.05, 0.08, 0.1]\nsieve_passing = [0.0, 0.6, 0.5]',
     "particles.sieve_passing = [0.0, 0.6, 0.5]: not monotone"),
    ('distribution = "sieve"\nsieve_sizes = [0.05, 0.1]\nsieve_passing = [0.0, 0.6, 1.0]',
     "particles.sieve_passing: must have one value per sieve size"),
    ('distribution = "uniform"\nd_min = 0.1\nd_max = 0.05', "particles.d_min = 0.1: must be <"),
    ('distribution = "lognormal"\nd50 = 0.2\nspread = 0.4\nd_min = 0.05\nd_max = 0.1',
     "particles.d50 = 0.2: must lie inside"),
    ('distribution = "lognormal"\nd50 = 0.1\nd_min = 0.05\nd_max = 0.15',
     "particles.spread: required"),
    ('distribution = "uniform"\nd_min = 0.05\nd_max = 0.1\nmass = 1.0e6',
     "particles.mass: the released mass 1e+06 kg does not fit the block"),
    ('distribution = "uniform"\nd_min = 0.05\nd_max = 0.22', "geometry.block_height = 0.4: "
     "must be >= 2 D_max"),
    ("d50 = 0.1", "particles.d50 = 0.1: only used with particles.distribution"),
    ('distribution = "uniform"\nd_min = 0.05\nd_max = 0.1\nspread = -1.0',
     "particles.spread = -1.0: must be in (0, 3]"),
])
def test_bad_distributions_are_one_line_naming_the_field(dist, message):
    text = SMOKE.format(dist=dist)
    if message is None:  # the lattice with a distribution
        text = text.replace('packing = "settled"\n', "")
        message = "particles.packing = 'lattice': the lattice is monodisperse"
    with pytest.raises(StudyError) as err:
        resolve(text)
    assert len(err.value.problems) == 1, err.value.problems
    assert err.value.problems[0].startswith(message), err.value.problems


def test_cli_refuses_a_lattice_with_a_distribution_and_writes_nothing(tmp_path):
    (tmp_path / "bad.toml").write_text(SMOKE.format(dist=LOGNORMAL).replace(
        'packing = "settled"', 'packing = "lattice"'))
    res = slitflow_cli("prepare", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.strip().count("\n") == 0
    assert "the lattice is monodisperse" in res.stderr
    assert not (tmp_path / "o").exists()


def test_monodisperse_reference_sizes_are_d_and_the_columns_are_there():
    from slitflow.metrics.case import COLUMNS
    from slitflow.metrics.tables import grain_types, reference_sizes

    case = expand(resolve('preset = "smoke"\n'))[1]
    cj = json.loads(build_case(case).files["case.json"])
    assert "grading" not in cj["derived"]
    assert reference_sizes(cj) == (0.1, 0.1) and grain_types(cj) == 1
    assert case["case"]["slit_width"] / 0.1 == pytest.approx(case["case"]["slit_over_r"] / 2)
    assert {"S_over_D50", "S_over_Dmax"} <= set(COLUMNS)
