"""The built wheel works on its own: the deck templates and presets travel inside it.

The wheel is built with pip (non-editable), installed into a private folder and put first on
the import path of a process started outside the repository, which then prepares, runs and
reports the smoke preset.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.liggghts
def test_wheel_prepares_runs_and_reports_outside_the_repository(tmp_path, has_liggghts):
    wheels, target, work = tmp_path / "wheels", tmp_path / "site", tmp_path / "work"
    work.mkdir()
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    subprocess.run(pip + ["wheel", "--no-deps", "-w", str(wheels), str(ROOT)], check=True,
                   timeout=600, stdin=subprocess.DEVNULL)
    wheel = next(wheels.glob("slitflow-*.whl"))
    subprocess.run(pip + ["install", "--no-deps", "--target", str(target), str(wheel)],
                   check=True, timeout=300, stdin=subprocess.DEVNULL)
    env = dict(os.environ, PYTHONPATH=str(target))
    env.pop("SLITFLOW_TEMPLATES", None)

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "slitflow.cli", *args], cwd=work, env=env,
                              capture_output=True, text=True, timeout=600,
                              stdin=subprocess.DEVNULL)

    where = subprocess.run([sys.executable, "-c", "import slitflow; print(slitflow.__file__)"],
                           cwd=work, env=env, capture_output=True, text=True, check=True)
    assert where.stdout.strip().startswith(str(target)), where.stdout
    for args in (("prepare", "--preset", "smoke", "--out", "smoke"), ("run", "smoke", "--quiet"),
                 ("report", "smoke", "--no-vtk")):
        res = cli(*args)
        assert res.returncode == 0, (args, res.stdout[-1000:], res.stderr[-1000:])
    assert "theta40_Sr4" in (work / "smoke" / "metrics.csv").read_text()
    assert (work / "smoke" / "theta40_Sr4" / "in.slitflow").read_text().startswith("# slitflow")
