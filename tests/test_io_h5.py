"""Case HDF5 file: layout, incremental re-parse, corrupt sources, atomic replacement."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from slitflow.io import read_frames
from slitflow.io.h5 import iter_h5_frames, read_h5_table, write_case_h5, write_dump_h5
from slitflow.io.series import read_passed, read_series
from tests import io_fixtures

data_case = io_fixtures.data_case  # the committed LIGGGHTS output (tests/data)
STEPS = io_fixtures.STEPS


@pytest.fixture
def case(data_case, tmp_path) -> Path:
    dst = tmp_path / "case"
    shutil.copytree(data_case, dst)
    return dst


def test_layout_matches_the_dumps(case):
    res = write_case_h5(case)
    assert res.path == case / "case.h5" and not res.flagged and res.n_frames == len(STEPS)
    frames = read_frames(str(case / "post/particles_*.dump"))
    with h5py.File(res.path) as h5:
        f = h5["frames"]
        assert f["step"][...].tolist() == STEPS
        np.testing.assert_allclose(f["time"][...], np.array(STEPS) * io_fixtures.TIMESTEP)
        counts = f["count"][...]
        assert counts.tolist() == [fr.natoms for fr in frames]
        assert f["offset"][...].tolist() == np.r_[0, np.cumsum(counts)[:-1]].tolist()
        p = h5["particles"]
        assert p["position"].shape == (counts.sum(), 3) and p["id"].dtype == np.int64
        for k in (0, 3, 6):
            o, c = f["offset"][k], counts[k]
            np.testing.assert_array_equal(p["position"][o:o + c], frames[k].stack("x", "y", "z"))
            np.testing.assert_array_equal(p["omega"][o:o + c, 2], frames[k]["omegaz"])
            np.testing.assert_array_equal(p["id"][o:o + c], frames[k]["id"])
        assert p["position"].chunks is not None and p["position"].compression == "lzf"
        a = h5.attrs
        assert a["format"] == "slitflow-case" and a["time_source"] == "case.json"
        assert a["parameters.theta_deg"] == 30.0 and a["parameters.slit.count"] == 1
        assert json.loads(a["tags"]) == ["fixture", "io"]
        assert json.loads(a["case_json"])["case_id"] == "io_fixture" and not a["flagged"]
    ser = read_h5_table(res.path, "series")
    ref = read_series(case / "post/series.txt")
    assert list(ser.columns) == "step time fx fy fz mx my mz passed_mass passed_count ke natoms".split()
    np.testing.assert_array_equal(ser.to_numpy(), ref.to_numpy())
    assert ser["step"].iloc[-1] == 7000 and (ser["fx"].abs() > 0).any()
    passed = read_h5_table(res.path, "passed")
    assert len(passed) == len(read_passed(case / "post/passed_particles.txt")) > 10
    assert (passed["x"] == 1.5).all()  # the gauge plane
    # round trip through the public frame iterator
    back = list(iter_h5_frames(res.path))
    assert [b.timestep for b in back] == STEPS and back[5].names == frames[5].names
    np.testing.assert_array_equal(back[5]["vx"], frames[5]["vx"])
    assert back[5].time == pytest.approx(5000 * io_fixtures.TIMESTEP)


def test_incremental_reparses_only_what_changed(case):
    first = write_case_h5(case)
    assert len(first.parsed_files) == len(STEPS)
    st = os.stat(first.path)
    again = write_case_h5(case)
    assert again.up_to_date and again.parsed_files == []
    assert os.stat(first.path).st_mtime_ns == st.st_mtime_ns, "untouched when up to date"

    # truncate one frame file (as a killed run would) and add a new one
    victim = case / "post/particles_3000.dump"
    lines = victim.read_text().splitlines(keepends=True)
    victim.write_text("".join(lines[:9 + 50]) + lines[9 + 50][:10])
    new = (case / "post/particles_7000.dump").read_text().replace("\n7000\n", "\n8000\n", 1)
    (case / "post/particles_8000.dump").write_text(new)
    res = write_case_h5(case)
    assert sorted(res.parsed_files) == ["post/particles_3000.dump", "post/particles_8000.dump"]
    assert len(res.reused_files) == len(STEPS) - 1
    assert res.flagged and res.errors[0]["path"].endswith("particles_3000.dump")
    assert res.errors[0]["line"] == 9 + 50 + 1
    with h5py.File(res.path) as h5:
        assert h5.attrs["flagged"] and json.loads(h5.attrs["errors"])[0]["line"] == 60
        assert h5["frames/step"][...].tolist() == [s for s in STEPS if s != 3000] + [8000]
    frames = {f.timestep: f for f in iter_h5_frames(res.path)}
    (ref,) = read_frames(case / "post/particles_5000.dump")
    np.testing.assert_array_equal(frames[5000]["x"], ref["x"])  # copied, not re-parsed
    # the error is remembered while the broken file stays as it is
    again = write_case_h5(case)
    assert again.up_to_date and again.flagged
    assert not list(case.glob(".case.h5.tmp-*"))


def test_raise_leaves_previous_file_untouched(case):
    good = write_case_h5(case)
    before = good.path.read_bytes()
    bad = case / "post/particles_3000.dump"
    lines = bad.read_text().splitlines(keepends=True)
    lines[50] = "garbage line\n"
    bad.write_text("".join(lines))
    with pytest.raises(ValueError, match="particles_3000.dump:51"):
        write_case_h5(case, on_error="raise")
    assert good.path.read_bytes() == before
    assert not list(case.glob(".case.h5.tmp-*"))


def test_corrupt_series_flags_the_case(case):
    s = case / "post/series.txt"
    lines = s.read_text().splitlines(keepends=True)
    lines[40] = "4000 0.2 12 nonsense\n"
    s.write_text("".join(lines))
    res = write_case_h5(case)
    assert res.flagged and res.n_frames == len(STEPS)
    (err,) = res.errors
    assert err["path"].endswith("series.txt") and err["line"] == 41
    ser = read_h5_table(res.path, "series")
    assert len(ser) == len(lines) - 2 and 4000 not in ser["step"].tolist()


def test_empty_case_and_timestep_from_series(tmp_path, data_case):
    (tmp_path / "post").mkdir()
    res = write_case_h5(tmp_path)
    assert res.n_frames == 0 and not res.flagged
    with h5py.File(res.path) as h5:
        assert h5["frames/step"].shape == (0,) and np.isnan(h5.attrs["timestep"])
    # no case.json: the timestep comes from the series' time/step
    shutil.copy(data_case / "post/series.txt", tmp_path / "post")
    shutil.copy(data_case / "post/particles_4000.dump", tmp_path / "post")
    res = write_case_h5(tmp_path)
    with h5py.File(res.path) as h5:
        assert h5.attrs["time_source"] == "series"
        assert h5.attrs["timestep"] == pytest.approx(io_fixtures.TIMESTEP)
        assert h5["frames/time"][0] == pytest.approx(0.2)


def test_write_dump_h5_any_columns(data_case, tmp_path):
    out = tmp_path / "down.h5"
    res = write_dump_h5(data_case / "post/downstream.dump", out, timestep=1e-3)
    assert res.n_frames == len(STEPS)
    with h5py.File(out) as h5:
        assert set(h5["particles"]) == {"position", "velocity", "id", "radius", "type", "mass"}
        assert h5["particles"].attrs["columns"] == "x y z id radius vx vy vz type mass"
        assert h5["frames/time"][1] == pytest.approx(1.0)
