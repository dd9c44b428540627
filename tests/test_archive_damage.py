"""An archive is somebody else's input: a damaged or hostile archive.json, study.json or case
file gives ``report``, ``status`` and ``run --archive --dry-run`` a one-line error (exit 2) or
an invalid/missing row for the case, never a traceback, and no file outside the archive is
read or written.

The archive is a real smoke run (LIGGGHTS) archived once per module; each damage is applied to
a copy. Beside the copy lies ``outside/``: a genuine case file and index that a path escaping
the archive would reach. Python's audit hook records every file the command opens, and the
genuine case file outside is the one a followed symlink or ``..`` would read (the case would
then show as done); HDF5 opens files in C, so that second check covers it.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import sys
from pathlib import Path

import h5py
import pandas as pd
import pytest

from slitflow.cli import main as slitflow_main
from tests.conftest import prepared_study, slitflow_cli

pytestmark = [pytest.mark.liggghts]

CASE = "theta40_Sr4"
_OPENED: list[str] = []
_RECORD = [False]


def _audit(event: str, args) -> None:
    if _RECORD[0] and event == "open" and args and isinstance(args[0], str | bytes | Path):
        _OPENED.append(str(args[0] if not isinstance(args[0], bytes) else args[0].decode()))


sys.addaudithook(_audit)


@pytest.fixture(scope="module")
def made(has_liggghts, tmp_path_factory) -> tuple[Path, Path]:
    """(archive, a fresh run folder of the same study); read-only."""
    base = tmp_path_factory.mktemp("arch_damage")
    study = prepared_study(base, "smoke")
    res = slitflow_cli("run", str(study), "--jobs", "2", "--quiet", timeout=300)
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("archive", str(study), "--out", str(base / "arch"), "-q")
    assert res.returncode == 0, res.stderr
    plan = prepared_study(base / "plan", "smoke")
    assert _cli("run", str(plan), "--archive", str(base / "arch"), "--dry-run")[0] == 0
    return base / "arch", plan


def _cli(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = slitflow_main(list(args))
        except SystemExit as exc:
            rc = int(exc.code or 0)
    return rc, out.getvalue(), err.getvalue()


def _index(arch: Path) -> dict:
    return json.loads((arch / "archive.json").read_text())


def _put_index(arch: Path, idx) -> None:
    (arch / "archive.json").write_text(json.dumps(idx))


def _edit_entry(arch: Path, **kw) -> None:
    idx = _index(arch)
    idx["cases"][CASE].update(kw)
    _put_index(arch, idx)


def _rename_case(arch: Path, new_id: str, study_too: bool = True) -> None:
    idx = _index(arch)
    idx["cases"][new_id] = idx["cases"].pop(CASE)
    _put_index(arch, idx)
    if study_too:
        st = json.loads((arch / "study.json").read_text())
        for c in st["cases"]:
            if c["id"] == CASE:
                c["id"] = new_id
        (arch / "study.json").write_text(json.dumps(st))


def _set_attr(arch: Path, **attrs) -> None:
    with h5py.File(arch / "cases" / f"{CASE}.h5", "r+") as h5:
        for k, v in attrs.items():
            h5.attrs[k] = v


def _symlink_case(arch: Path, outside: Path) -> None:
    target = arch / "cases" / f"{CASE}.h5"
    target.unlink()
    target.symlink_to(outside / f"{CASE}.h5")


def _symlink_cases(arch: Path, outside: Path) -> None:
    shutil.copytree(arch / "cases", outside / "cases")
    shutil.rmtree(arch / "cases")
    (arch / "cases").symlink_to(outside / "cases")


def _bytes(name: str, how: str):
    def damage(arch: Path, outside: Path) -> None:
        p = arch / name
        data = p.read_bytes()
        p.write_bytes({"truncate": data[: len(data) // 2], "empty": b"",
                       "garbage": b"\x89HDF\r\n\x1a\n" + bytes(range(256)) * 40}[how])
    return damage


DAMAGES = {
    "index_truncated": _bytes("archive.json", "truncate"),
    "index_empty": _bytes("archive.json", "empty"),
    "index_not_object": lambda a, o: _put_index(a, ["cases"]),
    "index_cases_list": lambda a, o: _put_index(a, dict(_index(a), cases=[CASE])),
    "index_entry_text": lambda a, o: _put_index(
        a, dict(_index(a), cases=dict(_index(a)["cases"], **{CASE: "done"}))),
    "index_state_number": lambda a, o: _edit_entry(a, state=7),
    "index_table_config_list": lambda a, o: _put_index(a, dict(_index(a), table_config=[1])),
    "index_huge_reason": lambda a, o: _edit_entry(a, reason="x" * 3_000_000),
    "id_dotdot": lambda a, o: _rename_case(a, f"../../outside/{CASE}"),
    "id_dotdot_study_only": lambda a, o: _study_id(a, f"../../outside/{CASE}"),
    "id_absolute": lambda a, o: _rename_case(a, str(o / CASE)),
    "id_newline": lambda a, o: _rename_case(a, f"{CASE}\nerror: forged line"),
    "id_huge": lambda a, o: _rename_case(a, "t" * 100_000),
    "file_absolute": lambda a, o: _edit_entry(a, file=str(o / f"{CASE}.h5")),
    "file_dotdot": lambda a, o: _edit_entry(a, file=f"../outside/{CASE}.h5"),
    "file_number": lambda a, o: _edit_entry(a, file=12),
    "symlink_case": _symlink_case,
    "symlink_cases_dir": _symlink_cases,
    "symlink_index": lambda a, o: ((a / "archive.json").unlink(),
                                   (a / "archive.json").symlink_to(o / "archive.json")),
    "case_missing": lambda a, o: (a / "cases" / f"{CASE}.h5").unlink(),
    "case_truncated": _bytes(f"cases/{CASE}.h5", "truncate"),
    "case_empty": _bytes(f"cases/{CASE}.h5", "empty"),
    "case_garbage": _bytes(f"cases/{CASE}.h5", "garbage"),
    "attr_huge_case_json": lambda a, o: _set_attr(
        a, case_json=json.dumps({"pad": "x" * 2_000_000})),
    "attr_case_json_list": lambda a, o: _set_attr(a, case_json="[1, 2]"),
    "attr_case_json_garbage": lambda a, o: _set_attr(a, case_json="{not json"),
    "attr_flags_object": lambda a, o: _set_attr(a, flags='{"a": 1}'),
    "attr_flags_numbers": lambda a, o: _set_attr(a, flags="[1, 2]"),
    "attr_status_number": lambda a, o: _set_attr(a, status_json=7),
    "attr_table_config_text": lambda a, o: _set_attr(a, table_config='"x"'),
    "attr_meta_array": lambda a, o: _set_attr(a, meta=[1.0, 2.0]),
    "attr_fingerprint_garbage": lambda a, o: _set_attr(a, fingerprint="{{"),
    "attr_huge_reason": lambda a, o: _set_attr(a, reason="r" * 100_000),
    "attr_version_text": lambda a, o: _set_attr(a, version="one"),
    "attr_series_columns": lambda a, o: _set_group_attr(a, "series", columns="{not json"),
    "attr_final_missing_step": lambda a, o: _del_group_attr(a, "final", "step"),
    "bomb_series_column": lambda a, o: _bomb(a, "series", "time"),
    "bomb_final_column": lambda a, o: _bomb(a, "final", "x"),
}


def _study_id(arch: Path, new_id: str) -> None:
    st = json.loads((arch / "study.json").read_text())
    for c in st["cases"]:
        if c["id"] == CASE:
            c["id"] = new_id
    (arch / "study.json").write_text(json.dumps(st))


def _set_group_attr(arch: Path, group: str, **attrs) -> None:
    with h5py.File(arch / "cases" / f"{CASE}.h5", "r+") as h5:
        for k, v in attrs.items():
            h5[group].attrs[k] = v


def _del_group_attr(arch: Path, group: str, name: str) -> None:
    with h5py.File(arch / "cases" / f"{CASE}.h5", "r+") as h5:
        del h5[group].attrs[name]


def _bomb(arch: Path, group: str, column: str) -> None:
    """A column that claims 2^31 float64 values (16 GiB) in a few kB: chunks never written
    read as the fill value, so decoding it would allocate the whole shape."""
    with h5py.File(arch / "cases" / f"{CASE}.h5", "r+") as h5:
        del h5[group][column]
        h5[group].create_dataset(column, shape=(2**31,), dtype="f8", chunks=(2**20,),
                                 compression="gzip")


def _files(root: Path, skip: Path | None = None) -> dict[str, int]:
    """Every file below ``root`` (not ``skip``) and its mtime; the run lock, which each
    ``slitflow run`` takes, is not output."""
    return {p.as_posix(): p.stat().st_mtime_ns for p in root.rglob("*")
            if p.is_file() and not p.is_symlink() and p.name != ".slitflow-run.lock"
            and (skip is None or not p.is_relative_to(skip))}


@pytest.mark.parametrize("damage", sorted(DAMAGES))
def test_damaged_archive(made, tmp_path, damage):
    good, plan = made
    arch = shutil.copytree(good, tmp_path / "arch", symlinks=True)
    outside = tmp_path / "outside"
    outside.mkdir()
    shutil.copyfile(good / "cases" / f"{CASE}.h5", outside / f"{CASE}.h5")
    shutil.copyfile(good / "archive.json", outside / "archive.json")
    DAMAGES[damage](arch, outside)
    before, before_plan = _files(tmp_path, arch), _files(plan)
    commands = {
        "report": ("report", "--no-pictures", str(arch), "--no-figures"),
        "status": ("status", str(arch)),
        "run": ("run", str(plan), "--archive", str(arch), "--dry-run"),
    }
    for name, args in commands.items():
        _OPENED.clear()
        _RECORD[0] = True
        try:
            rc, out, err = _cli(*args)
        finally:
            _RECORD[0] = False
        where = f"{damage}: {name}"
        assert rc in (0, 2), f"{where}: exit {rc}\n{out}{err}"
        assert "Traceback" not in out + err, where
        if rc == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: "), f"{where}: {err!r}"
            assert len(lines[0]) < 600, f"{where}: a {len(lines[0])}-character error line"
        else:
            assert "forged line" not in out + err, where
            for line in (out + err).splitlines():
                assert len(line) < 2000, f"{where}: a {len(line)}-character line"
        reached = [p for p in _OPENED if Path(p).resolve().is_relative_to(outside.resolve())]
        assert not reached, f"{where}: read outside the archive: {reached}"
        if name == "report" and rc == 0:
            df = pd.read_csv(arch / "metrics.csv").set_index("case")
            if damage != "symlink_cases_dir":
                assert df.loc["theta40_closed", "state"] == "done", where
            if damage.startswith("bomb"):   # the column was refused, not decoded
                assert "declares" in str(df.loc[CASE, "flags"]), where
            if damage.startswith(("symlink", "id_", "file_", "case_")):
                assert CASE not in df.index or df.loc[CASE, "state"] != "done", \
                    f"{where}: the case file outside the archive was read"
        if name == "run" and rc == 0 and damage.startswith(("symlink_case", "id_", "case_")) \
                and damage != "id_dotdot_study_only":  # the run reads the index, not study.json
            assert f"would run {CASE}" in out, f"{where}: the case outside was taken\n{out}"
    assert _files(tmp_path, arch) == before, f"{damage}: a file outside the archive changed"
    assert _files(plan) == before_plan, f"{damage}: the run folder changed"


def test_undamaged_archive_passes_the_same_checks(made, tmp_path):
    """The checks above can fail: the good archive reports the case done and skips it."""
    good, plan = made
    arch = shutil.copytree(good, tmp_path / "arch")
    rc, out, _ = _cli("report", "--no-pictures", str(arch), "--no-figures")
    assert rc == 0
    assert pd.read_csv(arch / "metrics.csv").set_index("case").loc[CASE, "state"] == "done"
    rc, out, _ = _cli("run", str(plan), "--archive", str(arch), "--dry-run")
    assert rc == 0 and f"would run {CASE}" not in out and "2 archived" in out
