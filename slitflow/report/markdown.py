"""``report.md`` (and ``report.html``): one function per section of the report.

:func:`render_markdown` is the list of sections in their order; each section is a function
of the report (:class:`~slitflow.report.build.ReportResult`) returning its Markdown lines, and
an empty list when the study has nothing for it (no openings, no size classes, no baseline).
The tables are in the paper's units and precision (:mod:`slitflow.report.tables`); the CSV
files beside the report stay SI.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from slitflow.folders import load_manifest
from slitflow.metrics.config import MetricsConfig
from slitflow.metrics.study import axis_columns
from slitflow.report.language import OPENINGS, SLITS, Outlet, barrier_words, outlet_of
from slitflow.report.tables import BOOL, GIVEN, format_value, markdown_table

if TYPE_CHECKING:
    from slitflow.report.build import ReportResult

__all__ = ["SECTIONS", "TABLE", "barrier_section", "markdown_to_html", "render_markdown",
           "sweep_section"]

#: Columns shown in report.md (all of them are in metrics.csv), in the units and precision of
#: the paper (:mod:`slitflow.report.tables`).
#: The outlet columns follow the study (:mod:`slitflow.report.language`): S/r, S/D50 and
#: S/D_max, or the openings. One peak force, F_max^N (the peak of the sampled series, which
#: F/F0 and the figures use too; docs/metrics.md).
TABLE = ["case", "slope", "t0", "arch_height_over_Hbar", "pct_not_retained",
         "F_max_N", "M_max_over", "F_over_F0", "F_over_Fst", "t_lag", "froude",
         "jammed", "t_clog"]


@dataclass(frozen=True)
class _View:
    """What several sections read of a report: the study, the finished, skipped and flagged
    cases, the swept columns and the study's outlet measure."""

    rep: ReportResult
    cfg: MetricsConfig
    study: dict
    done: pd.DataFrame
    skipped: pd.DataFrame
    flagged: list
    axes: list[tuple[str, str]]
    outlet: Outlet

    @classmethod
    def of(cls, rep: ReportResult, cfg: MetricsConfig) -> _View:
        df = rep.metrics
        flagged = [(cid, r) for cid, r in rep.results.items()
                   if r.row.get("state") == "done" and r.problems]
        return cls(rep, cfg, load_manifest(rep.study_dir), df[df["state"] == "done"],
                   df[df["state"] != "done"], flagged, [(c, c) for c in axis_columns(df)],
                   outlet_of(df))


def _fmt(v) -> str:
    """One value as given (:data:`slitflow.report.tables.GIVEN`), never with an exponent."""
    return format_value(v, BOOL if isinstance(v, bool | np.bool_) else GIVEN)


def _md_table(df: pd.DataFrame, cols) -> list[str]:
    """``df`` as a Markdown table of the columns ``cols``: registered keys, ``(key, header)``
    pairs or :class:`~slitflow.report.tables.Column` (:func:`~slitflow.report.tables.column`)."""
    return markdown_table(df, cols)


def _title(v: _View) -> list[str]:
    df = v.rep.metrics
    return [f"# slitflow report: {v.study.get('name', v.rep.study_dir.name)}", "",
            f"{len(df)} cases: {len(v.done)} done, {len(v.skipped)} skipped, "
            f"{len(v.flagged)} flagged. Metric definitions: docs/metrics.md "
            "(paper Section 3). Tables in the paper's units (kN, kN m, s), "
            "`metrics.csv` in SI.", ""]


def _metrics(v: _View) -> list[str]:
    out = ["## Metrics", ""]
    out += _md_table(v.done, TABLE[:2] + list(v.outlet.columns) + v.axes + TABLE[2:])
    out += ["", "F_max^N is the peak of the barrier's normal force as sampled every series "
            "interval (F/F0 is its ratio to the closed barrier's); the step-averaged and "
            "moving-average peaks are `F_max_N_avg` and `F_max_N_ma` of `metrics.csv` "
            "(docs/metrics.md). Full table: `metrics.csv` (one row per case); replicate "
            "statistics and clogging probability: `replicates.csv`; arrays: `metrics.h5`.", ""]
    return out


def _opening_rows(v: _View) -> list[dict]:
    return [dict(o, case=cid) for cid, r in v.rep.results.items()
            if r.row.get("state") == "done" for o in r.openings]


def _barrier(v: _View) -> list[str]:
    rows = _opening_rows(v)
    return barrier_section(v.rep, rows) if rows else []


def barrier_section(rep: ReportResult, per_opening: list[dict]) -> list[str]:
    """The barrier by its openings (count, sizes, summed width, open area ratio) and what its
    closed reference is."""
    cid, first = next((c, r) for c, r in rep.results.items() if r.openings)
    rows = [o for o in per_opening if o["case"] == cid]
    text = barrier_words(rows, float(first.row.get("open_area_ratio", np.nan)))
    return ["## Barrier", "", f"A barrier given by its openings: {text}. Its closed reference "
            "(F0) is the same barrier with its openings shut, at the same place and of the same "
            "thickness (a CAD mesh: the same mesh with a lid over each opening).", ""]


def _per_opening(v: _View) -> list[str]:
    rows = _opening_rows(v)
    if not rows:
        return []
    out = ["## Per opening", "",
           "Passed grains are given to the opening whose rectangle holds their (y, z) at "
           "the gauge, else to the nearest (docs/metrics.md); the masses add up to the "
           "passed mass. Arch height over the opening's own height H_o<k>, at the last "
           "frame; jammed and t_clog by the case's clogging rule applied to the mass "
           "passed through the opening. Columns `passed_mass_o<k>`, `pct_passed_o<k>`, "
           "`arch_height_over_Ho<k>`, `jammed_o<k>`, `t_clog_o<k>` of `metrics.csv`; "
           "one figure per opening under Figures.", ""]
    out += _md_table(pd.DataFrame(rows), [
        "case", "opening", "y_low", "y_high", "z_low", "z_high", "width", "passed_mass",
        "pct_passed", ("arch_height_over_H", "H_arch/H_o"), "jammed", "t_clog"])
    return out + [""]


def _per_class(v: _View) -> list[str]:
    per_class = v.rep.classes
    if per_class is None or per_class.empty:
        return []
    out = ["## Per size class", "",
           "Each size class of the grain-size distribution: released and passed mass "
           "(passed grains given to the class of the nearest diameter), the percentage of "
           "the class that passed, and the retained grains of the class upstream of the "
           "barrier at the last frame with their mean and highest centre above the bed "
           "(docs/metrics.md). Full table: `classes.csv`.", ""]
    out += _md_table(per_class, ["case", "size_class", "diameter", "released_mass",
                                 "passed_mass", "pct_passed", "deposit_count",
                                 "deposit_mean_height", "deposit_max_height"])
    return out + [""]


def _replicates(v: _View) -> list[str]:
    summary = v.rep.summary
    if summary.empty or "clog_probability" not in summary:
        return []
    s = summary[~summary["closed"].astype(bool)]
    if s.empty:
        return []
    out = ["## Replicates and clogging probability", ""]
    out += _md_table(s, ["slope", *v.outlet.columns, *v.axes, "n", "n_jammed",
                         "clog_probability",
                         ("clog_ci_low", f"{v.cfg.confidence:.0%} CI low"),
                         "clog_ci_high", "F_max_N_mean", "F_max_N_std",
                         "pct_not_retained_mean", "pct_not_retained_std"])
    return out + [""]


def _swept(v: _View) -> list[str]:
    return sweep_section(v.study, v.rep.summary, v.axes, v.outlet)


def sweep_section(study: dict, summary: pd.DataFrame, axes: list[tuple[str, str]],
                  outlet: Outlet = SLITS) -> list[str]:
    """The swept fields (study.json ``axes``) and the replicate means at every point of the
    sweep, open and closed barriers; nothing for a study without ``[sweep.fields]``."""
    listed = [a for a in study.get("axes", []) if isinstance(a, dict)]
    if not listed:
        return []
    out = ["## Swept fields", ""]
    for a in listed:
        values = ", ".join(_fmt(v) for v in a.get("values", []))
        out.append(f"- `{a.get('field')}` (case ids and `run --filter`: `{a.get('name')}`): "
                   f"{values}")
    out += ["", "Each point of the sweep is a replicate group of its own: the means below pool "
            f"only the packing seeds of one slope, {outlet.short} and swept-field point, and F0 "
            "comes from "
            "the closed barrier of the same point. One figure per field under Figures "
            "(`figures/fig_sweep_<field>.png`).", ""]
    if not summary.empty:
        out += _md_table(summary, ["slope", *outlet.columns, "closed", *axes, "n",
                                   "pct_not_retained_mean", "pct_not_retained_std",
                                   "F_max_N_mean", "F_over_F0_mean",
                                   "arch_height_over_Hbar_mean"])
        out.append("")
    return out


def _baseline(v: _View) -> list[str]:
    if v.rep.comparison is None:
        return []
    out = ["## Against the baseline", "",
           "Each case beside the baseline's case of the same slope, packing seed and open "
           "width (summed slit width): `comparison.csv`.", ""]
    out += _md_table(v.rep.comparison, [
        "case", "baseline_case", "open_over_r", "slit_count", "slit_spacing",
        "pct_not_retained", "pct_not_retained_baseline", "jammed", "jammed_baseline",
        "arch_height_over_Hbar", "arch_height_over_Hbar_baseline", "F_over_F0",
        "F_over_F0_baseline", "F_max_ratio"])
    return out + [""]


def _design(v: _View) -> list[str]:
    if v.rep.design is None:
        return []
    from slitflow.report.design import markdown_section
    from slitflow.report.design_flow import markdown_section as design_flow_section

    out = markdown_section(v.rep.design.fits, v.rep.design.cases, v.cfg)
    out += design_flow_section(v.rep.metrics, v.cfg.confidence)
    if v.outlet is OPENINGS:
        out += ["For a barrier given by its openings the S/D of this section is the "
                "narrowest opening's width over D, the width that clogs first; the "
                "per-opening verdicts are under *Per opening*.", ""]
    return out


def _skipped_and_flagged(v: _View) -> list[str]:
    out = ["## Skipped and flagged cases", ""]
    if v.skipped.empty and not v.flagged:
        out.append("None.")
    for _, r in v.skipped.iterrows():
        out.append(f"- **{r['case']}** skipped: state `{r['state']}`"
                   + (f", {r['flags']}" if r["flags"] else ""))
    for cid, r in v.flagged:
        out.append(f"- **{cid}** flagged: {'; '.join(r.flags)}")
    notes = [f"- {cid}: {'; '.join(r.flags)}" for cid, r in v.rep.results.items()
             if r.ok and r.flags and not r.problems]
    if notes:
        out += ["", "Notes:", ""] + notes
    return out + [""] + [f"- {n}" for n in v.rep.notes]


def _figures(v: _View) -> list[str]:
    if not v.rep.figures:
        return []
    root = v.rep.out
    out = ["", "## Figures", ""]
    for title, paths in v.rep.figures.items():
        rel = paths[0].relative_to(root).as_posix()
        svg = paths[1].relative_to(root).as_posix() if len(paths) > 1 else None
        out += [f"### {title}", "", f"![{title}]({rel})", ""]
        if svg:
            out += [f"SVG: [{svg}]({svg})", ""]
    return out


def _pictures(v: _View) -> list[str]:
    if v.rep.pictures is None:
        return []
    from slitflow.render.report import markdown_section as pictures_section

    return pictures_section(v.rep.pictures, v.rep.out, v.rep.archive)


def _fields(v: _View) -> list[str]:
    from slitflow.report.fields_section import markdown_section

    return markdown_section(v.rep.fields, v.rep.out)


def _load(v: _View) -> list[str]:
    from slitflow.report.load import load_section

    return load_section(v)


def _settings(v: _View) -> list[str]:
    return ["## Settings", "", "```", json.dumps(v.cfg.to_dict(), indent=1), "```", ""]


#: The sections of report.md, in order.
SECTIONS = (_title, _metrics, _barrier, _per_opening, _per_class, _replicates, _swept, _baseline,
            _design, _load, _fields, _skipped_and_flagged, _figures, _pictures, _settings)


def render_markdown(rep: ReportResult, cfg: MetricsConfig) -> str:
    """``report.md`` of a built report.

    Parameters
    ----------
    rep : ReportResult
        The report's tables, results, figures and pictures
        (:func:`slitflow.report.build.build_report`).
    cfg : MetricsConfig
        The metric settings (the confidence level of the intervals; the Settings section).

    Returns
    -------
    str
        The Markdown: :data:`SECTIONS` in order, each left out where the study has nothing
        for it.
    """
    view = _View.of(rep, cfg)
    out: list[str] = []
    for section in SECTIONS:
        out += section(view)
    return "\n".join(out)


def markdown_to_html(md: str, title: str) -> str:
    """``report.md`` as a standalone HTML page (CommonMark plus tables, by markdown-it-py; raw
    HTML in the text is escaped, not passed through)."""
    from markdown_it import MarkdownIt

    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(md)
    css = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}"
           "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;"
           "padding:2px 6px;text-align:left;font-variant-numeric:tabular-nums}"
           "pre{background:#f4f4f4;padding:.5em}"
           "img{max-width:100%}")
    return (f"<!doctype html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{css}</style></head><body>\n{body}</body></html>\n")
