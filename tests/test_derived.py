"""The typed ``derived`` record reads every field ``prepare`` writes into ``case.json``, and the
values it gives are the file's; a case.json an older slitflow (or a hand) wrote reads with the
readers' defaults, and what the runner needs is still checked with a one-line error."""

from __future__ import annotations

import dataclasses
import json

import pytest

from slitflow.folders import CaseFolder, Derived, FolderError
from slitflow.folders.derived import (
    KEYS,
    BarrierRecord,
    BedRecord,
    GradingRecord,
    SizeClass,
    StepCounts,
)
from slitflow.prepare.case import build_case
from slitflow.study import expand
from slitflow.study.load import resolve

#: Study files whose cases between them write every optional part of ``derived``.
STUDIES = {
    "lattice": 'preset = "smoke"\n',
    "rough_bed_openings": ('preset = "smoke"\n[geometry]\nbed = "rough"\n[barrier]\n'
                           'openings = [{ y = [0.3, 0.6], z = [0.0, 0.5] }]\n'),
    "graded_settled": ('preset = "smoke"\n[particles]\npacking = "settled"\n'
                       'distribution = "lognormal"\nd50 = 0.1\nspread = 0.3\nd_min = 0.07\n'
                       'd_max = 0.14\nsize_classes = 3\n[sweep]\nslit_over_r = [4.0]\n'),
}


def _names(cls) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


@pytest.fixture(scope="module")
def manifests() -> dict[str, dict]:
    out = {}
    for name, text in STUDIES.items():
        case = next(c for c in expand(resolve(text)) if not c["case"]["closed"])
        out[name] = build_case(case).manifest
    return out


def test_the_record_has_a_field_for_every_key_prepare_writes(manifests):
    seen: set[str] = set()
    for name, m in manifests.items():
        d = m["derived"]
        seen |= set(d)
        assert set(d) <= KEYS, (name, set(d) - KEYS)
        assert set(d["steps"]) <= _names(StepCounts), name
        assert set(d["barrier"]) <= _names(BarrierRecord), name
        if "bed" in d:
            assert set(d["bed"]) <= _names(BedRecord)
        if "grading" in d:
            assert set(d["grading"]) <= _names(GradingRecord)
            for c in d["grading"]["classes"]:
                assert set(c) <= _names(SizeClass)
    assert {"bed", "grading", "settle"} <= seen  # the studies cover the optional parts


def test_the_record_gives_the_file_values(manifests):
    for m in manifests.values():
        raw, rec = m["derived"], Derived.of(json.loads(json.dumps(m)))
        assert rec.timestep == raw["timestep"] and rec.gauge_x == raw["gauge_x"]
        assert rec.steps.end == raw["steps"]["end"] and rec.steps.chunk == raw["steps"]["chunk"]
        assert rec.barrier.x == raw["barrier"]["x"]
        assert [list(s) for s in rec.barrier.slits] == [list(s) for s in raw["barrier"]["slits"]]
        assert rec.released_mass == raw["released_mass"]
        assert rec.contact_radius == raw["contact"]["radius"]
        assert rec.missing(("timestep", "gauge_x", "barrier", "released_mass")) == []
    graded = Derived.of(manifests["graded_settled"])
    raw = manifests["graded_settled"]["derived"]["grading"]
    assert graded.grading.curve_d50 == raw["curve"]["d50"]
    assert [c.mass for c in graded.size_classes] == [c["mass"] for c in raw["classes"]]
    assert graded.settle["gate_x"] == manifests["graded_settled"]["derived"]["settle"]["gate_x"]
    bed = Derived.of(manifests["rough_bed_openings"])
    assert bed.bed_lift == manifests["rough_bed_openings"]["derived"]["bed"]["lift"] > 0
    assert bed.barrier.openings == ((0.3, 0.6, 0.0, 0.5),)
    with pytest.raises(dataclasses.FrozenInstanceError):
        bed.timestep = 1.0  # type: ignore[misc]


def test_an_old_or_bare_case_json_reads_with_the_defaults():
    rec = Derived.of({"derived": {"timestep": 5e-5, "barrier": {"reference_point": [1, 1, 0]}}})
    assert rec.barrier.thickness == 0.0 and rec.barrier.slit_count == 1
    assert rec.barrier.openings == () and rec.barrier.mesh is None
    assert rec.bed is None and rec.bed_lift == 0.0 and rec.grading is None
    assert rec.size_classes == () and rec.gravity_vector is None and rec.steps.halt == 0
    assert rec.missing(("timestep", "barrier", "gauge_x")) == ["gauge_x"]
    assert Derived.of({}).missing(("timestep",)) == ["timestep"]
    assert Derived.of({"derived": None}) == Derived()


def test_the_runner_fields_are_checked_with_one_line(tmp_path):
    case = tmp_path / "c"
    case.mkdir()
    (case / "case.json").write_text(json.dumps({"id": "c", "derived": {
        "timestep": 1e-4, "steps": {"end": "many", "chunk": 10}}}))
    with pytest.raises(FolderError, match=r"derived.steps: field 'end' is a str, expected int"):
        CaseFolder(case).derived()
    (case / "case.json").write_text(json.dumps({"id": "c", "derived": {
        "timestep": 1e-4, "steps": {"end": 100, "chunk": 10}}}))
    assert CaseFolder(case).derived().steps == StepCounts(end=100, chunk=10)
