"""`slitflow report` end to end on a real smoke study run with bare LIGGGHTS."""

from __future__ import annotations

import shutil

import h5py
import pandas as pd

from tests.conftest import slitflow_cli


def test_report_writes_table_figures_and_lists_skipped_and_flagged(smoke_ran, tmp_path):
    study = tmp_path / "smoke"
    shutil.copytree(smoke_ran, study)
    # a third case that never ran (skipped) and a corrupt last dump in the open case (flagged)
    import json
    sj = json.loads((study / "study.json").read_text())
    pend = dict(sj["cases"][1], id="theta40_Sr4_rep2", dir="theta40_Sr4_rep2", replicate=2)
    shutil.copytree(smoke_ran / "theta40_Sr4", study / "theta40_Sr4_rep2",
                    ignore=shutil.ignore_patterns("post", "log.liggghts", "out.txt"))
    cj = json.loads((study / "theta40_Sr4_rep2" / "case.json").read_text())
    cj["case"].update(id="theta40_Sr4_rep2", replicate=2)
    (study / "theta40_Sr4_rep2" / "case.json").write_text(json.dumps(cj))
    sj["cases"].append(pend)
    (study / "study.json").write_text(json.dumps(sj))
    dumps = sorted((study / "theta40_Sr4" / "post").glob("particles_*.dump"),
                   key=lambda p: int(p.stem.split("_")[1]))
    text = dumps[-1].read_text().splitlines()
    text[12] = "1 1 0.5 garbage"
    dumps[-1].write_text("\n".join(text) + "\n")

    res = slitflow_cli("report", str(study), "--ma-window", "0.02", "--no-vtk", timeout=300)
    assert res.returncode == 0, res.stderr

    df = pd.read_csv(study / "metrics.csv")
    for col in ("case", "slope", "slit_over_r", "t0", "arch_height_over_Hbar",
                "pct_not_retained", "F_max_N", "M_max_x", "F_over_F0", "F_over_Fst", "t_lag",
                "froude", "jammed"):
        assert col in df.columns
    r = df.set_index("case")
    assert r.loc["theta40_closed", "pct_not_retained"] == 0
    assert r.loc["theta40_closed", "F_over_F0"] == 1
    assert r.loc["theta40_Sr4_rep2", "state"] == "pending"
    assert "corrupt dump" in r.loc["theta40_Sr4", "flags"]
    md = (study / "report.md").read_text()
    assert "theta40_Sr4_rep2** skipped" in md
    assert "theta40_Sr4** flagged" in md
    assert '"ma_window": 0.02' in md
    html = (study / "report.html").read_text()
    assert "<table>" in html and "fig4_pct_not_retained_vs_Sr.png" in html
    for name in ("fig2_arch_height_vs_tstop", "fig4_pct_not_retained_vs_Sr",
                 "fig5_force_moment_vs_Sr", "fig6_force_ratios_vs_slope", "fig7_fmax_vs_tlag",
                 "fig_clogging_probability", "cases/case_theta40_closed"):
        png = study / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        svg = study / "figures" / f"{name}.svg"
        assert svg.stat().st_size > 1000 if not name.startswith("cases/") else not svg.exists()
    with h5py.File(study / "metrics.h5") as h5:
        assert h5["metrics/F_max_N"].shape == (3,)
        assert h5["cases/theta40_Sr4/arch/t_stop"].shape == (10,)
    assert not list(study.glob(".*.tmp"))


def test_report_rejects_bad_folder(tmp_path):
    res = slitflow_cli("report", str(tmp_path / "nope"))
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "study.json" in res.stderr
