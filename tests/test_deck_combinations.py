"""The study options that add deck text, all at once: an inflow release with a free-field
companion, the barrier load, the contact output and the automatic MPI grid. Each option's own
tests run it alone; here LIGGGHTS must accept their decks together (one wall/gran/local
compute per wall fix, no mesh-wall compute without a barrier), and what they write must be
read back by the metrics and the fields of a case that starts empty."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from tests.conftest import prepared_study, slitflow_cli

COMBO = """preset = "smoke"
[study]
name = "combo"
[geometry]
length = 4.0
barrier_x = 2.6
[release]
mode = "inflow"
depth = 0.2
inlet_x = 0.8
velocity = 3.0
discharge = 200.0
[sweep]
slit_over_r = [4.0]
free_field = true
[run]
end_time = 1.3
processor_grid = "auto"
[output]
barrier_pressure = true
contacts = true
"""


@pytest.fixture(scope="module")
def combo(has_liggghts, tmp_path_factory):
    study = prepared_study(tmp_path_factory.mktemp("combo"), "combo", COMBO)
    res = slitflow_cli("run", str(study), "--jobs", "2", timeout=600)
    assert res.returncode == 0, res.stderr
    return study


def test_the_decks_of_every_option_together_run_and_deliver_the_inflow(combo):
    ids = sorted(json.loads((combo / "study.json").read_text())["cases"], key=lambda c: c["id"])
    assert [c["id"] for c in ids] == ["theta40_Sr4", "theta40_closed", "theta40_free"]
    deck = (combo / "theta40_Sr4" / "in.slitflow").read_text()
    assert deck.count("wall/gran/local") == 1  # the barrier load reuses the contacts' compute
    free = (combo / "theta40_free" / "in.slitflow").read_text()
    assert "wall/gran/local" not in free and "pair/gran/local" in free
    res = slitflow_cli("report", str(combo), "--no-pictures", timeout=600)
    assert res.returncode == 0, res.stderr
    m = pd.read_csv(combo / "metrics.csv").set_index("case")
    assert (m["state"] == "done").all()
    assert "mass balance" not in " ".join(m["flags"].fillna(""))  # all the mass was inserted
    assert m.loc["theta40_Sr4", "companion"] == "theta40_free"
    assert np.isfinite(m.loc["theta40_Sr4", "alpha_ff"]) and m.loc["theta40_Sr4", "alpha_ff"] > 0
    assert np.isfinite(m.loc["theta40_Sr4", "hF_over_h_rest"])
    grid = json.loads((combo / "theta40_Sr4" / "case.json").read_text())["derived"]
    assert grid["processor_grid"] is not None and grid["inflow"]["expected_count"] > 0


def test_fields_of_an_inflow_case_start_from_an_empty_channel(combo):
    import xarray as xr

    case = combo / "theta40_Sr4"
    res = slitflow_cli("fields", str(case), "--dims", "xz", "--no-vti")
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(case / "fields" / "fields.nc", engine="h5netcdf") as ds:
        mass = np.asarray(ds.attrs["grain_mass_kg"])
        assert mass[0] == 0.0 and mass[-1] > 100.0  # empty at t = 0, the event later
        assert float(ds["density"].isel(time=0).sum()) == 0.0
        assert ds.attrs["contact_stress"] == 1
