"""Malformed study files: one clear line per problem, exit code 2, nothing on disk."""

from __future__ import annotations

import pytest

from slitflow.cli import main
from tests.conftest import slitflow_cli

# (study file text, text the error must contain: the field and what is allowed)
BAD = {
    "toml_syntax": ("[sweep\nslopes = [1", "not valid TOML"),
    "unknown_section": ("[geometri]\nlength = 3.0\n", "[geometri]: unknown section"),
    "unknown_field": ("[contact]\nrestituton = 0.3\n", "contact.restituton: unknown field"),
    "string_for_number": ('[particles]\ndiameter = "0.1"\n', "particles.diameter"),
    "restitution_zero": ("[contact]\nrestitution = 0.0\n", "contact.restitution = 0.0: must be in (0, 1]"),
    "restitution_above_one": ("[contact]\nrestitution_wall = 1.2\n", "contact.restitution_wall = 1.2: must be in (0, 1]"),
    "negative_friction": ("[contact]\nfriction = -0.1\n", "contact.friction = -0.1: must be in [0, 10]"),
    "negative_rolling": ("[contact]\nrolling_friction_wall = -1.0\n", "contact.rolling_friction_wall"),
    "unknown_model": ('[contact]\nmodel = "hertzian"\n', "contact.model = 'hertzian': must be one of 'hooke', 'hertz'"),
    "unknown_rolling": ('[contact]\nrolling = "sds"\n', "contact.rolling = 'sds': must be one of"),
    "slope_90": ("[sweep]\nslopes = [30.0, 90.0]\n", "sweep.slopes = [30.0, 90.0]: item 90.0 must be in [0, 90)"),
    "empty_slopes": ("[sweep]\nslopes = []\n", "sweep.slopes = []: must be a non-empty list"),
    "repeated_slope": ("[sweep]\nslopes = [30.0, 30.0]\n", "must not repeat a value"),
    "negative_slit": ("[sweep]\nslit_over_r = [-2.0]\n", "sweep.slit_over_r = [-2.0]: item -2.0 must be in (0, inf)"),
    "both_slit_units": ("[sweep]\nslit_over_r = [2.0]\nslit_width = [0.1]\n", "give one of them, not both"),
    "slit_wider_than_channel": ("[sweep]\nslit_width = [2.5]\n", "must be narrower than the channel width 2.1 m"),
    "slits_overlap": ("[barrier]\nslit_count = 2\nslit_spacing = 0.1\n[sweep]\nslit_width = [0.3]\n", "barrier.slit_spacing = 0.1: slits of width 0.3 m overlap"),
    "block_outside_domain": ("[geometry]\nblock_front = 3.0\n", "geometry.block_front = 3.0: the block's rear face"),
    "block_downstream_of_barrier": ("[geometry]\nblock_front = 9.0\n", "must lie upstream of the barrier"),
    "block_wider_than_channel": ("[geometry]\nblock_width = 2.5\n", "geometry.block_width = 2.5: must be <= channel width 2.1 m"),
    "too_many_particles": ("[particles]\ncount = 9000\n", "particles.count = 9000: does not fit the block at a physical packing fraction"),
    "zero_particles": ("[particles]\ncount = 0\n", "particles.count = 0: must be in [1, 1e+07]"),
    "float_count": ("[particles]\ncount = 7640.5\n", "particles.count = 7640.5: must be an integer"),
    "bool_for_number": ("[geometry]\nlength = true\n", "geometry.length = true: must be a number (m)"),
    "timestep_unstable": ("[run]\ntimestep = 0.001\n", "run.timestep = 0.001: must be below the stable limit"),
    "negative_end_time": ("[run]\nend_time = -5.0\n", "run.end_time = -5.0: must be in (0, inf)"),
    "dump_longer_than_run": ("[run]\nend_time = 1.0\n[output]\ndump_interval = 2.0\n", "output.dump_interval = 2.0: must be <= run.end_time"),
    "bad_study_name": ('[study]\nname = "x; shell rm -rf /"\n', "study.name = 'x; shell rm -rf /': must be 1-64 letters"),
    "unknown_preset": ('preset = "huge"\n', "preset = 'huge': must be one of"),
    "gauge_outside": ("[geometry]\ngauge_offset = 12.5\n", "geometry.gauge_offset = 12.5: the gauge plane"),
    "lid_not_bool": ('[geometry]\nlid = "yes"\n', "geometry.lid = 'yes': must be true or false"),
    "poisson_half": ("[contact]\npoisson_ratio = 0.5\n", "contact.poisson_ratio = 0.5: must be in [0, 0.5)"),
    "section_not_table": ("sweep = 3\n", "sweep: must be a table"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_study_file(name, tmp_path, capsys):
    text, expected = BAD[name]
    study = tmp_path / "bad.toml"
    study.write_text(text)
    out = tmp_path / "out"
    code = main(["prepare", str(study), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert expected in err, err
    lines = err.strip().splitlines()
    assert all(line.startswith(f"error: {study}: ") for line in lines), err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_several_problems_are_all_reported(tmp_path, capsys):
    study = tmp_path / "bad.toml"
    study.write_text("[contact]\nrestitution = 2.0\nfriction = -1.0\n[particles]\ndiameter = 0\n")
    assert main(["prepare", str(study), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 3
    assert {e.split(": ")[2].split(" =")[0] for e in err} == {
        "contact.restitution", "contact.friction", "particles.diameter"}


def test_missing_file_is_a_one_line_error(tmp_path):
    res = slitflow_cli("prepare", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o"))
    assert res.returncode == 2
    assert "cannot read the study file" in res.stderr
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_bad_file_via_subprocess_has_no_traceback(tmp_path):
    study = tmp_path / "bad.toml"
    study.write_text("[contact]\nrestitution = 0.0\n")
    res = slitflow_cli("prepare", str(study), "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.count("\n") == 1
