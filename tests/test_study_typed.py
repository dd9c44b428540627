"""The typed study views: generated from the schema, round-trip to the same dict, and loud on
typos (an unknown field when made, a misspelt attribute when read)."""

from __future__ import annotations

import dataclasses

import pytest

from slitflow.study import Case, RunSection, Study, StudyError, expand, load_study
from slitflow.study.schema import FIELDS


@pytest.mark.parametrize("preset", ["paper", "demo", "smoke"])
def test_views_round_trip_every_preset_and_its_cases(preset):
    d = load_study(preset=preset)
    assert Study.from_dict(d).to_dict() == d
    for case in expand(d):
        c = Case.from_dict(case)
        assert c.to_dict() == case
        assert c.case.id == case["case"]["id"]


def test_every_schema_field_is_an_attribute_with_its_unit():
    s = Study.from_dict(load_study(preset="paper"))
    for f in FIELDS:
        section = getattr(s, f.section)
        assert hasattr(section, f.key), f.path
        meta = {x.name: x.metadata for x in dataclasses.fields(section)}[f.key]
        assert meta["unit"] == f.unit and meta["path"] == f.path


def test_values_are_those_of_the_dict_and_lists_become_tuples():
    d = load_study(preset="paper")
    s = Study.from_dict(d)
    assert s.run.delete_distance == d["run"]["delete_distance"] == 1.0
    assert s.sweep.slopes == tuple(d["sweep"]["slopes"])
    assert isinstance(s.run, RunSection)


def test_a_misspelt_field_fails_when_the_view_is_made():
    d = load_study(preset="smoke")
    d["run"]["delet_distance"] = 1.0
    with pytest.raises(StudyError, match=r"run\.delet_distance: unknown field"):
        Study.from_dict(d)
    del d["run"]["delet_distance"], d["run"]["halt_ke"]
    with pytest.raises(StudyError, match=r"run\.halt_ke: missing"):
        Study.from_dict(d)


def test_a_misspelt_attribute_fails_at_once_and_views_are_frozen():
    s = Study.from_dict(load_study(preset="smoke"))
    with pytest.raises(AttributeError):
        _ = s.run.delet_distance
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.run.end_time = 1.0  # type: ignore[misc]


def test_a_case_needs_its_whole_case_section():
    case = expand(load_study(preset="smoke"))[0]
    del case["case"]["seed"]
    with pytest.raises(StudyError, match=r"case\.seed: missing"):
        Case.from_dict(case)


def test_a_case_json_of_an_older_slitflow_takes_the_defaults_of_fields_added_since(tmp_path):
    import json

    from slitflow.folders import CaseFolder

    case = expand(load_study(preset="smoke"))[0]
    for section, key in [("run", "sort_atoms"), ("geometry", "bed"), ("barrier", "mesh")]:
        del case[section][key]
    assert "sort_atoms" not in case["run"]
    with pytest.raises(StudyError, match=r"geometry\.bed: missing"):
        Case.from_dict(case)   # the strict view of a freshly resolved study
    params = {k: v for k, v in case.items() if k != "case"}
    derived = {"timestep": 5e-5, "steps": {"end": 100, "chunk": 10}}

    def write():
        (tmp_path / "case.json").write_text(json.dumps(
            {"id": case["case"]["id"], "parameters": params, "case": case["case"],
             "derived": derived}))

    write()
    view = CaseFolder(tmp_path).parameters()
    defaults = {f.path: f.default for f in FIELDS}
    assert view.run.sort_atoms is defaults["run.sort_atoms"]
    assert view.geometry.bed == defaults["geometry.bed"] == "flat"
    assert view.barrier.mesh is None
    params["run"]["sort_atom"] = True   # a field no slitflow knows stays an error
    write()
    with pytest.raises(StudyError, match=r"run\.sort_atom: unknown field"):
        CaseFolder(tmp_path).parameters()
