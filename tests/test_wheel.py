"""``pip install .`` (not editable) into a fresh venv works on its own: the deck templates and
presets travel inside the wheel, and the ``slitflow`` command it installs prepares, runs and
reports the smoke preset from a folder outside the repository.

The fresh venv gets the third-party dependencies through a ``.pth`` line naming the test venv's
site-packages (only the build backend is fetched), but not its editable slitflow: a path listed in a
``.pth`` file is put on ``sys.path`` without running the ``.pth`` files inside it, which is where
the editable install's import hook lives.
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.liggghts
@pytest.mark.slow
def test_pip_install_into_a_fresh_venv_prepares_runs_and_reports(tmp_path, has_liggghts):
    venv, work = tmp_path / "venv", tmp_path / "work"
    work.mkdir()
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=120, stdin=subprocess.DEVNULL)
    py = venv / "bin" / "python"
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          check=True, capture_output=True, text=True).stdout.strip()
    Path(site, "_deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "SLITFLOW_TEMPLATES", "VIRTUAL_ENV")}
    subprocess.run([py, "-m", "pip", "-q", "--disable-pip-version-check", "install",
                    "--no-deps", str(ROOT)],
                   check=True, timeout=600, cwd=work, env=env, stdin=subprocess.DEVNULL)
    slitflow = venv / "bin" / "slitflow"
    assert slitflow.is_file()

    where = subprocess.run([py, "-c", "import slitflow; print(slitflow.__file__)"],
                           cwd=work, env=env, capture_output=True, text=True, check=True)
    assert where.stdout.strip().startswith(site), where.stdout
    for args in (("prepare", "--preset", "smoke", "--out", "smoke"), ("run", "smoke", "--quiet"),
                 ("report", "smoke", "--no-vtk")):
        res = subprocess.run([slitflow, *args], cwd=work, env=env, capture_output=True,
                             text=True, timeout=600, stdin=subprocess.DEVNULL)
        assert res.returncode == 0, (args, res.stdout[-1000:], res.stderr[-1000:])
    assert "theta40_Sr4" in (work / "smoke" / "metrics.csv").read_text()
    assert (work / "smoke" / "theta40_Sr4" / "in.slitflow").read_text().startswith("# slitflow")
