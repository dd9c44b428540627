"""A finished smoke study whose files are damaged one at a time: status, report and run must
each give a clear answer (no traceback), and nothing a run finished may be lost.

The study is the real ``smoke`` preset run by the real LIGGGHTS (once per module); each damage
is applied to a copy. The commands run in-process through :func:`slitflow.cli.main` (a Python
start-up per call would triple the CPU time), so any exception escaping a command fails the
test with its traceback.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import shutil
from pathlib import Path

import pytest

from slitflow.cli import main as slitflow_main
from tests.conftest import prepared_study

pytestmark = [pytest.mark.liggghts]

CASE = "theta40_Sr4"  # the damaged case; theta40_closed must come through untouched
#: One representative of every kind of file a finished case folder and the study root hold.
CASE_FILES = ["case.json", "status.json", "in.slitflow", "in.resume", "particles.data",
              "meshes/barrier.stl", "meshes/gauge.stl", "post/series.txt",
              "post/passed_particles.txt", "post/particles_*.dump", "restart/book.txt",
              "restart/final.bin", "restart/restart_*.bin", "log.liggghts", "run.log",
              "case.h5", "paraview/case.pvd", "paraview/particles/particles_*.vtp"]
ROOT_FILES = ["study.json", "study.toml", "metrics.csv", "report.md"]
DAMAGES = ["truncate", "empty", "random", "wrong_type", "delete"]
#: Files whose loss is the damage itself, or which ``report`` rewrites from the run output.
DERIVED = ("case.h5", "paraview/", "metrics", "report", "replicates", "design", "figures/",
           "pictures/")


@pytest.fixture(scope="module")
def finished(tmp_path_factory, has_liggghts) -> Path:
    study = prepared_study(tmp_path_factory.mktemp("damage"), "smoke")
    assert _cli("run", str(study), "--quiet")[0] == 0
    assert _cli("report", str(study), "--no-figures")[0] == 0
    return study


def _cli(*args: str) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = slitflow_main(list(args))
        except SystemExit as exc:  # argparse
            rc = int(exc.code or 0)
    return rc, out.getvalue() + err.getvalue()


def _pick(root: Path, pattern: str) -> Path:
    hits = sorted(root.glob(pattern))
    assert hits, f"the finished smoke study has no {pattern}"
    return hits[-1]


def _damage(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncate":
        path.write_bytes(data[: max(1, len(data) // 2 - 7)])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "random":
        path.write_bytes(hashlib.sha256(path.name.encode()).digest() * 8 + b"\xff\xfe")
    elif how == "wrong_type":
        path.write_text(json.dumps(["not", "an", "object"]) if path.suffix == ".json"
                        else json.dumps({"state": 7}))
    else:
        path.unlink()


def _fingerprint(study: Path) -> dict[str, str]:
    """Content of every run output (not the derived report files)."""
    return {p.relative_to(study).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(study.rglob("*")) if p.is_file()
            and not any(d in p.relative_to(study).as_posix() for d in DERIVED)
            and not p.name.startswith(".")}


CASES = [(f"{CASE}/{f}", how) for f in CASE_FILES for how in DAMAGES] + \
        [(f, how) for f in ROOT_FILES for how in DAMAGES]


@pytest.mark.parametrize(("target", "how"), CASES, ids=[f"{t}-{h}" for t, h in CASES])
def test_damaged_file(finished, tmp_path, target, how):
    study = tmp_path / "study"
    shutil.copytree(finished, study)
    victim = _pick(study, target)
    rel = victim.relative_to(study).as_posix()
    _damage(victim, how)
    before = _fingerprint(study)

    rc, out = _cli("status", str(study))
    assert rc in (0, 2) and "Traceback" not in out, out
    if rel == "study.json":
        assert rc == 2 and "study.json" in out and out.count("\n") == 1, out
    else:
        assert rc == 0, out
        row = next(ln for ln in out.splitlines() if ln.startswith(CASE))
        if rel.endswith("status.json"):
            assert " unknown " in row and "status.json" in row, row  # never "pending"
        else:
            assert " done " in row, row

    # the 3-D pictures read the dumps only (test_render_report covers them); drawing them for
    # every other damage would be most of this module's time
    quick = [] if rel.endswith(".dump") else ["--no-pictures"]
    rc, out = _cli("report", str(study), "--no-figures", "--no-vtk", *quick)
    assert "Traceback" not in out, out
    if rel == "study.json":
        assert rc == 2 and out.count("\n") == 1, out
    else:
        assert rc == 0, out
        metrics = (study / "metrics.csv").read_text()
        other = next(ln for ln in metrics.splitlines() if ln.startswith("theta40_closed,"))
        assert ",done," in other, "the undamaged case must be reported as done"
        assert any(ln.startswith(f"{CASE},") for ln in metrics.splitlines())

    rc, out = _cli("run", str(study), "--quiet")
    assert rc in (0, 2) and "Traceback" not in out, out
    if rel.endswith("status.json") or rel == "study.json":
        assert rc == 2 and out.strip(), "refused with a message"
    after = _fingerprint(study)
    lost = {k for k in before if after.get(k) != before[k]}
    assert not lost, f"finished output changed or lost: {sorted(lost)}"
