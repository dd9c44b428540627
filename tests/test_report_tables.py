"""The report's human tables: the paper's units and precision, one format down a column
(slitflow.report.tables), on the formatter and on a report of real archived cases."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from slitflow.report.tables import (
    ANGLE,
    BOOL,
    COUNT,
    FORCE,
    GIVEN,
    MOMENT,
    PERCENT,
    TIME,
    column,
    format_column,
    markdown_table,
)

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.(\d+))?(?![\w.])")


def _decimals(cell: str) -> set[int]:
    return {len(m.group(1) or "") for m in NUMBER.finditer(cell)}


def test_a_force_column_is_in_kn_to_two_decimals_down_the_column():
    assert format_column([10389.2, 9588.0, 62361.0, np.nan], FORCE) == [
        "10.39", "9.59", "62.36", "–"]
    assert format_column([np.float32(35140.0), -1.0], MOMENT) == ["35.14", "0.00"]
    assert format_column([0.004977, 3.544, 80.51], TIME) == ["0.00", "3.54", "80.51"]
    assert format_column([0.01309, 46.13, 100.0], PERCENT) == ["0.0", "46.1", "100.0"]


def test_booleans_counts_missing_and_values_as_given():
    assert format_column([True, np.bool_(False), None, float("nan")], BOOL) == [
        "yes", "no", "–", "–"]
    assert format_column([9.0, 36, np.int64(4)], COUNT) == ["9", "36", "4"]
    assert format_column([2, 3, 10], GIVEN) == ["2", "3", "10"]
    assert format_column([2, 4.5, 10], GIVEN) == ["2.0", "4.5", "10.0"]   # one format
    assert format_column([10, 37.5], ANGLE) == ["10.0", "37.5"]
    assert format_column([5e7, 1e8], GIVEN) == ["50000000", "100000000"]
    assert format_column([1e-5, 2.5e-5], GIVEN) == ["0.000010", "0.000025"]
    assert format_column([float("inf"), 1.0], GIVEN) == ["∞", "1"]


def test_the_header_says_the_unit_and_numbers_are_right_aligned():
    df = pd.DataFrame({"case": ["a", "b"], "F_max_N": [10389.2, 9588.0],
                       "jammed": [True, False], "contact.friction": [0.4, 0.7]})
    lines = markdown_table(df, ["case", "F_max_N", ("contact.friction", "contact.friction"),
                                "jammed", ("F_max_N", "F mean [N]")])
    assert lines[0] == "| case | F_max^N [kN] | contact.friction | jammed | F mean [kN] |"
    assert lines[1] == "|---|---:|---:|---|---:|"
    assert lines[2:] == ["| a | 10.39 | 0.4 | yes | 10.39 |", "| b | 9.59 | 0.7 | no | 9.59 |"]
    assert column("M_max_over").header == "M_max^over [kN m]"
    assert column("t_clog").header == "t_clog [s]"


def markdown_tables(md: str) -> list[tuple[list[str], list[list[str]]]]:
    """(header cells, body rows of cells) of every pipe table in ``md``."""
    tables, lines = [], md.splitlines()
    for i, line in enumerate(lines[1:], 1):
        if re.fullmatch(r"\|(:?-{3,}:?\|)+", line) and lines[i - 1].startswith("|"):
            rows = []
            for row in lines[i + 1:]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip() for c in row.strip("|").split("|")])
            tables.append(([c.strip() for c in lines[i - 1].strip("|").split("|")], rows))
    return tables


def test_report_tables_have_no_exponent_and_forces_in_kn(paper_report):
    md = (paper_report / "report.md").read_text()
    tables = markdown_tables(md)
    sections = set(re.findall(r"^## (.+)$", md, re.M))
    assert {"Metrics", "Replicates and clogging probability", "Design"} <= sections, sections
    assert len(tables) >= 4
    for header, rows in tables:
        assert rows, header
        for k, name in enumerate(header):
            cells = [r[k] for r in rows]
            assert not [c for c in cells if re.search(r"\de[+-]?\d", c)], (name, cells)
            assert len(set().union(*map(_decimals, cells))) <= 1, (name, cells)
    header, rows = tables[0]
    assert "F_max^N [N]" not in header and "M_max^over [kN m]" in header
    metrics = pd.read_csv(paper_report / "metrics.csv").set_index("case")
    k = header.index("F_max^N [kN]")
    shown = {r[0]: r[k] for r in rows}
    assert shown == {c: f"{metrics.loc[c, 'F_max_N'] / 1000:.2f}" for c in shown}
    assert float(shown["theta20_closed"]) > 10 > float(shown["theta20_Sr2"])
    assert metrics["F_max_N"].max() > 1000          # metrics.csv stays in N


def test_every_table_of_render_markdown_is_in_the_papers_units(tmp_path):
    """Metrics, Per opening, Replicates, Swept fields and Against the baseline from a metrics
    table of two cases (the numbers of theta20_closed and theta20_Sr2 of the paper archive)."""
    import json

    from slitflow.metrics.case import CaseResult
    from slitflow.metrics.config import DEFAULT
    from slitflow.report.build import ReportResult
    from slitflow.report.markdown import render_markdown

    (tmp_path / "study.json").write_text(json.dumps({
        "name": "units", "cases": [{"id": "a"}, {"id": "b"}],
        "axes": [{"field": "contact.friction", "name": "friction", "values": [0.4, 0.75]}]}))
    common = {"state": "done", "flags": "", "slope": 20.0, "t0": 1.145, "froude": 2.437,
              "contact.friction": 0.4}
    df = pd.DataFrame([
        dict(common, case="a", slit_over_r=0.0, arch_height_over_Hbar=np.nan,
             pct_not_retained=0.0, F_max_N=10389.2, F_max_N_ma=9569.4, M_max_over=2019.3,
             F_over_F0=1.0, F_over_Fst=1.088, t_lag=1.085, jammed=np.nan, t_clog=np.nan),
        dict(common, case="b", slit_over_r=2.0, arch_height_over_Hbar=0.4,
             pct_not_retained=0.07853, F_max_N=9588.0, F_max_N_ma=8839.1, M_max_over=1989.0,
             F_over_F0=0.9232, F_over_Fst=1.087, t_lag=1.16, jammed=True, t_clog=3.449)])
    summary = pd.DataFrame([dict(slope=20.0, slit_over_r=2.0, closed=False, n=1, n_jammed=1,
                                 clog_probability=1.0, clog_ci_low=0.2065, clog_ci_high=1.0,
                                 F_max_N_mean=9588.0, F_max_N_std=np.nan, F_over_F0_mean=0.9232,
                                 pct_not_retained_mean=0.07853, pct_not_retained_std=np.nan,
                                 arch_height_over_Hbar_mean=0.4, **{"contact.friction": 0.4})])
    opening = dict(opening=1, y_low=-0.05, y_high=0.05, z_low=0.0, z_high=0.3,
                   passed_mass=1.23456, pct_passed=0.07853, arch_height_over_H=0.4)
    comparison = pd.DataFrame([dict(case="b", baseline_case="b1", open_over_r=2.0,
                                    slit_count=2, slit_spacing=0.25, pct_not_retained=0.07853,
                                    pct_not_retained_baseline=1.5, jammed=True,
                                    jammed_baseline=False, arch_height_over_Hbar=0.4,
                                    arch_height_over_Hbar_baseline=0.1, F_over_F0=0.9232,
                                    F_over_F0_baseline=0.95, F_max_ratio=0.97)])
    results = {"a": CaseResult(row={"state": "done"}, ok=True),
               "b": CaseResult(row={"state": "done"}, ok=True, openings=[opening])}
    rep = ReportResult(tmp_path, df, summary, results, comparison=comparison)
    md = render_markdown(rep, DEFAULT)
    tables = markdown_tables(md)
    assert len(tables) == 5
    for header, rows in tables:
        for k, name in enumerate(header):
            cells = [r[k] for r in rows]
            assert not [c for c in cells if re.search(r"\de[+-]?\d", c)], (name, cells)
            assert len(set().union(*map(_decimals, cells))) <= 1, (name, cells)
    metrics, opened, replicates, swept, baseline = (dict(zip(h, zip(*r, strict=True),
                                                             strict=True)) for h, r in tables)
    assert metrics["F_max^N [kN]"] == ("10.39", "9.59")
    assert metrics["M_max^over [kN m]"] == ("2.02", "1.99")
    assert metrics["t_clog [s]"] == ("–", "3.45") and metrics["%nr"] == ("0.0", "0.1")
    assert metrics["jammed"] == ("–", "yes") and metrics["S/r"] == ("0", "2")
    assert opened["passed [kg]"] == ("1.23",) and opened["y low [m]"] == ("-0.050",)
    assert replicates["F_max^N mean [kN]"] == ("9.59",)
    assert replicates["95% CI low"] == ("0.21",) and replicates["jammed"] == ("1",)
    assert swept["closed"] == ("no",) and swept["contact.friction"] == ("0.4",)
    assert baseline["spacing [m]"] == ("0.250",) and baseline["jammed base"] == ("no",)
    assert "`friction`): 0.4, 0.75" in md
