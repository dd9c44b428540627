"""`slitflow archive` and `report`/`run` on an archive, end to end on real smoke runs."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import pandas as pd
import pytest

from slitflow.archive.write import LOCK
from tests.conftest import prepared_study, slitflow_cli


def _run(study: Path, *extra: str) -> str:
    res = slitflow_cli("run", str(study), "--jobs", "2", "--plain", *extra, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout


def _figures(root: Path) -> list[str]:
    return sorted(p.relative_to(root).as_posix() for p in (root / "figures").rglob("*")
                  if p.is_file())


@pytest.fixture(scope="module")
def smoke_done(has_liggghts, tmp_path_factory) -> Path:
    """The smoke preset prepared and run by `slitflow run` (read-only: copy before changing)."""
    study = prepared_study(tmp_path_factory.mktemp("arch_smoke"), "smoke")
    _run(study)
    return study


def test_report_of_archive_equals_report_of_run_folder(smoke_done, tmp_path):
    study = shutil.copytree(smoke_done, tmp_path / "smoke")
    res = slitflow_cli("report", str(study), "--no-vtk")   # pictures too: never archived
    assert res.returncode == 0, res.stderr
    arch = tmp_path / "arch"
    res = slitflow_cli("archive", str(study), "--out", str(arch))
    assert res.returncode == 0, res.stderr
    assert "theta40_Sr4: written" in res.stdout
    assert sorted(p.name for p in arch.iterdir() if p.name != LOCK) == [
        "archive.json", "cases", "metrics.csv", "study.json", "study.toml"]
    for h5 in (arch / "cases").glob("*.h5"):
        assert h5.stat().st_size < 1_000_000
    with h5py.File(arch / "cases" / "theta40_Sr4.h5") as f:
        assert f.attrs["state"] == "done"
        assert {"fx", "fy", "fz", "mx", "my", "mz", "passed_mass", "ke", "natoms"} \
            <= set(f["series"])
        assert f["frames/count"].shape == (10, 10)  # 10 frames x 10 intervals
        assert f["final/x"].shape[0] > 0 and "omegaz" in f["final"]

    out = tmp_path / "from_archive"
    res = slitflow_cli("report", "--no-pictures", str(arch), "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "no case.h5 or ParaView files" in res.stdout
    a, b = pd.read_csv(study / "metrics.csv"), pd.read_csv(out / "metrics.csv")
    assert a["F_max_N"].notna().all() and a.loc[a["case"] == "theta40_Sr4", "n_frames"].iloc[0]
    # the design numbers divide by a velocity squared taken at one row of the series, whose
    # quantum is 2^-21 of the column's largest magnitude, not of that row's value
    from slitflow.metrics.design import COLUMNS as DESIGN
    design = [c for c in a.columns if c in DESIGN or c.startswith("design_")]
    pd.testing.assert_frame_equal(a.drop(columns=design), b.drop(columns=design), rtol=1e-6)
    pd.testing.assert_frame_equal(a[design], b[design], rtol=1e-4)
    assert _figures(study) == _figures(out) and len(_figures(out)) >= 14
    assert "Source is an archive" in (out / "report.md").read_text()

    # float64 storage: the same numbers to the last digit; archiving again changes nothing
    exact = tmp_path / "exact"
    assert slitflow_cli("archive", str(study), "--out", str(exact), "--precision",
                        "double").returncode == 0
    assert slitflow_cli("report", "--no-pictures", str(exact), "--no-figures").returncode == 0
    pd.testing.assert_frame_equal(a, pd.read_csv(exact / "metrics.csv"), rtol=1e-13)
    before = {p: p.stat().st_mtime_ns for p in (arch / "cases").iterdir()}
    res = slitflow_cli("archive", str(study), "--out", str(arch))
    assert res.stdout.count(": unchanged") == 2, res.stdout
    assert before == {p: p.stat().st_mtime_ns for p in (arch / "cases").iterdir()}
    assert not list(arch.rglob(".*.tmp"))


def test_run_with_archive_runs_only_the_missing_case(has_liggghts, tmp_path):
    first = prepared_study(tmp_path / "a", "smoke")
    _run(first, "--case", "theta40_closed")  # interrupted between batches
    arch = tmp_path / "arch"
    res = slitflow_cli("archive", str(first), "--out", str(arch))
    assert res.returncode == 0, res.stderr
    assert "theta40_Sr4: status only (pending)" in res.stdout

    second = prepared_study(tmp_path / "b", "smoke")  # a fresh prepare elsewhere
    out = _run(second, "--archive", str(arch))
    assert "1 to run, 1 skipped (archived)" in out
    assert not (second / "theta40_closed" / "status.json").exists()
    assert json.loads((second / "theta40_Sr4" / "status.json").read_text())["state"] == "done"

    res = slitflow_cli("archive", str(second), "--out", str(arch))
    assert "theta40_closed: kept" in res.stdout and "theta40_Sr4: written" in res.stdout
    idx = json.loads((arch / "archive.json").read_text())
    assert {c: e["state"] for c, e in idx["cases"].items()} == {
        "theta40_closed": "done", "theta40_Sr4": "done"}
    assert slitflow_cli("report", "--no-pictures", str(arch), "--no-figures").returncode == 0
    df = pd.read_csv(arch / "metrics.csv").set_index("case")
    assert (df["state"] == "done").all()
    assert df.loc["theta40_Sr4", "F_over_F0"] == pytest.approx(
        df.loc["theta40_Sr4", "F_max_N"] / df.loc["theta40_closed", "F_max_N"])
    # nothing left to run
    assert "0 to run, 2 skipped" in _run(second, "--archive", str(arch))


def test_broken_cases_are_flagged_and_the_others_reported(smoke_done, tmp_path):
    study = shutil.copytree(smoke_done, tmp_path / "smoke")
    closed, open_ = study / "theta40_closed", study / "theta40_Sr4"
    (open_ / "status.json").write_text("{not json")
    arch = tmp_path / "arch"
    assert slitflow_cli("archive", str(study), "--out", str(arch)).returncode == 0

    (closed / "case.json").write_text("{truncated")
    res = slitflow_cli("report", "--no-pictures", str(study), "--no-vtk", "--no-figures")
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    assert "skipped theta40_closed: invalid (case.json unreadable" in res.stdout
    df = pd.read_csv(study / "metrics.csv").set_index("case")
    assert df.loc["theta40_Sr4", "state"] == "done"  # from the LIGGGHTS log
    assert "status.json unreadable" in df.loc["theta40_Sr4", "flags"]
    assert df.loc["theta40_Sr4", "F_max_N"] > 0

    (open_ / "post" / "series.txt").write_text("")
    res = slitflow_cli("report", "--no-pictures", str(study), "--no-vtk", "--no-figures")
    assert res.returncode == 0, res.stderr
    assert "flagged theta40_Sr4: " in res.stdout and "series unreadable" in res.stdout

    # in the archive: one case file cut short, the other one still reported
    f = arch / "cases" / "theta40_closed.h5"
    f.write_bytes(f.read_bytes()[:5000])
    res = slitflow_cli("report", "--no-pictures", str(arch), "--no-figures")
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    df = pd.read_csv(arch / "metrics.csv").set_index("case")
    assert df.loc["theta40_closed", "state"] == "invalid"
    assert "cases/theta40_closed.h5 unreadable" in df.loc["theta40_closed", "flags"]
    assert df.loc["theta40_Sr4", "F_max_N"] > 0
    assert "status.json unreadable" in df.loc["theta40_Sr4", "flags"]


def test_user_errors_are_one_line_and_write_nothing(smoke_done, tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("x")
    res = slitflow_cli("archive", str(smoke_done), "--out", str(other))
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "not empty" in res.stderr
    assert sorted(p.name for p in other.iterdir()) == ["keep.txt"]

    arch = tmp_path / "arch"
    assert slitflow_cli("archive", str(smoke_done), "--out", str(arch)).returncode == 0
    res = slitflow_cli("report", "--no-pictures", str(arch), "--intervals", "5", "--out", str(tmp_path / "r"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "--intervals" in res.stderr
    res = slitflow_cli("report", "--no-pictures", str(arch), "--clog-min-retained", "1.5",
                       "--out", str(tmp_path / "r2"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "--clog-min-retained" in res.stderr and not (tmp_path / "r2").exists()
    res = slitflow_cli("report", "--no-pictures", str(arch), "--covariate-slopes", "40", "30",
                       "--out", str(tmp_path / "r3"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "--covariate-slopes" in res.stderr and not (tmp_path / "r3").exists()
    res = slitflow_cli("run", str(smoke_done), "--archive", str(tmp_path / "nope"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "archive" in res.stderr


def test_unfinished_cases_of_other_inputs_never_replace_archived_results(smoke_done, tmp_path):
    """A study prepared anew with another deck (other input hashes) and not yet run, archived
    into the same archive, leaves the finished results there; `run --archive` still runs its
    cases, because their inputs differ."""
    arch = tmp_path / "arch"
    assert slitflow_cli("archive", str(smoke_done), "--out", str(arch)).returncode == 0
    before = json.loads((arch / "archive.json").read_text())["cases"]
    redo = prepared_study(tmp_path, "smoke2", 'preset = "smoke"\n[study]\nname = "smoke"\n'
                                              "[run]\nhalt_time = 0.3\n")
    res = slitflow_cli("archive", str(redo), "--out", str(arch))
    assert res.returncode == 0, res.stderr
    assert "of other inputs" in res.stdout
    after = json.loads((arch / "archive.json").read_text())["cases"]
    for cid, entry in before.items():
        assert after[cid]["state"] == "done" and after[cid]["input_hash"] == entry["input_hash"]
    plan = slitflow_cli("run", str(redo), "--archive", str(arch), "--quiet")
    assert plan.returncode == 0, plan.stderr
    assert "2 done" in plan.stdout, plan.stdout


def test_status_of_an_archive_shows_the_archived_states(smoke_done, tmp_path):
    study = shutil.copytree(smoke_done, tmp_path / "smoke")
    arch = tmp_path / "arch"
    assert slitflow_cli("archive", str(study), "--out", str(arch)).returncode == 0
    res = slitflow_cli("status", str(arch), "--json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    states = {r["id"]: r["state"] for r in rows}
    ids = [c["id"] for c in json.loads((study / "study.json").read_text())["cases"]]
    assert states == {i: "done" for i in ids}
    # the run's own numbers come with the archived status.json
    for r in rows:
        own = json.loads((study / r["id"] / "status.json").read_text())
        assert r["sim_time"] == own["sim_time"] > 0 and r["wall_time_s"] == own["wall_time_s"]
    assert f"{rows[0]['sim_time']:.3f}" in slitflow_cli("status", str(arch)).stdout
    index = json.loads((arch / "archive.json").read_text())
    index["cases"].pop(ids[0])
    (arch / "archive.json").write_text(json.dumps(index))
    res = slitflow_cli("status", str(arch), "--json")
    assert {r["id"]: r["state"] for r in json.loads(res.stdout)}[ids[0]] == "pending"
    (arch / "archive.json").write_text("{")
    res = slitflow_cli("status", str(arch))
    assert res.returncode == 2 and "archive.json" in res.stderr
    assert "Traceback" not in res.stderr
