"""``run.sort_atoms``: the spatial sort runs with the barrier mesh and gives the same books."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from tests.conftest import prepared_study, slitflow_cli

SORTED = """preset = "smoke"
[study]
name = "sorted"
[run]
sort_atoms = true
"""


@pytest.mark.liggghts
def test_sorted_smoke_case_runs_and_keeps_its_books(tmp_path, has_liggghts):
    study = prepared_study(tmp_path, "sorted", SORTED)
    deck = (study / "theta40_Sr4" / "in.slitflow").read_text()
    assert "atom_modify   map array sort 1000 0" in deck
    res = slitflow_cli("run", str(study), "--quiet")
    assert res.returncode == 0, res.stderr
    for case in ("theta40_Sr4", "theta40_closed"):
        st = json.loads((study / case / "status.json").read_text())
        assert st["state"] == "done", st
    res = slitflow_cli("report", "--no-pictures", str(study), "--no-figures", "--no-vtk", "--no-h5")
    assert res.returncode == 0, res.stderr
    metrics = pd.read_csv(study / "metrics.csv")
    assert len(metrics) == 2
    # passed + retained = released, to within one grain, with the atoms reordered
    assert (metrics["mass_balance_error"].abs() < metrics["released_mass"] / 150).all()
