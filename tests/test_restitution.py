"""The restitution LIGGGHTS actually produces with the contact settings slitflow renders.

For the linear spring-dashpot the damping is derived from the restitution through the
effective mass (m/2 particle-particle, m particle-wall, see slitflow.physics); a head-on impact
must give back the input restitution, e = -(v2' - v1') / (v2 - v1), within 2 %, at a timestep
that resolves the contact (1/2000 of its duration).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from slitflow import deck, liggghts
from slitflow.case import render_context
from slitflow.study.derive import contact_times
from slitflow.study.load import resolve

DECKS = Path(__file__).parent / "decks"


def measured_restitution(tmp_path: Path, study_text: str, wall: bool) -> tuple[float, float]:
    study = resolve(study_text)
    study["case"] = {"id": "impact", "slope": 0.0, "slit_width": 0.0}
    ctx = render_context(study, 1e-5, _dummy_barrier(), False)
    times = contact_times(study, study["contact"]["model"], 0.0)
    tc = times["particle_wall" if wall else "particle_particle"]
    dt = tc / 2000.0
    d = study["particles"]["diameter"]
    v = 0.5
    gap = 0.002
    steps = int((2.0 * gap / v + 3.0 * tc) / dt)
    text = deck.render("head_on.j2", {
        "contact": ctx["contact"], "dt": dt, "skin": 0.2 * d, "diameter": d,
        "density": study["particles"]["density"], "x1": 0.0, "x2": d + gap, "v": v,
        "wall": wall, "wall_x": 0.5 * d + gap, "steps": steps,
    }, extra=(DECKS,))
    (tmp_path / "in.impact").write_text(text)
    proc = subprocess.run(liggghts.command("in.impact", "log.impact"), cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:]
    v1, v2 = map(float, re.search(r"^RESULT (\S+) (\S+)$", proc.stdout, re.M).groups())
    e = (v2 - v1) / (2.0 * v) if not wall else -v1 / v
    return e, study["contact"]["restitution_wall" if wall else "restitution"]


def _dummy_barrier():
    from slitflow.barrier import Barrier

    return Barrier(x=1.0, width=1.0, height=1.0)


@pytest.mark.liggghts
@pytest.mark.parametrize("wall", [False, True], ids=["particle_particle", "particle_wall"])
@pytest.mark.parametrize("e_in", [0.2, 0.5, 0.9])
def test_linear_contact_gives_back_the_input_restitution(tmp_path, has_liggghts, wall, e_in):
    key = "restitution_wall" if wall else "restitution"
    e, expected = measured_restitution(tmp_path, f"[contact]\n{key} = {e_in}\n", wall)
    assert expected == e_in
    assert e == pytest.approx(e_in, rel=0.02)


@pytest.mark.liggghts
def test_limit_force_raises_the_restitution_which_is_why_it_is_off(tmp_path, has_liggghts):
    e, _ = measured_restitution(tmp_path, "[contact]\nlimit_force = true\n", wall=False)
    assert e > 0.2 * 1.2
