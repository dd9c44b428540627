"""The halt criterion on real LIGGGHTS runs: it stops a deposit at rest soon after it comes to
rest and never while grains are still passing the slit.

The criterion (templates/partials/halt.j2): in consecutive windows of ``run.halt_time``, the run
stops at the end of a window in which at least half the checks, and the last one, found the
retained kinetic energy below ``run.halt_ke`` and no grain crossed the gauge.

The study is the smoke geometry with a wide slit (S/r 8, most of the mass drains) and the closed
reference, run long enough for both to come to rest; grains past the sink plane are deleted, and
the halt watches the kinetic energy of the grains upstream of the gauge (``ke_ret``), as in
the ``paper`` preset.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from slitflow.io.series import read_series
from tests.conftest import prepared_study, slitflow_cli

HALT_TOML = """preset = "smoke"
[study]
name = "halt"
[sweep]
slit_over_r = [8.0]
[run]
end_time = 10.0
halt_time = 0.2
check_interval = 0.05
delete_distance = 0.3
halt_grains = "retained"
"""


@pytest.fixture(scope="module")
def halted_study(tmp_path_factory, has_liggghts):
    study = prepared_study(tmp_path_factory.mktemp("halt"), "halt", HALT_TOML)
    res = slitflow_cli("run", str(study), "--jobs", "2", "--quiet")
    assert res.returncode == 0, res.stderr
    return study


@pytest.mark.liggghts
@pytest.mark.parametrize("case", ["theta40_closed", "theta40_Sr8"])
def test_halt_fires_soon_after_the_retained_mass_is_at_rest(halted_study, case):
    folder = halted_study / case
    st = json.loads((folder / "status.json").read_text())
    run = json.loads((folder / "case.json").read_text())["parameters"]["run"]
    assert st["state"] == "done" and st["reason"] == "quiescent", st
    s = read_series(folder / "post" / "series.txt")
    t, ke_ret, passed = (s[c].to_numpy(float) for c in ("time", "ke_ret", "passed_mass"))
    t_halt = t[-1]
    assert t_halt < run["end_time"] - run["check_interval"]
    # at rest: over the last halt window the retained energy was below the threshold in the
    # median, and no grain crossed the gauge ...
    window = t > t_halt - run["halt_time"] + 1e-9
    assert np.median(ke_ret[window]) < run["halt_ke"]
    assert passed[window].max() == passed[window].min()
    # ... and the run stopped within two windows of the median coming below the threshold
    rows = max(1, int(round(run["halt_time"] / (t[1] - t[0]))))
    med = s["ke_ret"].rolling(rows, min_periods=rows).median().to_numpy()
    moving = np.nonzero(med >= run["halt_ke"])[0]
    came_to_rest = t[moving[-1]] if len(moving) else 0.0
    assert t_halt - came_to_rest <= 2.0 * run["halt_time"] + 2.0 * run["check_interval"] + 1e-9


@pytest.mark.liggghts
def test_halt_never_fires_while_the_slit_discharges(halted_study):
    folder = halted_study / "theta40_Sr8"
    s = read_series(folder / "post" / "series.txt")
    t, ke_ret, passed = (s[c].to_numpy(float) for c in ("time", "ke_ret", "passed_mass"))
    run = json.loads((folder / "case.json").read_text())["parameters"]["run"]
    grain = json.loads((folder / "case.json").read_text())["derived"]["grain_mass"]
    # the slit really discharged a large part of the block
    released = json.loads((folder / "case.json").read_text())["derived"]["released_mass"]
    assert passed[-1] > 0.3 * released
    # the last grain passed the gauge well before the halt window began
    last_pass = t[np.nonzero(np.diff(passed) > 0.5 * grain)[0][-1] + 1]
    assert last_pass < t[-1] - run["halt_time"]
    # while grains were passing, the retained energy was far above the threshold
    passing = np.nonzero(np.diff(passed) > 0.5 * grain)[0]
    assert np.all(ke_ret[passing] > run["halt_ke"])
