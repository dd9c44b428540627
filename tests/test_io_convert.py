"""The ``slitflow convert`` subcommand on real dumps."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

from slitflow.cli.convert import output_stem
from tests import io_fixtures

data_case = io_fixtures.data_case  # the committed LIGGGHTS output (tests/data)


def convert(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "slitflow.cli", "convert", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_glob_to_h5_and_pvd(data_case, tmp_path):
    glob = str(data_case / "post/particles_*.dump")
    res = convert(glob, "--to", "h5", "--out", str(tmp_path), "--timestep", "5e-5")
    assert res.returncode == 0, res.stderr
    assert "8 frames from 8 files" in res.stdout
    with h5py.File(tmp_path / "particles.h5") as h5:
        assert h5["frames/step"][...].tolist() == io_fixtures.STEPS
        assert h5["frames/time"][2] == pytest.approx(0.1)
    res = convert(str(data_case / "post/downstream.dump"), "--to", "pvd",
                  "--out", str(tmp_path / "pv"))
    assert res.returncode == 0, res.stderr
    pvd = (tmp_path / "pv/downstream.pvd").read_text()
    assert pvd.count("<DataSet") == 8 and 'timestep="7000.0"' in pvd  # no DT: time = step
    assert len(list((tmp_path / "pv/downstream").glob("*.vtp"))) == 8


def test_errors_are_one_line_exit_2_and_leave_nothing(data_case, tmp_path):
    res = convert(str(tmp_path / "nothing_*.dump"), "--to", "h5", "--out", str(tmp_path))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert res.stderr.startswith("error: no file matches")
    bad = tmp_path / "in" / "broken.dump"
    bad.parent.mkdir()
    lines = (data_case / "post/downstream.dump").read_text().splitlines(keepends=True)
    bad.write_text("".join(lines[: len(lines) // 2]) + "1.5 0.3 garbage\n")
    for fmt in ("h5", "pvd"):
        out = tmp_path / f"out_{fmt}"
        res = convert(str(bad), "--to", fmt, "--out", str(out), "--strict")
        assert res.returncode == 2, res.stdout
        assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
        assert f"{bad}:" in res.stderr
        assert not out.exists(), f"half-written output left in {out}"
        # without --strict the broken frame is skipped, named, and the whole ones are kept
        res = convert(str(bad), "--to", fmt, "--out", str(out))
        assert res.returncode == 0, res.stderr
        assert res.stderr.startswith(f"slitflow convert: skipped: {bad}:")
        assert res.stderr.count("\n") == 1 and "skipped)" in res.stdout
    empty = tmp_path / "in" / "empty.dump"
    empty.write_bytes(b"")
    res = convert(str(empty), "--to", "h5", "--out", str(tmp_path / "out_empty"))
    assert res.returncode == 2 and "no readable frame" in res.stderr
    assert not (tmp_path / "out_empty").exists()
    res = convert(str(bad), "--to", "xyz")
    assert res.returncode == 2 and "invalid choice" in res.stderr


def test_output_stem():
    assert output_stem(Path("post/particles_2000.dump")) == "particles"
    assert output_stem(Path("dump.liggghts")) == "dump"
    assert output_stem(Path("run3.dump")) == "run"
    assert output_stem(Path("123.dump")) == "123"


def test_boundingbox_files_are_skipped(data_case, tmp_path):
    for s in (1000, 2000):
        shutil.copy(data_case / f"post/particles_{s}.dump", tmp_path)
    (tmp_path / "particles_boundingBox_1000.dump").write_text("# vtk DataFile Version 2.0\n")
    res = convert(str(tmp_path / "particles_*"), "--to", "h5")
    assert res.returncode == 0, res.stderr
    assert "2 frames from 2 files" in res.stdout


def test_compression_is_asked_for_and_changes_no_number(data_case, tmp_path):
    import numpy as np

    glob = str(data_case / "post/particles_*.dump")
    for comp in ("none", "lzf", "gzip"):
        res = convert(glob, "--to", "h5", "--out", str(tmp_path / comp), "--compression", comp)
        assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "none/particles.h5") as plain, \
            h5py.File(tmp_path / "lzf/particles.h5") as lzf, \
            h5py.File(tmp_path / "gzip/particles.h5") as gz:
        for name in plain["particles"]:
            assert plain["particles"][name].compression is None
            assert lzf["particles"][name].compression == "lzf"
            assert gz["particles"][name].compression == "gzip"
            np.testing.assert_array_equal(plain["particles"][name][...],
                                          lzf["particles"][name][...])
            np.testing.assert_array_equal(plain["particles"][name][...],
                                          gz["particles"][name][...])
    res = convert(glob, "--to", "pvd", "--out", str(tmp_path / "pv"), "--compression", "lzf")
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "--compression lzf" in res.stderr and "--to h5" in res.stderr
    assert not (tmp_path / "pv").exists()
