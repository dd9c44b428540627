"""``slitflow run ... | head -1``: the reader going away must not stop the run."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


@pytest.mark.liggghts
def test_run_into_a_closed_pipe_finishes_the_cases(smoke_copy, has_liggghts):
    proc = subprocess.run(
        f"{sys.executable} -m slitflow.cli run {smoke_copy} --plain | head -1",
        shell=True, capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL,
        executable="/bin/bash")
    assert proc.stdout.startswith("study smoke"), proc.stdout
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr, proc.stderr
    for case in ("theta40_closed", "theta40_Sr4"):
        st = json.loads((smoke_copy / case / "status.json").read_text())
        assert st["state"] == "done", st
