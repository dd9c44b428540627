"""The inflow release's study fields: checks (exit 2, one line naming the field, nothing
written), the derived numbers, the default event mass and the amount as a sweep axis."""

from __future__ import annotations

import math

import pytest

from slitflow import physics
from slitflow.prepare.inflow import inflow_plan, prime_at_least
from slitflow.study import StudyError, expand, inflow, load_study
from slitflow.study.derive import timestep
from slitflow.study.load import resolve
from tests.conftest import slitflow_cli

GOOD = """
preset = "smoke"
[geometry]
length = 4.0
barrier_x = 3.0
[sweep]
slopes = [30.0]
[run]
end_time = 3.0
[release]
mode = "inflow"
"""


def study_text(**release) -> str:
    lines = [f"{k} = {v}" for k, v in {"depth": 0.3, **release}.items()]
    return GOOD + "\n".join(lines) + "\n"


def problems(text: str) -> list[str]:
    with pytest.raises(StudyError) as err:
        resolve(text)
    return err.value.problems


@pytest.mark.parametrize(("release", "field", "allowed"), [
    # solid fraction Q / (rho_s v h W) = 2000 / (2500 x 3 x 0.3 x 0.6) = 1.48
    ({"velocity": 3.0, "discharge": 2000.0}, "release.discharge", "[0.05, 0.64]"),
    ({"velocity": 3.0, "discharge": 10.0}, "release.discharge", "[0.05, 0.64]"),
    ({"velocity": 0.0, "discharge": 200.0}, "release.velocity", "(0, inf)"),
    ({"velocity": -1.0, "discharge": 200.0}, "release.velocity", "(0, inf)"),
    ({"velocity": 3.0, "discharge": 0.0}, "release.discharge", "(0, inf)"),
    ({"velocity": 3.0, "hydrograph": "[[0.0, 200.0], [1.0, 100.0], [0.5, 0.0]]"},
     "release.hydrograph", "increase strictly"),
    ({"velocity": 3.0, "hydrograph": "[[0.0, 200.0], [1.0, -100.0], [1.5, 0.0]]"},
     "release.hydrograph", ">= 0"),
    ({"velocity": 3.0, "discharge": 200.0, "inlet_x": 2.5}, "release.inlet_x",
     "upstream of the approach gauge"),
    ({"velocity": 3.0, "discharge": 200.0, "inlet_x": 0.2}, "release.inlet_x", ">= 0.5 m"),
    ({"velocity": 3.0, "discharge": 200.0, "depth": 0.5}, "release.depth", "below the lid"),
    ({"velocity": 3.0, "froude": 1.0, "discharge": 200.0}, "release.velocity",
     "exactly one"),
    ({"discharge": 200.0}, "release.velocity", "exactly one"),
    ({"velocity": 3.0, "discharge": 200.0, "mass": 100.0, "duration": 1.0},
     "release.duration", "at most one"),
    ({"velocity": 3.0}, "release.discharge", "required"),
])
def test_bad_inflow_is_one_line_naming_the_field(release, field, allowed, tmp_path):
    text = study_text(**release)
    found = problems(text)
    assert len(found) == 1 and found[0].startswith(field) and allowed in found[0], found
    # the command line: exit 2, the line on stderr, no traceback, nothing written
    (tmp_path / "bad.toml").write_text(text)
    out = tmp_path / "out"
    res = slitflow_cli("prepare", str(tmp_path / "bad.toml"), "--out", str(out))
    assert res.returncode == 2, res.stdout + res.stderr
    assert field in res.stderr and "Traceback" not in res.stderr
    assert not out.exists()


def test_inflow_fields_need_inflow_mode():
    text = GOOD.replace('mode = "inflow"', 'mode = "block"') + "velocity = 3.0\n"
    assert "depth" not in text
    found = problems(text)
    assert found == ["release.velocity = 3.0: only used with release.mode = 'inflow'"]


def test_event_ends_before_the_run():
    found = problems(study_text(velocity=3.0, discharge=100.0, duration=5.0))
    assert found[0].startswith("run.end_time") and "5 s" in found[0]


def test_default_event_is_the_table_1_block_mass():
    s = resolve("""
[release]
mode = "inflow"
depth = 0.5
velocity = 3.0
discharge = 1000.0
""")
    case = expand(s)[0]
    plan = inflow_plan(case, timestep(case)[0])
    block = 7640 * physics.sphere_mass(0.1, 2500.0)
    assert plan["target_mass"] == pytest.approx(block)  # 10 000 kg
    assert abs(plan["expected_mass"] - block) <= 0.5 * physics.sphere_mass(0.1, 2500.0)
    assert plan["end_time"] == pytest.approx(block / 1000.0)


def test_froude_gives_the_velocity_at_each_slope():
    s = resolve(study_text(froude=2.0, discharge=200.0).replace("[30.0]", "[20.0, 40.0]"))
    for case in expand(s):
        plan = inflow_plan(case, timestep(case)[0])
        theta = math.radians(case["case"]["slope"])
        assert plan["velocity"] == pytest.approx(2.0 * math.sqrt(9.81 * 0.3 * math.cos(theta)))
        assert plan["froude"] == pytest.approx(2.0)
        assert plan["solid_fraction"] == pytest.approx(
            200.0 / (2500.0 * plan["velocity"] * 0.3 * 0.6))


def test_hydrograph_pieces_hold_its_integral():
    steps = resolve(study_text(velocity=3.0, hydrograph="[[0.0, 100.0], [1.0, 300.0], "
                                                        "[2.0, 0.0]]"))
    assert [(p.start, p.end, p.mass) for p in inflow.pieces(steps)] == [
        (0.0, 1.0, 100.0), (1.0, 2.0, 300.0)]
    linear = resolve(study_text(velocity=3.0, hydrograph="[[0.0, 100.0], [1.0, 300.0], "
                                                         "[2.0, 0.0]]",
                                hydrograph_shape='"linear"'))
    ps = inflow.pieces(linear)
    assert len(ps) == 2 * inflow.LINEAR_PIECES
    assert sum(p.mass for p in ps) == pytest.approx(0.5 * (100 + 300) + 0.5 * 300)
    assert all(b.start == pytest.approx(a.end) for a, b in zip(ps, ps[1:], strict=False))


def test_event_mass_and_volume_sweep_like_any_field(tmp_path):
    text = study_text(velocity=3.0, discharge=200.0) + """
[sweep.fields]
"release.mass" = [100.0, 200.0]
"""
    s = resolve(text)
    cases = [c for c in expand(s) if not c["case"]["closed"]]
    masses = {c["case"]["id"]: inflow_plan(c, timestep(c)[0])["target_mass"] for c in cases}
    assert sorted(masses.values()) == [100.0, 200.0]
    assert all("mass" in cid for cid in masses)
    vol = resolve(study_text(velocity=3.0, discharge=200.0) + """
[sweep.fields]
"release.volume" = [0.04, 0.08]
""")
    got = sorted(inflow_plan(c, timestep(c)[0])["target_mass"] for c in expand(vol)
                 if not c["case"]["closed"])
    assert got == pytest.approx([100.0, 200.0])
    # a point of the axis is checked like a study: a mass the run cannot deliver is named
    bad = study_text(velocity=3.0, discharge=200.0) + """
[sweep.fields]
"release.mass" = [100.0, 5000.0]
"""
    found = problems(bad)
    assert found[0].startswith("sweep.fields at release.mass = 5000.0: run.end_time")


def test_block_release_keeps_its_study():
    s = load_study(preset="smoke")
    assert s["release"]["mode"] == "block"
    assert inflow_plan(expand(s)[0], 1e-4) is None


def test_seeds_are_primes():
    assert prime_at_least(10_000) == 10_007 and prime_at_least(10_007) == 10_007
