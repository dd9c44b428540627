"""A two-axis ``[sweep.fields]`` study end to end (prepare, real LIGGGHTS, report), and the
replicate grouping and F0 pairing of swept fields."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pandas as pd
import pytest

from slitflow.metrics.case import COLUMNS
from slitflow.metrics.study import fill_f0, replicate_keys, replicate_summary
from slitflow.report.sweep_figures import sweep_figures
from tests.conftest import slitflow_cli


def _row(case: str, friction: float, seed: int, closed: bool, f_max: float, nr: float) -> dict:
    r = {k: math.nan for k in COLUMNS}
    r.update(case=case, slope=40.0, slit_width=0.0 if closed else 0.25,
             slit_over_r=0.0 if closed else 5.0, slit_count=1, slit_spacing=0.0, closed=closed,
             replicate=1 if seed == 1 else 2, seed=seed, model="hooke", rolling="cdt",
             state="done", F_max_N=f_max, pct_not_retained=0.0 if closed else nr,
             jammed=False if not closed else math.nan, flags="")
    r["contact.friction"] = friction
    return r


@pytest.fixture
def two_frictions() -> pd.DataFrame:
    """Two seeds at each of two frictions, open and closed; a swept-field column as report
    builds it (named by the dotted field)."""
    rows = []
    for f, f0, nr in ((0.4, 1000.0, 60.0), (0.7, 1500.0, 20.0)):
        for seed in (1, 2):
            rows.append(_row(f"theta40_closed_friction{f}_rep{seed}", f, seed, True, f0 + seed, 0))
            rows.append(_row(f"theta40_Sr5_friction{f}_rep{seed}", f, seed, False,
                             0.5 * f0 + seed, nr + seed))
    return pd.DataFrame(rows)


def test_cases_of_another_friction_are_not_pooled_as_replicates(two_frictions):
    s = replicate_summary(two_frictions)
    open_ = s[~s["closed"].astype(bool)].set_index("contact.friction")
    assert len(s) == 4 and set(s["n"]) == {2}  # 2 frictions x (open, closed), 2 seeds each
    assert open_.loc[0.4, "pct_not_retained_mean"] == pytest.approx(61.5)
    assert open_.loc[0.7, "pct_not_retained_mean"] == pytest.approx(21.5)
    keys = replicate_keys(two_frictions)
    assert len(set(keys)) == 4
    # without the swept column the four open cases would be one group of four "replicates"
    classic = replicate_summary(two_frictions.drop(columns="contact.friction"))
    assert sorted(classic["n"]) == [4, 4]


def test_f0_comes_from_the_closed_barrier_of_the_same_friction(two_frictions):
    fill_f0(two_frictions)
    r = two_frictions.set_index("case")
    assert r.loc["theta40_Sr5_friction0.4_rep2", "F0_N"] == 1002.0
    assert r.loc["theta40_Sr5_friction0.7_rep1", "F0_N"] == 1501.0
    assert r.loc["theta40_Sr5_friction0.7_rep1", "F_over_F0"] == pytest.approx(751.0 / 1501.0)


def coloured_fraction(png) -> float:
    """Share of the pixels in colour (the data lines), not the black, grey and white of the
    axes, labels and grid."""
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    return float(((img.max(axis=2) - img.min(axis=2)) > 60).mean())


def test_axis_figure_draws_lines_and_words(two_frictions, tmp_path):
    fill_f0(two_frictions)
    figs = sweep_figures(replicate_summary(two_frictions), tmp_path)
    png, svg = figs["Sweep over contact.friction"]
    assert png.name == "fig_sweep_contact_friction.png" and svg.exists()
    assert coloured_fraction(png) > 0.002
    words = two_frictions.assign(**{"contact.friction": ["a", "a", "a", "a", "b", "b", "b", "b"]})
    png_words = sweep_figures(replicate_summary(words), tmp_path / "w")
    assert coloured_fraction(png_words["Sweep over contact.friction"][0]) > 0.002
    assert sweep_figures(replicate_summary(two_frictions.drop(columns="contact.friction")),
                         tmp_path / "none") == {}


def _right_third(png) -> float:
    """Coloured share of the figure's right third, where panel (C), t_clog, is drawn."""
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    third = img[:, 2 * img.shape[1] // 3:]
    return float(((third.max(axis=2) - third.min(axis=2)) > 60).mean())


def test_time_to_clog_panel_draws_only_the_jammed_runs(two_frictions, tmp_path):
    fill_f0(two_frictions)
    never = sweep_figures(replicate_summary(two_frictions), tmp_path / "never")
    opened = ~two_frictions["closed"].astype(bool)
    jammed = two_frictions.assign(
        jammed=np.where(opened, True, np.nan).astype(object),
        t_clog=np.where(opened, 12.0 + two_frictions["contact.friction"] * 10, np.nan))
    clogged = sweep_figures(replicate_summary(jammed), tmp_path / "clogged")
    assert _right_third(never["Sweep over contact.friction"][0]) < 0.0005
    assert _right_third(clogged["Sweep over contact.friction"][0]) > 0.002


SWEEP_TOML = """preset = "smoke"
[study]
name = "sweep2"
[run]
end_time = 0.6
[sweep.fields]
"contact.friction" = [0.4, 0.7]
"contact.restitution" = [0.2, 0.5]
"""

IDS = {f"theta40_{outlet}_friction{f}_restitution{e}"
       for outlet in ("closed", "Sr4") for f in ("0.4", "0.7") for e in ("0.2", "0.5")}


def _prop(deck: str, name: str) -> list[float]:
    m = re.search(rf"property/global {name} peratomtypepair 2 (.*)$", deck, re.MULTILINE)
    return [float(x) for x in m.group(1).split()]


def test_two_axis_sweep_renders_runs_and_reports(tmp_path, has_liggghts):
    src = tmp_path / "sweep2.toml"
    src.write_text(SWEEP_TOML)
    study = tmp_path / "sweep2"
    res = slitflow_cli("prepare", str(src), "--out", str(study))
    assert res.returncode == 0, res.stderr
    manifest = json.loads((study / "study.json").read_text())
    assert {c["id"] for c in manifest["cases"]} == IDS
    assert manifest["axes"] == [
        {"name": "friction", "field": "contact.friction", "values": [0.4, 0.7]},
        {"name": "restitution", "field": "contact.restitution", "values": [0.2, 0.5]}]
    damping = {}
    for c in manifest["cases"]:
        deck = (study / c["dir"] / "in.slitflow").read_text()
        f, e = c["axes"]["friction"], c["axes"]["restitution"]
        # particle-particle entry (1,1) of the friction table is the swept value, the walls'
        # stay at contact.friction_wall
        assert _prop(deck, "coefficientFriction") == [f, 0.577, 0.577, 0.577], c["id"]
        cj = json.loads((study / c["dir"] / "case.json").read_text())
        assert cj["parameters"]["contact"]["restitution"] == e
        assert cj["parameters"]["contact"]["friction"] == f
        damping.setdefault(e, set()).add(_prop(deck, "gamman")[0])
    # the damping follows the restitution, one value per restitution whatever the friction
    assert all(len(v) == 1 for v in damping.values()) and len(set.union(*damping.values())) == 2

    res = slitflow_cli("run", str(study), "--filter", "friction=0.4", "--jobs", "1", "--quiet",
                       timeout=300)
    assert res.returncode == 0, res.stderr
    states = {c["id"]: json.loads((study / c["dir"] / "status.json").read_text())["state"]
              if (study / c["dir"] / "status.json").exists() else "pending"
              for c in manifest["cases"]}
    assert {i for i, s in states.items() if s == "done"} == {i for i in IDS if "friction0.4" in i}
    res = slitflow_cli("run", str(study), "--jobs", "1", "--quiet", timeout=300)
    assert res.returncode == 0, res.stderr

    res = slitflow_cli("report", "--no-pictures", str(study), "--no-vtk", "--no-h5", timeout=300)
    assert res.returncode == 0, res.stderr
    df = pd.read_csv(study / "metrics.csv")
    cols = list(df.columns)
    assert cols.index("contact.friction") == cols.index("rolling") + 1
    assert cols.index("contact.restitution") == cols.index("rolling") + 2
    assert set(df["state"]) == {"done"} and len(df) == 8
    for _, r in df.iterrows():
        assert f"friction{r['contact.friction']:g}_restitution{r['contact.restitution']:g}" \
            in r["case"]
    # F0 of each open case is the peak of the closed barrier of the same point
    closed = df[df["closed"]].set_index(["contact.friction", "contact.restitution"])
    for _, r in df[~df["closed"]].iterrows():
        f0 = closed.loc[(r["contact.friction"], r["contact.restitution"]), "F_max_N"]
        assert r["F0_N"] == pytest.approx(f0)
    reps = pd.read_csv(study / "replicates.csv")
    assert len(reps) == 8 and set(reps["n"]) == {1}
    for name in ("fig_sweep_contact_friction", "fig_sweep_contact_restitution"):
        png = study / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert coloured_fraction(png) > 0.002, name
    md = (study / "report.md").read_text()
    assert "## Swept fields" in md and "`contact.friction` (case ids and `run --filter`: " \
        "`friction`): 0.4, 0.7" in md
    assert "figures/fig_sweep_contact_restitution.png" in md

    # the archive keeps the axes: its report has the same columns and figures
    res = slitflow_cli("archive", str(study), "--out", str(tmp_path / "arch"), timeout=300)
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("report", "--no-pictures", str(tmp_path / "arch"), "--out", str(tmp_path / "rep"),
                       timeout=300)
    assert res.returncode == 0, res.stderr
    again = pd.read_csv(tmp_path / "rep" / "metrics.csv")
    assert list(again.columns) == cols
    assert again[["case", "contact.friction", "contact.restitution", "F0_N"]].equals(
        df[["case", "contact.friction", "contact.restitution", "F0_N"]])
    assert (tmp_path / "rep" / "figures" / "fig_sweep_contact_friction.png").exists()
