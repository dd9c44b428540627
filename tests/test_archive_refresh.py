"""An archive keeps each case's decks; ``archive DIR --refresh-hashes`` renews legacy input
hashes; ``status DIR`` names the stale cases with the deck lines that differ. On a real smoke
run (LIGGGHTS) archived into a tmp folder."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import pytest

from slitflow.archive.inputs import read_decks
from slitflow.archive.layout import read_attrs
from slitflow.prepare.case import build_case
from slitflow.study import expand, load_study
from tests.conftest import prepared_study, slitflow_cli

CASES = ("theta40_closed", "theta40_Sr4")


@pytest.fixture(scope="module")
def archived(has_liggghts, tmp_path_factory) -> Path:
    """The smoke preset run and archived (read-only: copy before changing)."""
    base = tmp_path_factory.mktemp("refresh")
    study = prepared_study(base, "smoke")
    res = slitflow_cli("run", str(study), "--jobs", "2", "--quiet", timeout=300)
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("archive", str(study), "--out", str(base / "arch"), "-q")
    assert res.returncode == 0, res.stderr
    return base / "arch"


def _copy(archived: Path, tmp_path: Path) -> Path:
    return shutil.copytree(archived, tmp_path / "arch")


def _rendered() -> dict:
    return {c["case"]["id"]: build_case(c) for c in expand(load_study(None, preset="smoke"))}


def _as_legacy(arch: Path, drop_decks: bool = True) -> dict:
    """Make the archive look like one written before the decks were hashed normalized."""
    rendered = _rendered()
    idx = json.loads((arch / "archive.json").read_text())
    for cid in CASES:
        with h5py.File(arch / "cases" / f"{cid}.h5", "r+") as h5:
            h5.attrs["input_hash"] = rendered[cid].legacy_digest()
            if drop_decks:
                del h5["inputs"]
        idx["cases"][cid]["input_hash"] = rendered[cid].legacy_digest()
    (arch / "archive.json").write_text(json.dumps(idx, indent=2))
    return rendered


def test_archive_keeps_the_decks_and_no_absolute_path(archived):
    study = archived.parent / "smoke"
    for cid in CASES:
        path = archived / "cases" / f"{cid}.h5"
        decks = read_decks(path)
        assert decks == {n: (study / cid / n).read_bytes() for n in ("in.slitflow", "in.resume")}
        meta = json.loads(read_attrs(path)["meta"])
        assert meta["source"] == "smoke" and not Path(meta["source"]).is_absolute()
        assert str(archived.parent) not in path.read_bytes().decode("latin-1")


def test_refresh_renews_legacy_hashes_once_and_leaves_stale_cases(archived, tmp_path):
    arch = _copy(archived, tmp_path)
    rendered = _as_legacy(arch)
    # a stale case: its hash matches neither form of what prepare renders now
    with h5py.File(arch / "cases" / "theta40_closed.h5", "r+") as h5:
        h5.attrs["input_hash"] = "f" * 64
    stale_bytes = (arch / "cases" / "theta40_closed.h5").read_bytes()
    plan = prepared_study(tmp_path / "again", "smoke")
    res = slitflow_cli("run", str(plan), "--archive", str(arch), "--dry-run")
    assert res.returncode == 0 and "2 to run" in res.stdout, res.stdout  # legacy: runs again

    res = slitflow_cli("archive", str(arch), "--refresh-hashes")
    assert res.returncode == 0, res.stderr
    assert "1 refreshed, 0 already current, 1 stale" in res.stdout, res.stdout
    assert (arch / "cases" / "theta40_closed.h5").read_bytes() == stale_bytes
    a = read_attrs(arch / "cases" / "theta40_Sr4.h5")
    assert a["input_hash"] == rendered["theta40_Sr4"].manifest["input_hash"]
    assert read_decks(arch / "cases" / "theta40_Sr4.h5") == {
        n: rendered["theta40_Sr4"].files[n] for n in ("in.slitflow", "in.resume")}
    idx = json.loads((arch / "archive.json").read_text())
    assert idx["cases"]["theta40_Sr4"]["input_hash"] == a["input_hash"]
    study = {c["id"]: c for c in json.loads((arch / "study.json").read_text())["cases"]}
    assert study["theta40_Sr4"]["input_hash"] == a["input_hash"]
    assert not list(arch.rglob(".*.tmp"))

    before = {p: p.read_bytes() for p in arch.rglob("*") if p.is_file()}
    res = slitflow_cli("archive", str(arch), "--refresh-hashes")
    assert "0 refreshed, 1 already current, 1 stale" in res.stdout, res.stdout
    assert before == {p: p.read_bytes() for p in arch.rglob("*") if p.is_file()}

    res = slitflow_cli("run", str(plan), "--archive", str(arch), "--dry-run")
    assert res.returncode == 0 and "1 to run" in res.stdout, res.stdout
    assert "would run theta40_closed" in res.stdout
    assert "would run theta40_Sr4" not in res.stdout
    # the report reads the refreshed case as before
    res = slitflow_cli("report", "--no-pictures", str(arch), "--no-figures")
    assert res.returncode == 0, res.stderr
    assert "skipped theta40_Sr4" not in res.stdout


def test_refresh_against_another_study_file_changes_nothing(archived, tmp_path):
    arch = _copy(archived, tmp_path)
    _as_legacy(arch)
    other = tmp_path / "other.toml"
    other.write_text((arch / "study.toml").read_text().replace("halt_ke = 0.001",
                                                              "halt_ke = 0.002"))
    before = {p: p.read_bytes() for p in arch.rglob("*") if p.is_file()}
    res = slitflow_cli("archive", str(arch), "--refresh-hashes", "--study", str(other))
    assert res.returncode == 0, res.stderr
    assert "0 refreshed, 0 already current, 2 stale" in res.stdout, res.stdout
    assert before == {p: p.read_bytes() for p in arch.rglob("*") if p.is_file()}
    (arch / "study.toml").unlink()
    res = slitflow_cli("archive", str(arch), "--refresh-hashes")
    assert res.returncode == 2 and "--study FILE" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_status_names_stale_cases_with_the_deck_lines_that_differ(archived, tmp_path):
    arch = _copy(archived, tmp_path)
    res = slitflow_cli("status", str(arch))
    assert res.returncode == 0, res.stderr
    assert "0 of 2 done case(s) stale" in res.stdout, res.stdout

    other = tmp_path / "other.toml"
    text = (arch / "study.toml").read_text()
    assert "halt_ke = 0.001" in text
    other.write_text(text.replace("halt_ke = 0.001", "halt_ke = 0.002"))
    res = slitflow_cli("status", str(arch), "--study", str(other))
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert "2 of 2 done case(s) stale" in out, out
    # both decks of both cases set halt_ke
    assert out.count("-variable halt_ke") == 4 and out.count("+variable halt_ke") == 4, out
    assert "0.002" in out and "# [J]" not in out  # the normalized lines, without comments

    # a case file written before the decks were archived: only the hash is known to differ
    with h5py.File(arch / "cases" / "theta40_Sr4.h5", "r+") as h5:
        del h5["inputs"]
    res = slitflow_cli("status", str(arch), "--study", str(other))
    assert res.returncode == 0, res.stderr
    assert "in.slitflow: deck text not archived; only the hash differs" in res.stdout
    assert "in.resume: deck text not archived" in res.stdout
    assert res.stdout.count("-variable halt_ke") == 2
    res = slitflow_cli("report", "--no-pictures", str(arch), "--no-figures")
    assert res.returncode == 0 and "skipped" not in res.stdout, res.stdout + res.stderr


def test_refresh_paths_rewrites_a_machine_path_and_nothing_else(archived, tmp_path):
    arch = _copy(archived, tmp_path)
    path = arch / "cases" / f"{CASES[0]}.h5"
    with h5py.File(path, "r+") as h5:
        meta = json.loads(h5.attrs["meta"])
        meta["source"] = "/home/someone/runs/smoke"
        h5.attrs["meta"] = json.dumps(meta)
        before = {k: v for k, v in h5.attrs.items() if k != "meta"}
    res = slitflow_cli("archive", str(arch), "--refresh-paths")
    assert res.returncode == 0, res.stderr
    assert "1 case file(s) rewritten" in res.stdout
    with h5py.File(path, "r") as h5:
        assert json.loads(h5.attrs["meta"])["source"] == "smoke"
        after = {k: v for k, v in h5.attrs.items() if k != "meta"}
    assert after.keys() == before.keys()
    assert all(str(after[k]) == str(before[k]) for k in before)
    idx = json.loads((arch / "archive.json").read_text())
    assert idx["cases"][CASES[0]]["bytes"] == path.stat().st_size
    assert b"/home/someone" not in path.read_bytes()  # not even in the file's free space
    again = slitflow_cli("archive", str(arch), "--refresh-paths")
    assert "0 case file(s) rewritten" in again.stdout
    report = slitflow_cli("report", "--no-pictures", "--no-figures", str(arch))
    assert report.returncode == 0 and "skipped" not in report.stdout, report.stderr


def test_refresh_paths_cleans_a_file_migrated_in_place(archived, tmp_path):
    """A file whose meta was set portable by editing it in place still holds the old path in
    its bytes (HDF5 keeps the old attribute's space); the migration writes it anew."""
    arch = _copy(archived, tmp_path)
    path = arch / "cases" / f"{CASES[0]}.h5"
    for source in ("/home/someone/runs/smoke", "smoke"):
        with h5py.File(path, "r+") as h5:
            meta = json.loads(h5.attrs["meta"])
            meta["source"] = source
            h5.attrs["meta"] = json.dumps(meta)
    assert b"/home/someone" in path.read_bytes()
    res = slitflow_cli("archive", str(arch), "--refresh-paths")
    assert "1 case file(s) rewritten" in res.stdout, res.stdout + res.stderr
    assert b"/home/someone" not in path.read_bytes()


def test_refresh_paths_refuses_a_folder_that_is_not_an_archive(tmp_path):
    res = slitflow_cli("archive", str(tmp_path), "--refresh-paths")
    assert res.returncode == 2
    assert "not a slitflow archive" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
