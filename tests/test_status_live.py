"""``slitflow status`` shows a running case move: a real LIGGGHTS run, read from outside."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from slitflow.cli.status import rows
from tests.conftest import prepared_study, slitflow_cli

pytestmark = [pytest.mark.liggghts]


#: Smoke, one case, long enough (~10 s of wall time on an idle machine) for several progress
#: writes.
TOML = """preset = "smoke"
[study]
name = "smokelive"
[sweep]
slit_over_r = [4.0]
[run]
end_time = 40.0
halt_time = 0.0
"""


def test_status_of_a_running_case_advances(tmp_path, has_liggghts):
    long_smoke_copy = prepared_study(tmp_path, "smokelive", TOML)
    case = "theta40_Sr4"
    proc = subprocess.Popen([sys.executable, "-m", "slitflow.cli", "run-case",
                             str(long_smoke_copy / case)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    seen: list[tuple[float, float]] = []  # (wall clock, sim_time) while running
    printed = ""
    try:
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline:
            st = next(r for r in rows(long_smoke_copy) if r["id"] == case)
            if st["state"] == "running" and st.get("progress"):
                seen.append((time.monotonic(), st["sim_time"]))
                if not printed and st["sim_time"] > 0:
                    printed = slitflow_cli("status", str(long_smoke_copy)).stdout
            time.sleep(0.5)
    finally:
        if proc.poll() is None:
            proc.terminate()
        proc.wait(30)
    assert proc.returncode == 0, proc.stderr.read()
    sims = [s for _, s in seen]
    assert len(set(sims)) >= 2 and sims == sorted(sims), f"no progress on disk: {seen}"
    first = next(t for t, s in seen if s == sims[0])
    later = [s for t, s in seen if t - first >= 2.0]
    assert later and later[-1] > sims[0], "sim time did not advance between calls seconds apart"
    row = next(ln for ln in printed.splitlines() if ln.startswith(case))
    assert " running " in row and " 0.000 " not in row and "0:00:00" not in row, row
    final = next(r for r in rows(long_smoke_copy) if r["id"] == case)
    assert final["state"] == "done" and "progress" not in final
