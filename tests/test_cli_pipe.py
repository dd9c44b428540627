"""A reader that goes away (``slitflow report DIR | head -1``) does not abandon the command:
its files are written, it exits with its own code and prints no traceback."""

from __future__ import annotations

import subprocess
import sys

import pandas as pd
import pytest

from tests.conftest import private_copy


def _with_closed_stdout(*args: str) -> tuple[int, str]:
    """Run ``slitflow ARGS`` with a stdout pipe whose read end is closed before it writes."""
    proc = subprocess.Popen([sys.executable, "-m", "slitflow.cli", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    return proc.wait(timeout=300), err


@pytest.mark.liggghts
def test_report_to_a_closed_pipe_writes_its_files(smoke_ran, tmp_path):
    study = private_copy(smoke_ran, tmp_path)
    rc, err = _with_closed_stdout("report", "--no-pictures", str(study), "--no-vtk", "--no-h5", "--no-figures")
    assert rc == 0, err
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    df = pd.read_csv(study / "metrics.csv")
    assert len(df) == 2 and (study / "report.md").exists()


def test_status_to_a_closed_pipe_is_quiet(smoke_study):
    rc, err = _with_closed_stdout("status", str(smoke_study))
    assert rc == 0 and err == "", err
