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


def prepared_study(base: Path, name: str, toml: str | None = None) -> Path:
    """``slitflow prepare`` (the real command) of the preset ``name``, or of the study text
    ``toml``, into ``base/name``."""
    out = base / name
    if toml is None:
        source = ["--preset", name]
    else:
        (base / f"{name}.toml").write_text(toml)
        source = [str(base / f"{name}.toml")]
    res = slitflow_cli("prepare", *source, "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


def private_copy(study: Path, tmp_path: Path) -> Path:
    """A copy of a session-wide study that one test may change."""
    dst = tmp_path / study.name
    shutil.copytree(study, dst)
    return dst


@pytest.fixture(scope="session")
def smoke_study(tmp_path_factory) -> Path:
    """The smoke preset, prepared once (read-only for tests: copy before changing it)."""
    return prepared_study(tmp_path_factory.mktemp("smoke"), "smoke")


@pytest.fixture
def smoke_copy(smoke_study, tmp_path) -> Path:
    """A private copy of the prepared smoke study."""
    return private_copy(smoke_study, tmp_path)


@pytest.fixture(scope="session")
def smoke_ran(smoke_study, has_liggghts, tmp_path_factory) -> Path:
    """A copy of the smoke study with both cases run by bare ``liggghts`` (read-only: copy it).

    No runner, so there is no status.json; the report reads the deck's SLITFLOW_HALT line from
    ``out.txt``, where :func:`slitflow.liggghts.run` puts LIGGGHTS' output.
    """
    dst = tmp_path_factory.mktemp("smoke_ran") / "smoke"
    shutil.copytree(smoke_study, dst)
    for case in sorted(p for p in dst.iterdir() if (p / "in.slitflow").exists()):
        liggghts.run("in.slitflow", case, output="out.txt", timeout=300)
    return dst


# ---- runner tests (slitflow run) ------------------------------------------------------------

LONG_SMOKE_TOML = """preset = "smoke"
[study]
name = "smokelong"
[run]
end_time = 3.0
halt_time = 0.0
"""


@pytest.fixture(scope="session")
def long_smoke_study(tmp_path_factory) -> Path:
    """Smoke with a 3 s fixed duration (15 restart files, a few seconds of wall time): long
    enough to kill, interrupt or time out a case in the middle of its run. Read-only."""
    return prepared_study(tmp_path_factory.mktemp("smokelong"), "smokelong", LONG_SMOKE_TOML)


@pytest.fixture
def long_smoke_copy(long_smoke_study, tmp_path) -> Path:
    return private_copy(long_smoke_study, tmp_path)


# ---- reports of real cases (the committed reproduction archive) -----------------------------

PAPER_ARCHIVE = ROOT / "docs" / "reproduction" / "paper"
#: F_max^N of 10.4 and 9.6 kN side by side at 20° (once `1.039e+04` beside `9588` in one
#: column), 62 and 51 kN at 40°; jammed and not.
PAPER_REPORT_CASES = ["theta20_closed", "theta20_Sr2", "theta20_Sr3", "theta40_closed",
                      "theta40_Sr10"]


def paper_subset(root: Path, cases: list[str], source: Path = PAPER_ARCHIVE) -> Path:
    """An archive at ``root`` holding ``cases`` of a committed reproduction archive (real
    LIGGGHTS cases; by default the Table-1 paper study's), copied so that nothing is written
    into docs/reproduction."""
    import json

    if not (source / "archive.json").is_file():
        pytest.skip(f"the reproduction archive {source.name} is not in this checkout")
    (root / "cases").mkdir(parents=True)
    idx = json.loads((source / "archive.json").read_text())
    idx["cases"] = {k: v for k, v in idx["cases"].items() if k in cases}
    study = json.loads((source / "study.json").read_text())
    study["cases"] = [c for c in study["cases"] if c["id"] in cases]
    (root / "archive.json").write_text(json.dumps(idx))
    (root / "study.json").write_text(json.dumps(study))
    for cid in cases:
        shutil.copy(source / "cases" / f"{cid}.h5", root / "cases" / f"{cid}.h5")
    return root


def built_once(tmp_path_factory, name: str, build) -> Path:
    """``build(folder)`` into a fresh folder, once per test run: under pytest-xdist the
    workers share one folder beside their own temporary roots, the first builds it under a
    file lock and the others wait for it and use it (so it must be read-only for the tests).
    Without xdist it is an ordinary session folder."""
    import fcntl
    import os

    if "PYTEST_XDIST_WORKER" not in os.environ:
        folder = tmp_path_factory.mktemp(name)
        build(folder)
        return folder
    root = tmp_path_factory.getbasetemp().parent  # shared by the workers of this run
    folder, done = root / name, root / f"{name}.done"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            build(folder)
            done.touch()
    return folder


def _build_paper_report(base: Path) -> None:
    arch = paper_subset(base / "arch", PAPER_REPORT_CASES)
    res = slitflow_cli("report", str(arch), "--out", str(base / "rep"), timeout=1800)
    assert res.returncode == 0, res.stderr


@pytest.fixture(scope="session")
def paper_report(tmp_path_factory) -> Path:
    """The folder of ``slitflow report`` (tables, figures, report.md/html) of a few cases of
    the reproduction archive (read-only; built once, also under xdist: it takes minutes)."""
    if not (PAPER_ARCHIVE / "archive.json").is_file():
        pytest.skip(f"the reproduction archive {PAPER_ARCHIVE.name} is not in this checkout")
    return built_once(tmp_path_factory, "paper_report", _build_paper_report) / "rep"


# ---- order: the slow files first ------------------------------------------------------------

def pytest_collection_modifyitems(session, config, items):
    """Files with a ``slow`` test first, each file's tests in their own order.

    Under ``pytest -n N --dist loadfile`` a worker takes the next whole file when it is free,
    in this order; a long file collected last would run alone at the end. Longest first keeps
    the workers busy to the end (the greedy rule for scheduling jobs on N machines).
    """
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)  # stable: file order kept
