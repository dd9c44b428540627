"""The restitution LIGGGHTS actually produces with the contact settings slitflow renders.

For the linear spring-dashpot the damping is derived from the restitution through the
effective mass (m/2 particle-particle, m particle-wall, see slitflow.physics); a head-on impact
must give back the input restitution, e = -(v2' - v1') / (v2 - v1), within 2 %, at a timestep
that resolves the contact (1/2000 of its duration).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from slitflow import liggghts
from slitflow.prepare import deck
from slitflow.prepare.context import render_context
from slitflow.study.derive import contact_times
from slitflow.study.load import resolve
from slitflow.study.sweep import expand

DECKS = Path(__file__).parent / "decks"


def measured_restitution(tmp_path: Path, study_text: str, wall: bool, factor: float = 2000.0,
                         phase: float = 0.5, v: float = 0.5) -> tuple[float, float, dict]:
    """Restitution of one head-on impact in LIGGGHTS at dt = t_c / ``factor``.

    ``phase`` in (0, 1] places the first overlapping step: the gap is chosen so that the
    overlap after it is ``phase`` times one step of approach travel. Returns the measured
    restitution, the input one and the rendered context's contact record.
    """
    study = resolve(study_text)
    study["case"] = dict(expand(study)[0]["case"], id="impact", slope=0.0, slit_width=0.0,
                         slit_over_r=0.0, closed=True)
    times = contact_times(study, study["contact"]["model"], 0.0)
    tc = min(times["particle_particle"], times["particle_wall"])
    dt = tc / factor
    ctx = render_context(study, dt, _dummy_barrier(), False)
    d = study["particles"]["diameter"]
    closing = v if wall else 2.0 * v  # approach speed of the gap
    gap = (40.0 + 1.0 - phase) * closing * dt
    tc_kind = times["particle_wall" if wall else "particle_particle"]
    steps = int((gap / closing + 3.0 * tc_kind) / dt)
    text = deck.render("head_on.j2", {
        "contact": ctx["contact"], "dt": dt, "skin": 0.2 * d, "diameter": d,
        "density": study["particles"]["density"], "x1": 0.0, "x2": d + gap, "v": v,
        "wall": wall, "wall_x": 0.5 * d + gap, "steps": steps,
    }, extra=(DECKS,))
    (tmp_path / "in.impact").write_text(text)
    out = liggghts.run("in.impact", tmp_path, log="log.impact", output="out.impact", timeout=120)
    v1, v2 = map(float, re.search(r"^RESULT (\S+) (\S+)$", out, re.M).groups())
    e = (v2 - v1) / (2.0 * v) if not wall else -v1 / v
    key = "restitution_wall" if wall else "restitution"
    return e, study["contact"][key], ctx["settings"].derived


def _dummy_barrier():
    from slitflow.prepare.barrier import Barrier

    return Barrier(x=1.0, width=1.0, height=1.0)


@pytest.mark.liggghts
@pytest.mark.parametrize("wall", [False, True], ids=["particle_particle", "particle_wall"])
@pytest.mark.parametrize("e_in", [0.2, 0.5, 0.9])
def test_linear_contact_gives_back_the_input_restitution(tmp_path, has_liggghts, wall, e_in):
    key = "restitution_wall" if wall else "restitution"
    e, expected, _ = measured_restitution(tmp_path, f"[contact]\n{key} = {e_in}\n", wall)
    assert expected == e_in
    assert e == pytest.approx(e_in, rel=0.02)


@pytest.mark.liggghts
def test_limit_force_raises_the_restitution_which_is_why_it_is_off(tmp_path, has_liggghts):
    e, _, _ = measured_restitution(tmp_path, "[contact]\nlimit_force = true\n", wall=False)
    assert e > 0.2 * 1.2


def _kind(wall: bool) -> str:
    return "pw" if wall else "pp"


@pytest.mark.liggghts
@pytest.mark.parametrize("wall", [False, True], ids=["particle_particle", "particle_wall"])
def test_discrete_model_predicts_liggghts_impact_by_impact(tmp_path, has_liggghts, wall):
    """The one-degree-of-freedom Verlet model of slitflow.prepare.damping reproduces each
    LIGGGHTS impact at a coarse timestep (t_c/10, where the drift is largest), phase by phase."""
    from slitflow.prepare.damping import discrete_restitution

    for phase in (0.1, 0.5, 0.9):
        e, _, derived = measured_restitution(
            tmp_path, "[run]\nrestitution_correction = false\n", wall, factor=10.0,
            phase=phase)
        pair = derived["particle_wall" if wall else "particle_particle"]
        w0 = (pair["kn"] / pair["m_eff"]) ** 0.5
        zeta = pair["gamma_n"] / (2.0 * w0)
        dt = min(derived["particle_particle"]["contact_time"],
                 derived["particle_wall"]["contact_time"]) / 10.0
        predicted = float(discrete_restitution(w0 * dt, zeta, phases=[phase])[0])
        assert e == pytest.approx(predicted, rel=1e-6, abs=1e-9), phase


@pytest.mark.liggghts
@pytest.mark.parametrize("wall", [False, True], ids=["particle_particle", "particle_wall"])
def test_corrected_damping_gives_the_input_restitution_at_the_default_timestep(
        tmp_path, has_liggghts, wall):
    """At the default timestep factor, the phase-averaged restitution LIGGGHTS produces with
    the corrected damping is the input within 1 %; without the correction it is not."""
    from slitflow.study.schema import BY_PATH

    factor = BY_PATH["run.timestep_factor"].default
    phases = [float(p) for p in (np.arange(8) + 0.5) / 8]
    on = [measured_restitution(tmp_path, "", wall, factor=factor, phase=p) for p in phases]
    off = [measured_restitution(tmp_path, "[run]\nrestitution_correction = false\n", wall,
                                factor=factor, phase=p)[0] for p in phases]
    e_in = on[0][1]
    mean_on = float(np.mean([e for e, _, _ in on]))
    assert mean_on == pytest.approx(e_in, rel=0.01)
    assert abs(float(np.mean(off)) / e_in - 1.0) > abs(mean_on / e_in - 1.0)
    record = on[0][2][f"restitution_correction_{_kind(wall)}"]
    assert record["restitution_discrete"] == pytest.approx(e_in, rel=2e-3)
