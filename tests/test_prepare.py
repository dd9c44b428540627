"""What ``slitflow prepare`` writes, and that re-running it is idempotent."""

from __future__ import annotations

import hashlib
import json

import pytest

from slitflow.cli import main
from slitflow.physics import hooke_restitution, sphere_mass
from slitflow.study.schema import BY_PATH


def test_case_folders_and_study_json(smoke_study):
    study = json.loads((smoke_study / "study.json").read_text())
    ids = [c["id"] for c in study["cases"]]
    assert ids == ["theta40_closed", "theta40_Sr4"]
    for cid in ids:
        d = smoke_study / cid
        for name in ("in.slitflow", "in.resume", "case.json", "particles.data",
                     "meshes/barrier.stl", "meshes/gauge.stl"):
            assert (d / name).is_file(), name
        assert (d / "post").is_dir() and (d / "restart").is_dir()
    assert (smoke_study / "study.toml").is_file()
    assert not list(smoke_study.glob(".*"))  # no temporary leftovers


def test_case_json_holds_parameters_derived_values_versions_and_hashes(smoke_study):
    case_dir = smoke_study / "theta40_Sr4"
    m = json.loads((case_dir / "case.json").read_text())
    assert m["case"]["slit_over_r"] == pytest.approx(4.0)
    assert m["case"]["slit_width"] == pytest.approx(0.2)
    assert m["parameters"]["contact"]["kn"] == 1e6
    assert m["slitflow_version"] and "LIGGGHTS" in m["liggghts_version"]
    d = m["derived"]
    mass = sphere_mass(0.1, 2500.0)
    pp, pw = d["contact"]["particle_particle"], d["contact"]["particle_wall"]
    assert pp["m_eff"] == pytest.approx(mass / 2) and pw["m_eff"] == pytest.approx(mass)
    # the nominal damping gives back the input restitution in the closed form, the rendered
    # (corrected) one in the contact as integrated at the case's timestep
    for pair, kind in ((pp, "pp"), (pw, "pw")):
        rec = d["contact"][f"restitution_correction_{kind}"]
        assert hooke_restitution(1e6, pair["m_eff"], rec["gamma_n_nominal"]) == pytest.approx(0.2)
        assert rec["gamma_n"] == pytest.approx(pair["gamma_n"])
        assert rec["gamma_n"] < rec["gamma_n_nominal"]
        assert rec["restitution_discrete"] == pytest.approx(0.2, rel=2e-3)
        assert rec["timestep"] == pytest.approx(d["timestep"])
    tc = min(d["contact_times"].values())
    assert d["timestep"] == pytest.approx(tc / BY_PATH["run.timestep_factor"].default)
    assert "timestep_factor" in d["timestep_choice"]
    assert d["released_mass"] == pytest.approx(150 * mass)
    for name, digest in m["hashes"].items():
        assert hashlib.sha256((case_dir / name).read_bytes()).hexdigest() == digest
    # the rendered deck carries the derived numbers
    deck = (case_dir / "in.slitflow").read_text()
    assert f"{pp['gamma_n']!r} {pw['gamma_n']!r} {pw['gamma_n']!r} {pw['gamma_n']!r}" in deck
    assert "timestep      ${dt}" in deck and f"equal {d['timestep']!r}" in deck


def _snapshot(root):
    return {p.relative_to(root): p.stat().st_mtime_ns for p in root.rglob("*")}


def test_rerun_is_idempotent(smoke_copy, capsys):
    before = _snapshot(smoke_copy)
    assert main(["prepare", "--preset", "smoke", "--out", str(smoke_copy)]) == 0
    assert "unchanged" in capsys.readouterr().out
    after = _snapshot(smoke_copy)
    case_files = {k: v for k, v in before.items() if k.parts[0] != "study.json"
                  and k.parts[0] != "study.toml"}
    assert all(after[k] == v for k, v in case_files.items())


def test_changed_case_is_refused_without_force(smoke_copy, tmp_path, capsys):
    f = tmp_path / "changed.toml"
    f.write_text('preset = "smoke"\n[contact]\nrestitution = 0.5\n')
    marker = smoke_copy / "theta40_Sr4" / "post" / "result.txt"
    marker.write_text("a result")
    assert main(["prepare", str(f), "--out", str(smoke_copy)]) == 2
    err = capsys.readouterr().err
    assert "theta40_Sr4: inputs changed since the last prepare; use --force" in err
    assert marker.exists()
    assert main(["prepare", str(f), "--out", str(smoke_copy), "--force"]) == 0
    assert not marker.exists()
    m = json.loads((smoke_copy / "theta40_Sr4" / "case.json").read_text())
    assert m["parameters"]["contact"]["restitution"] == 0.5


def test_dry_run_writes_nothing(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["prepare", "--preset", "paper", "--out", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert "50 cases" in text and "theta35_Sr7" in text
    assert not out.exists()


def test_replicates_differ_only_by_packing(tmp_path):
    f = tmp_path / "rep.toml"
    f.write_text('preset = "smoke"\n[sweep]\nreplicates = 2\nclosed_reference = false\n')
    out = tmp_path / "o"
    assert main(["prepare", str(f), "--out", str(out)]) == 0
    a, b = out / "theta40_Sr4_rep1", out / "theta40_Sr4_rep2"
    assert (a / "particles.data").read_bytes() != (b / "particles.data").read_bytes()
    assert (a / "meshes/barrier.stl").read_bytes() == (b / "meshes/barrier.stl").read_bytes()
