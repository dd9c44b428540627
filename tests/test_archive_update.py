"""``slitflow run --archive DIR --update-archive``: each case goes into the archive as soon as
it is done, so a campaign stopped later keeps it; and archive updates wait for each other."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from slitflow.archive.write import LOCK, archive_lock, archive_study
from tests.conftest import prepared_study, slitflow_cli


def _ids(study: Path) -> list[str]:
    return [c["id"] for c in json.loads((study / "study.json").read_text())["cases"]]


@pytest.fixture(scope="module")
def updated(has_liggghts, tmp_path_factory) -> tuple[Path, Path, str]:
    """The smoke study run with --update-archive into a new archive (read-only)."""
    root = tmp_path_factory.mktemp("update_archive")
    study = prepared_study(root, "smoke")
    arch = root / "arch"
    res = slitflow_cli("run", str(study), "--jobs", "2", "--plain", "--archive", str(arch),
                       "--update-archive", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    return study, arch, res.stdout


@pytest.mark.liggghts
def test_each_finished_case_is_archived_by_the_run(updated, tmp_path):
    study, arch, out = updated
    ids = _ids(study)
    for cid in ids:
        assert f"{cid} archived -> {arch} (written)" in out, out
    index = json.loads((arch / "archive.json").read_text())
    hashes = {c["id"]: c["input_hash"] for c in json.loads(
        (study / "study.json").read_text())["cases"]}
    assert {cid: (e["state"], e["input_hash"]) for cid, e in index["cases"].items()} == {
        cid: ("done", hashes[cid]) for cid in ids}
    # the archive's own table describes what it now holds (no report has been run)
    table = pd.read_csv(arch / "metrics.csv")
    assert sorted(table["case"]) == sorted(ids) and (table["state"] == "done").all()
    res = slitflow_cli("report", "--no-pictures", str(arch), "--out", str(tmp_path / "rep"), "--no-figures")
    assert res.returncode == 0, res.stderr
    df = pd.read_csv(tmp_path / "rep" / "metrics.csv")
    assert (df["state"] == "done").all() and df["F_max_N"].notna().all()
    pd.testing.assert_frame_equal(df, table)


@pytest.mark.liggghts
def test_a_fresh_folder_of_the_study_runs_nothing_the_archive_holds(updated, tmp_path):
    _, arch, _ = updated
    again = prepared_study(tmp_path, "smoke")
    res = slitflow_cli("run", str(again), "--plain", "--archive", str(arch),
                       "--update-archive", timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert f"{len(_ids(again))} skipped (archived)" in res.stdout, res.stdout
    assert not any((again / cid / "status.json").exists() for cid in _ids(again))


@pytest.mark.liggghts
def test_an_archive_that_cannot_be_updated_is_refused_before_any_case_runs(updated, tmp_path):
    study, arch, _ = updated
    other = prepared_study(tmp_path, "other", 'preset = "smoke"\n[study]\nname = "other"\n')
    res = slitflow_cli("run", str(other), "--archive", str(arch), "--update-archive")
    assert res.returncode == 2 and "archive of study 'smoke', not 'other'" in res.stderr
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not any((other / cid / "status.json").exists() for cid in _ids(other))
    res = slitflow_cli("run", str(other), "--update-archive")
    assert res.returncode == 2 and "--update-archive needs --archive" in res.stderr


@pytest.mark.liggghts
def test_an_archive_update_waits_for_the_one_holding_the_lock(updated, tmp_path):
    study, _, _ = updated
    out = tmp_path / "arch"
    done = threading.Event()

    def update():
        archive_study(study, out)
        done.set()

    with archive_lock(out):
        worker = threading.Thread(target=update)
        worker.start()
        time.sleep(1.0)
        assert not done.is_set() and not (out / "archive.json").exists()
    worker.join(timeout=120)
    assert done.is_set()
    assert set(json.loads((out / "archive.json").read_text())["cases"]) == set(_ids(study))
    assert (out / LOCK).exists()  # the lock file stays; the archive's content does not list it
