"""The report speaks its study's language: one figure line per slope and swept-field value (the
legend naming both), the outlet in the study's own measure (S/r, S/D50, the openings), forces
in kN in the figures as in the tables. From metrics tables built here, drawn by matplotlib."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from slitflow.metrics.case import COLUMNS, CaseResult
from slitflow.metrics.study import replicate_summary
from slitflow.report.figures import (
    draw_clogging,
    draw_fmax_tlag,
    draw_force_moment,
    draw_pct_nr,
    draw_ratios,
)
from slitflow.report.language import GRADED, OPENINGS, SLITS, outlet_of


def _row(case, slope, sr, closed, friction=None, **kw) -> dict:
    r = {k: math.nan for k in COLUMNS}
    r.update(case=case, slope=slope, slit_over_r=0.0 if closed else sr, closed=closed,
             slit_width=0.0 if closed else 0.05 * sr, S_over_D50=0.0 if closed else sr / 2,
             S_over_Dmax=0.0 if closed else sr / 2, slit_count=1, slit_spacing=0.0,
             open_width=0.0 if closed else 0.05 * sr, open_area_ratio=0.0 if closed else sr / 40,
             state="done", replicate=1, seed=1, model="hooke", rolling="cdt",
             F_max_N=2000.0 + 100 * sr + (0 if friction is None else 1000 * friction),
             M_max_over=800.0 + 10 * sr, pct_not_retained=0.0 if closed else 5.0 * sr,
             F_over_F0=1.0 if closed else 0.8, F_over_Fst=1.5, t_lag=0.5 + 0.01 * sr,
             t0=0.7, jammed=math.nan if closed else sr < 4, flags="")
    if friction is not None:
        r["contact.friction"] = friction
    r.update(kw)
    return r


@pytest.fixture
def two_frictions() -> pd.DataFrame:
    """One slope, two outlets plus closed, at two frictions (a sweep)."""
    return pd.DataFrame([_row(f"theta35_{'closed' if sr == 0 else f'Sr{sr:g}'}_friction{f}", 35.0,
                              sr, sr == 0, f)
                         for f in (0.4, 0.577) for sr in (0, 3, 6)])


def _labels(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_each_swept_value_is_its_own_line_named_by_field_and_value(two_frictions):
    want = ["θ = 35°, contact.friction = 0.4", "θ = 35°, contact.friction = 0.577"]
    ax = draw_pct_nr(two_frictions).axes[0]
    assert len(ax.get_lines()) == 2 and _labels(ax) == want
    # each line runs over the outlets of its own friction, in order: no zig-zag
    for line in ax.get_lines():
        x, y = line.get_data()
        assert list(x) == [0, 3, 6] and list(y) == [0, 15, 30]
    a, b = draw_force_moment(two_frictions).axes
    assert len(a.get_lines()) == len(b.get_lines()) == 2 and _labels(a) == want
    # in the tables' units
    assert "[kN]" in a.get_ylabel() and "[kN m]" in b.get_ylabel()
    assert list(a.get_lines()[0].get_data()[1]) == pytest.approx([2.4, 2.7, 3.0])
    ax = draw_fmax_tlag(two_frictions).axes[0]
    assert len(ax.get_lines()) == 2 and _labels(ax) == want and "[kN]" in ax.get_ylabel()
    ratios = draw_ratios(two_frictions).axes[0]
    assert _labels(ratios) == ["S/r = 3, contact.friction = 0.4",
                               "S/r = 3, contact.friction = 0.577",
                               "S/r = 6, contact.friction = 0.4",
                               "S/r = 6, contact.friction = 0.577"]


def test_without_a_sweep_a_line_per_slope(two_frictions):
    df = two_frictions[two_frictions["contact.friction"] == 0.4].drop(columns="contact.friction")
    df = pd.concat([df, df.assign(slope=40.0)])
    ax = draw_pct_nr(df).axes[0]
    assert _labels(ax) == ["θ = 35°", "θ = 40°"] and ax.get_xlabel() == "S/r [-]"


def test_a_graded_study_speaks_of_s_over_d50(two_frictions):
    graded = two_frictions.assign(S_over_Dmax=two_frictions["S_over_D50"] * 0.55)
    assert outlet_of(graded) is GRADED and outlet_of(two_frictions) is SLITS
    ax = draw_pct_nr(graded).axes[0]
    assert ax.get_xlabel() == "S/D50 [-]"
    assert list(ax.get_lines()[0].get_data()[0]) == [0.0, 1.5, 3.0]  # S/D50, not S/r
    summary = replicate_summary(graded)
    assert {"S_over_D50", "S_over_Dmax"} <= set(summary.columns)
    ax = draw_clogging(summary, GRADED).axes[0]
    assert ax.get_xlabel() == "S/D50 [-]" and len(ax.containers) == 2


def test_a_barrier_of_openings_is_drawn_against_its_open_area(two_frictions):
    df = two_frictions.assign(passed_mass_o1=1.0, passed_mass_o2=2.0)
    assert outlet_of(df) is OPENINGS
    ax = draw_pct_nr(df).axes[0]
    assert ax.get_xlabel().startswith("open area ratio")
    assert list(ax.get_lines()[0].get_data()[0]) == [0.0, 0.075, 0.15]


def _md(tmp_path, df, results=None) -> str:
    from slitflow.metrics.config import DEFAULT
    from slitflow.report.build import ReportResult, render_markdown

    (tmp_path / "study.json").write_text(json.dumps({"name": "t", "cases": [
        {"id": c} for c in df["case"]]}))
    results = results or {c: CaseResult(row={"state": "done"}, ok=True) for c in df["case"]}
    return render_markdown(ReportResult(tmp_path, df, replicate_summary(df), results), DEFAULT)


def _header(md: str, start: str) -> list[str]:
    line = next(ln for ln in md.splitlines() if ln.startswith(start))
    return [c.strip() for c in line.strip("|").split("|")]


def test_a_graded_report_table_has_s_over_d50_and_dmax_not_s_over_r(tmp_path, two_frictions):
    df = two_frictions.drop(columns="contact.friction").iloc[:3]
    df = df.assign(S_over_Dmax=df["S_over_D50"] * 0.55)
    md = _md(tmp_path, df)
    head = _header(md, "| case |")
    assert head[:4] == ["case", "θ [°]", "S/D50", "S/D_max"] and "S/r" not in head
    rows = [ln for ln in md.splitlines() if ln.startswith("| theta35_Sr6")]
    assert "| 3.00 | 1.65 |" in rows[0]
    replicates = _header(md, "| θ [°] |")
    assert replicates[1:3] == ["S/D50", "S/D_max"]


def test_one_peak_force_in_the_table(tmp_path, two_frictions):
    md = _md(tmp_path, two_frictions.drop(columns="contact.friction").iloc[:3])
    head = _header(md, "| case |")
    assert "F_max^N [kN]" in head and not any("MA" in h for h in head)
    assert "F_max_N_ma" in md  # where the other peaks are is said


def test_openings_report_has_a_barrier_section_and_per_opening_clogging(tmp_path):
    rows = [_row("theta40_closed", 40.0, 0, True, slit_count=2, open_area_ratio=0.0),
            _row("theta40_open", 40.0, 3, False, slit_count=2, open_width=0.4,
                 open_area_ratio=0.567, passed_mass_o1=5.0, passed_mass_o2=1.0)]
    df = pd.DataFrame(rows)
    openings = [dict(opening=1, y_low=0.05, y_high=0.30, z_low=0.0, z_high=0.5, width=0.25,
                     area=0.125, passed_mass=5.0, pct_passed=2.5, arch_height_over_H=0.0,
                     jammed=False, t_clog=np.nan),
                dict(opening=2, y_low=0.38, y_high=0.53, z_low=0.12, z_high=0.42, width=0.15,
                     area=0.045, passed_mass=1.0, pct_passed=0.5, arch_height_over_H=0.6,
                     jammed=True, t_clog=0.82)]
    results = {"theta40_closed": CaseResult(row=rows[0], ok=True),
               "theta40_open": CaseResult(row=rows[1], ok=True, openings=openings)}
    md = _md(tmp_path, df, results)
    assert ("A barrier given by its openings: 2 openings (width x height: 0.25 m x 0.5 m, "
            "0.15 m x 0.3 m), summed width 0.4 m, open area ratio 0.567") in md
    head = _header(md, "| case | θ")
    assert head[2:5] == ["openings", "open width [m]", "open area ratio"]
    per = _header(md, "| case | opening")
    assert per[-3:] == ["H_arch/H_o", "jammed", "t_clog [s]"]
    line = next(ln for ln in md.splitlines() if ln.startswith("| theta40_open | 2 |"))
    assert line.endswith("| 0.60 | yes | 0.82 |")
