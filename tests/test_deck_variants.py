"""Every rendered variant runs in the real LIGGGHTS: contact laws x rolling models x barriers."""

from __future__ import annotations

import re

import numpy as np
import pytest

from slitflow.prepare import prepare
from slitflow.prepare.check import check_case
from slitflow.study.load import resolve

STEPS = 400
ROLLING = ["cdt", "epsd", "epsd2", "epsd3"]
BARRIERS = {  # name: (study override, expected triangles in the barrier mesh)
    "closed": ("[sweep]\nslit_over_r = [4.0]\n", 2),
    "one_slit": ("[sweep]\nslit_over_r = [4.0]\n", 4),
    "two_slits": ("[barrier]\nslit_count = 2\nslit_spacing = 0.3\n[sweep]\nslit_over_r = [4.0]\n", 6),
    "thick_one_slit": ("[geometry]\nbarrier_thickness = 0.05\n[sweep]\nslit_over_r = [4.0]\n", 24),
}
VARIANTS = [(m, r, "one_slit") for m in ("hooke", "hertz") for r in ROLLING] + [
    ("hooke", "cdt", b) for b in BARRIERS if b != "one_slit"]


def _prepared_case(tmp_path, model, rolling, barrier):
    text, _ = BARRIERS[barrier]
    study = resolve(f'preset = "smoke"\n[contact]\nmodel = "{model}"\nrolling = "{rolling}"\n'
                    + text)
    out = tmp_path / "study"
    prepare(study, out)
    case = "theta40_closed" if barrier == "closed" else "theta40_Sr4"
    return out / case


@pytest.mark.liggghts
@pytest.mark.parametrize("model,rolling,barrier", VARIANTS)
def test_variant_runs_in_liggghts(tmp_path, has_liggghts, model, rolling, barrier):
    case_dir = _prepared_case(tmp_path, model, rolling, barrier)
    deck = (case_dir / "in.slitflow").read_text()
    assert f"model {model if model == 'hertz' else 'hooke/stiffness'} tangential history " \
           f"rolling_friction {rolling}" in deck
    res = check_case(case_dir, steps=STEPS, keep=tmp_path / "run")
    assert res.ok, res.error + "\n" + res.output[-3000:]
    work = res.workdir
    # the barrier mesh was imported with the expected number of triangles
    n_tri = BARRIERS[barrier][1]
    assert re.search(rf"mesh barrier containing {n_tri} triangle\(s\) successful", res.output)
    assert "mesh gauge containing 2 triangle(s) successful" in res.output
    # all 150 grains are in the last frame, none lost
    frames = sorted(work.glob("post/particles_*.dump"),
                    key=lambda p: int(p.stem.split("_")[1]))
    assert frames[0].name == "particles_0.dump"
    last = frames[-1].read_text().splitlines()
    assert int(last[3]) == 150
    assert last[8].split()[2:] == ["id", "type", "x", "y", "z", "vx", "vy", "vz", "omegax",
                                   "omegay", "omegaz", "radius", "mass"]
    # the force file has the documented header and one row per series interval
    series = (work / "post/series.txt").read_text().splitlines()
    assert series[0].split() == ["step", "time", "fx", "fy", "fz", "mx", "my", "mz",
                                 "passed_mass", "passed_count", "ke", "natoms", "ke_ret",
                                 "fx_avg", "fy_avg", "fz_avg", "mx_avg", "my_avg", "mz_avg",
                                 "ap_count", "ap_vx", "ap_depth"]
    rows = np.loadtxt(series[1:], ndmin=2)
    every = int(re.search(r"fix series all print (\d+)", deck).group(1))
    assert len(rows) == STEPS // every
    assert np.all(np.isfinite(rows))
    assert np.all(rows[:, 11] == 150)
    assert np.all(np.diff(rows[:, 0]) == every)
    # grains are accelerating under tilted gravity: KE grows over the first steps
    assert rows[-1, 10] > rows[0, 10] > 0
    # no grain has passed the gauge yet: the retained grains carry all the kinetic energy
    assert np.allclose(rows[:, 12], rows[:, 10], rtol=1e-12)
    # the approach section holds whole grains, and its top is above the bed when occupied
    assert np.all(rows[:, 19] == np.round(rows[:, 19])) and np.all(rows[:, 19] >= 0)
    assert np.all((rows[:, 19] == 0) | (rows[:, 21] > 0))
