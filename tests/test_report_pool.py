"""``slitflow report --pool``: replicates run as a study of their own (other packing seeds)
join the replicate statistics of the study that holds the first seed."""

from __future__ import annotations

import pandas as pd
import pytest

from tests.conftest import private_copy, slitflow_cli


@pytest.mark.liggghts
def test_pooled_seeds_count_as_replicates_and_a_seed_already_held_does_not(
        smoke_ran, tmp_path, has_liggghts):
    base = private_copy(smoke_ran, tmp_path)
    (tmp_path / "reps.toml").write_text('preset = "smoke"\n[sweep]\nseeds = [7, 8]\n')
    reps = tmp_path / "reps"
    res = slitflow_cli("prepare", str(tmp_path / "reps.toml"), "--out", str(reps))
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("run", str(reps), "--quiet")
    assert res.returncode == 0, res.stderr + res.stdout

    alone = slitflow_cli("report", "--no-pictures", str(base), "--no-figures", "--no-vtk", "--no-h5")
    assert alone.returncode == 0, alone.stderr
    n_alone = pd.read_csv(base / "replicates.csv")["n"]

    # the base study pooled with the replicates, and with itself (its own seed must not count)
    res = slitflow_cli("report", "--no-pictures", str(base), "--no-figures", "--no-vtk", "--no-h5",
                       "--pool", str(reps), "--pool", str(base))
    assert res.returncode == 0, res.stderr
    pooled = pd.read_csv(base / "replicates.csv")
    assert (pooled["n"].to_numpy() == n_alone.to_numpy() + 2).all(), pooled[["slope", "n"]]
    opened = pooled[~pooled["closed"].astype(bool)]
    assert (opened["n_jammed"] <= opened["n"]).all()
    assert opened["clog_ci_low"].le(opened["clog_probability"]).all()
    report = (base / "report.md").read_text()
    n_cases = sum(1 for p in base.iterdir() if (p / "case.json").exists())
    assert "Replicates pooled from" in report and f"{2 * n_cases} finished case(s)" in report
    assert "0 finished case(s)" in report  # the study itself adds nothing
    # design.csv names the study each case row comes from, so pooled case ids stay apart
    rows = pd.read_csv(base / "design.csv").query("level == 'case'")
    assert rows["source"].value_counts().to_dict() == {"reps": 2 * n_cases, base.name: n_cases}
    assert not rows.duplicated(["source", "case"]).any()
    # metrics.csv keeps this study's own cases only
    assert sorted(pd.read_csv(base / "metrics.csv")["case"]) == sorted(
        p.name for p in base.iterdir() if (p / "case.json").exists())


def test_pool_names_a_study_that_does_not_exist(tmp_path, smoke_study):
    res = slitflow_cli("report", str(smoke_study), "--pool", str(tmp_path / "nope"))
    assert res.returncode == 2
    assert "not a prepared study" in res.stderr and "Traceback" not in res.stderr
