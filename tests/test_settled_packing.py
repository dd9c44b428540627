"""The settled packing (``particles.packing = "settled"``): poured without overlap, settled in
LIGGGHTS behind a gate, the flow's clock starting at the gate's removal; and the lattice decks
unchanged by the option."""

from __future__ import annotations

import hashlib
import json
import math
import signal
from pathlib import Path

import numpy as np
import pytest

from slitflow.metrics.core import first_arrival
from slitflow.prepare.case import build_case
from slitflow.prepare.check import check_case
from slitflow.prepare.packing import block_positions, footprint, poured_positions
from slitflow.study.load import StudyError, resolve
from slitflow.study.sweep import expand
from tests.conftest import prepared_study, slitflow_cli
from tests.test_runner_resume import book_steps, start_runner, status, wait_for

HASHES = Path(__file__).parent / "decks" / "lattice_deck_hashes.json"
CASE = "theta40_Sr4"
SETTLED = """preset = "smoke"
[study]
name = "{name}"
[particles]
packing = "settled"
[sweep]
closed_reference = false
"""


def rendered_hashes() -> dict[str, str]:
    """sha256 of every deck and data file of the paper, demo and smoke presets."""
    got = {}
    for preset in ("paper", "demo", "smoke"):
        for case in expand(resolve(None, preset)):
            files = build_case(case).files
            for name in ("in.slitflow", "in.resume", "particles.data"):
                got[f"{preset}/{case['case']['id']}/{name}"] = \
                    hashlib.sha256(files[name]).hexdigest()
    return got


def test_lattice_decks_are_byte_identical_to_the_recorded_ones():
    """Every deck and data file of the paper, demo and smoke presets renders as recorded in
    tests/decks/lattice_deck_hashes.json: options such as the settled packing leave the
    default decks alone. A deliberate change of the default decks records them anew with
    ``python -m tests.test_settled_packing``."""
    want = json.loads(HASHES.read_text())
    got = rendered_hashes()
    assert got.keys() == want.keys()
    assert [k for k in want if got[k] != want[k]] == []


@pytest.mark.parametrize("preset", ["smoke", "paper"])
def test_poured_positions_exact_count_inside_the_footprint_without_overlap(preset):
    s = resolve(f'preset = "{preset}"\n[particles]\npacking = "settled"\n')
    pos = poured_positions(s, 7)
    r = 0.5 * s["particles"]["diameter"]
    x0, x1, y0, y1 = footprint(s)
    assert pos.shape == (s["particles"]["count"], 3)
    assert pos[:, 0].min() >= x0 + r and pos[:, 0].max() <= x1 - r
    assert pos[:, 1].min() >= y0 + r and pos[:, 1].max() <= y1 - r
    assert pos[:, 2].min() >= r
    order = np.argsort(pos[:, 2])  # overlaps can only be between neighbours in z
    p = pos[order]
    dmin = np.inf
    for i in range(len(p)):
        near = p[i + 1:][p[i + 1:, 2] - p[i, 2] < 2 * r]
        if len(near):
            dmin = min(dmin, np.sqrt(((near - p[i]) ** 2).sum(axis=1)).min())
    assert dmin >= 2 * r


def test_poured_positions_reproducible_per_seed_and_not_a_lattice():
    s = resolve('preset = "smoke"\n[particles]\npacking = "settled"\n')
    a, b, c = poured_positions(s, 3), poured_positions(s, 3), poured_positions(s, 4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    xs = np.unique(np.round(a[:, 0], 9))
    assert len(xs) == len(a)  # random x: no two grains share a lattice column


def test_settled_resume_deck_is_the_lattice_one():
    """A case resumes only after its gate has opened: from then on it is the lattice's deck."""
    for lattice, settled in zip(expand(resolve(None, "smoke")),
                                expand(resolve('preset = "smoke"\n[particles]\n'
                                               'packing = "settled"\n')), strict=True):
        a, b = build_case(lattice).files, build_case(settled).files
        assert a["in.resume"] == b["in.resume"]
        assert a["in.slitflow"] != b["in.slitflow"] and a["particles.data"] != b["particles.data"]


def test_bad_packing_is_one_line_naming_the_field(tmp_path):
    with pytest.raises(StudyError) as err:
        resolve('[particles]\npacking = "random"\n')
    assert err.value.problems == ["particles.packing = 'random': must be one of 'lattice', "
                                  "'settled'"]
    (tmp_path / "bad.toml").write_text('preset = "smoke"\n[particles]\nsettle_ke = 0.0\n')
    res = slitflow_cli("prepare", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "particles.settle_ke = 0.0: must be in (0, 1]" in res.stderr


@pytest.mark.liggghts
def test_prepare_check_of_a_settled_case_is_short(tmp_path, has_liggghts):
    """``prepare --check`` cuts the settle stage to its few steps and skips the settled-height
    check, whose column has not fallen yet; the rest of the deck is the real one."""
    study = prepared_study(tmp_path, "smokecheck", SETTLED.format(name="smokecheck"))
    res = check_case(study / CASE, steps=100, keep=tmp_path / "work")
    assert res.ok, res.error + "\n" + res.output[-2000:]
    row = (tmp_path / "work/post/settle.txt").read_text().splitlines()[1].split()
    assert int(row[0]) == 100
    assert "mesh barrier containing 4 triangle(s) successful" in res.output


def _frame(path: Path) -> np.ndarray:
    """Rows of a dump: id type x y z vx vy vz omegax omegay omegaz radius mass."""
    return np.loadtxt(path, skiprows=9, ndmin=2)


@pytest.fixture(scope="module")
def settled_ran(tmp_path_factory, has_liggghts) -> Path:
    """The smoke preset's S/r 4 case with a settled packing, run by ``slitflow run``."""
    study = prepared_study(tmp_path_factory.mktemp("settled"), "smokesettled",
                           SETTLED.format(name="smokesettled"))
    res = slitflow_cli("run", str(study), "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    return study / CASE


@pytest.mark.liggghts
def test_settled_case_runs_and_releases_every_grain_from_behind_the_gate(settled_ran):
    case = settled_ran
    st = json.loads((case / "status.json").read_text())
    assert st["state"] == "done" and st["reason"] == "end_time", st
    manifest = json.loads((case / "case.json").read_text())
    plan = manifest["derived"]["settle"]
    g, p = manifest["parameters"]["geometry"], manifest["parameters"]["particles"]
    first = _frame(case / "post/particles_0.dump")  # written at the gate's removal
    assert len(first) == p["count"] == 150
    r = 0.5 * p["diameter"]
    assert first[:, 2].max() + r <= g["block_front"] + 0.01 * r  # nothing past the gate
    assert first[:, 2].min() - r >= g["block_front"] - g["block_length"] - 0.01 * r
    assert np.abs(first[:, 5:8]).max() < 0.1  # at rest when the gate opens
    assert first[:, 4].max() + r < plan["column_height"] - p["diameter"]  # it did settle
    # not a lattice: grain centres are not on the sites of the cubic lattice of the block
    sites = block_positions({"geometry": g, "particles": dict(p, count=160, jitter=0.0)}, 1)
    d = np.sqrt(((first[:, None, 2:5] - sites[None, :, :]) ** 2).sum(-1)).min(axis=1)
    assert np.median(d) > 0.1 * p["diameter"]
    # the measured packing: denser than random loose in the core, a plausible block overall
    rows = (case / "post/settle.txt").read_text().splitlines()
    assert rows[0].split() == ["step", "time", "ke", "top", "front", "mean_height",
                               "solid_fraction", "core_solid_fraction"]
    step, t_settle, ke, top, front, height, phi, core = map(float, rows[1].split())
    assert 0.5 <= core <= 0.64, core
    assert 0.4 <= phi <= core
    assert front <= g["block_front"] + 0.01 * r and top < g["height"]
    assert plan["fall_time"] <= t_settle < p["settle_max_time"]  # settled, not timed out
    assert ke < plan["ke"]
    # ... and the block's measured height matches its grains
    assert height == pytest.approx(2.0 * first[:, 4].mean(), rel=1e-3)


@pytest.mark.liggghts
def test_settled_case_time_starts_at_the_gate_removal(settled_ran):
    case = settled_ran
    manifest = json.loads((case / "case.json").read_text())
    dt, series_steps = manifest["derived"]["timestep"], manifest["derived"]["steps"]["series"]
    rows = np.loadtxt(case / "post/series.txt", skiprows=1, ndmin=2)
    assert rows[0, 0] == series_steps and rows[0, 1] == pytest.approx(series_steps * dt)
    assert rows[-1, 1] == pytest.approx(manifest["parameters"]["run"]["end_time"], abs=series_steps * dt)
    t0 = first_arrival(rows[:, 1], rows[:, 2:5])
    # the front needs some 0.3 s to run 0.6 m to the barrier: a clock counting the settling
    # too would put t0 beyond the settle time (about 1.4 s)
    settle_time = float((case / "post/settle.txt").read_text().splitlines()[1].split()[1])
    assert 0.1 < t0 < 0.8 < settle_time, (t0, settle_time)
    passed = np.loadtxt(case / "post/passed_particles.txt", skiprows=1, ndmin=2)
    assert len(passed) and t0 < passed[:, 1].min() and passed[:, 1].max() <= rows[-1, 1]
    dumps = sorted(int(f.stem.split("_")[1]) for f in (case / "post").glob("particles_*.dump"))
    assert dumps[0] == 0 and dumps[-1] * dt <= rows[-1, 1] + dt
    log = (case / "log.liggghts").read_text()
    assert log.count("SLITFLOW_SETTLED") == 1 and "ERROR" not in log


@pytest.mark.liggghts
@pytest.mark.serial  # it signals the runner at moments of a live run: a loaded worker misses them
def test_settled_case_interrupted_while_settling_and_while_flowing_resumes(tmp_path,
                                                                         has_liggghts):
    study = prepared_study(tmp_path, "smokesettledlong", SETTLED.format(name="smokesettledlong")
                           + "[run]\nend_time = 3.0\nhalt_time = 0.0\n")
    case = study / CASE
    # interrupted while settling: no restart file yet, the next run starts afresh
    runner = start_runner(study)
    wait_for(lambda: status(case).get("pid"))
    runner.send_signal(signal.SIGTERM)
    runner.communicate(timeout=60)
    assert status(case)["state"] == "pending" and not book_steps(case)
    assert not (case / "post/settle.txt").exists()  # the gate had not opened
    # interrupted while flowing: resumes from a restart file of the main phase
    runner = start_runner(study)
    wait_for(lambda: len(book_steps(case)) >= 3)
    runner.send_signal(signal.SIGTERM)
    runner.communicate(timeout=60)
    assert status(case)["state"] == "pending"
    res = slitflow_cli("run", str(study), "--quiet", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    st = status(case)
    assert st["state"] == "done" and st["restarts"] == 1, st
    assert [a["mode"] for a in st["attempts"]] == ["fresh", "fresh", "resume"]
    assert st["attempts"][-1]["from_step"] > 0
    rows = np.loadtxt(case / "post/series.txt", skiprows=1, ndmin=2)
    steps = rows[:, 0].astype(int)
    assert np.all(np.diff(steps) == steps[0])  # one row per interval, from the gate's removal
    assert int(rows[-1, 11]) == 150
    # the resumed run did not settle again
    assert "SLITFLOW_SETTLED" not in (case / "log.liggghts").read_text()
    assert math.isfinite(first_arrival(rows[:, 1], rows[:, 2:5]))


if __name__ == "__main__":
    HASHES.write_text(json.dumps(rendered_hashes(), indent=1, sort_keys=True) + "\n")
