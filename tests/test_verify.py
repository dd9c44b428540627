"""The fast subset of ``slitflow verify``: real LIGGGHTS against the kernel and theory."""

from __future__ import annotations

import csv
import math

import pytest

from slitflow import liggghts
from slitflow.cli.verify import run
from slitflow.verify import compare
from slitflow.verify.liggghts_runner import deck_text
from slitflow.verify.runner import run_benchmark
from slitflow.verify.suite import BENCHMARKS

pytestmark = [pytest.mark.liggghts,
              pytest.mark.skipif(not liggghts.available(), reason="LIGGGHTS binary not installed")]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    work = tmp_path_factory.mktemp("verify")
    names = ("hertz_pw", "paper_linear", "restitution", "oblique", "spin", "rolling", "column")
    return {n: run_benchmark(BENCHMARKS[n], False, work) for n in names}


def _rows(results, name):
    return {r.quantity: r for r in results[name].rows}


def test_deck_uses_the_study_contact_partial():
    scn = BENCHMARKS["paper_linear"].build(False)[0]
    text = deck_text(scn)
    assert "pair_style gran model hooke/stiffness tangential history" in text
    assert "fix prop_gamman all property/global gamman peratomtypepair 2" in text


def test_every_fast_check_passes(results):
    failed = [(r.benchmark, r.quantity, r.liggghts, r.kernel, r.theory)
              for res in results.values() for r in res.rows if not r.passed]
    assert not failed


def test_kernel_reproduces_liggghts_closely(results):
    for res in results.values():
        for r in res.rows:
            assert r.err_kernel_liggghts < compare.CROSS_TOLERANCE, r.quantity


def test_hertz_plane_impact_against_theory(results):
    rows = _rows(results, "hertz_pw")
    for q in ("max_overlap (aluminium)", "max_force (aluminium)", "contact_time (aluminium)"):
        assert rows[q].err_liggghts < 0.01


def test_paper_restitution_and_force_limit(results):
    rows = _rows(results, "paper_linear")
    assert rows["restitution (particle-wall)"].liggghts == pytest.approx(0.2, rel=0.01)
    lim = _rows(results, "restitution")["e_out (hooke, limitForce, e_in = 0.2)"]
    assert lim.theory == pytest.approx(0.3249, abs=1e-4)
    assert lim.liggghts == pytest.approx(lim.theory, rel=0.01)


def test_oblique_sliding_regime(results):
    r = _rows(results, "oblique")["tangential_restitution (65 deg)"]
    assert math.isfinite(r.tolerance) and r.err_liggghts < 0.01


def test_rolling_deceleration_is_five_sevenths_mu_r_g(results):
    r = _rows(results, "rolling")["deceleration (cdt)"]
    assert r.theory == pytest.approx(5 / 7 * 0.1356 * 9.81)
    assert r.liggghts == pytest.approx(r.theory, rel=0.01)


def test_column_floor_carries_the_weight_and_cdt_chatters(results):
    """Benchmark 9 (fast: CDT, 3 spheres): the floor force, read from LIGGGHTS' wall fix
    (store_force) and the kernel's wall contacts, equals 3 m g; CDT leaves a small but non-zero
    chatter energy (its torque does not vanish as w -> 0) and the column stays upright."""
    rows = _rows(results, "column")
    f = rows["floor_force (cdt)"]
    m = math.pi / 6 * 0.1**3 * 2500.0
    assert f.theory == pytest.approx(3 * m * 9.81)
    assert f.liggghts == pytest.approx(f.theory, rel=0.01)
    assert f.kernel == pytest.approx(f.liggghts, rel=0.005)
    e = rows["residual_energy (cdt)"]
    assert 0.0 < e.liggghts < 1e-3 * e._scale()
    assert rows["lateral_drift (cdt)"].liggghts < 0.05 * 0.05


def test_cli_writes_csv_markdown_and_figure(tmp_path):
    class Args:
        only = ["hertz_pw"]
        out = tmp_path
        full = False

    code = run(Args())
    assert code == 0
    with open(tmp_path / "verify.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert set(compare.COLUMNS) <= set(rows[0])
    assert all(r["passed"] == "True" for r in rows)
    assert (tmp_path / "verify.md").read_text().count("| hertz_pw |") == len(rows)
    assert (tmp_path / "force_overlap.png").stat().st_size > 1000


def test_failing_row_is_reported():
    r = compare.Row("x", "q", "-", 1.0, 1.02, 1.02)
    assert not r.passed
    r = compare.Row("x", "q", "-", 1.0, 1.0, 1.01, tolerance=math.nan)
    assert not r.passed
    assert compare.Row("x", "q", "-", 1.0, 1.02, 1.02, tolerance=math.nan).passed


def test_unknown_benchmark_is_a_one_line_error(tmp_path):
    from tests.conftest import slitflow_cli

    res = slitflow_cli("verify", "--only", "bogus", "--out", str(tmp_path / "v"))
    assert res.returncode == 2
    assert res.stderr.strip() == res.stderr.strip().splitlines()[0]
    assert "unknown benchmark(s) bogus; known: column" in res.stderr
    assert not (tmp_path / "v").exists()
