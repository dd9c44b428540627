"""Shared fixtures: real prepared studies and real LIGGGHTS runs, built once per session."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from slitflow import liggghts

ROOT = Path(__file__).resolve().parent.parent


def slitflow_cli(*args: str, cwd: Path | None = None, timeout: float = 600,
                 **kw) -> subprocess.CompletedProcess:
    """Run the real console entry point in a subprocess (exit codes and stderr as a user sees)."""
    return subprocess.run([sys.executable, "-m", "slitflow.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, **kw)


@pytest.fixture(scope="session")
def has_liggghts() -> str:
    exe = liggghts.binary()
    if exe is None:
        pytest.fail("liggghts is not installed: `make test` installs it with apt-get")
    return exe


@pytest.fixture(scope="session")
def smoke_study(tmp_path_factory) -> Path:
    """The smoke preset, prepared once (read-only for tests: copy before changing it)."""
    out = tmp_path_factory.mktemp("smoke") / "smoke"
    res = slitflow_cli("prepare", "--preset", "smoke", "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture
def smoke_copy(smoke_study, tmp_path) -> Path:
    """A private copy of the prepared smoke study."""
    dst = tmp_path / "smoke"
    shutil.copytree(smoke_study, dst)
    return dst
