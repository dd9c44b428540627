"""Build a study's report: metrics.csv, replicates.csv, metrics.h5, figures, report.md/html
(and comparison.csv against a baseline study).

Everything is written atomically (:mod:`slitflow.atomic`: a temporary file in the same folder,
then :func:`os.replace`), so a reader never sees half a file even if the report is interrupted.
A case that has not finished is listed as skipped; a case with corrupt output is listed as
flagged; neither stops the report.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.atomic import atomic_write_text
from slitflow.folders import load_manifest
from slitflow.io.metrics_h5 import write_metrics_h5
from slitflow.metrics.baseline import baseline_comparison
from slitflow.metrics.case import CaseResult
from slitflow.metrics.classes import class_table
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.study import (
    axis_columns,
    compute_study,
    fill_f0,
    replicate_keys,
    replicate_summary,
)
from slitflow.report.design import DesignTables, design_table
from slitflow.report.language import OPENINGS, SLITS, Outlet, barrier_words, outlet_of
from slitflow.report.tables import BOOL, GIVEN, format_value, markdown_table

#: Columns shown in report.md (all of them are in metrics.csv), in the units and precision of
#: the paper (:mod:`slitflow.report.tables`).
#: The outlet columns follow the study (:mod:`slitflow.report.language`): S/r, S/D50 and
#: S/D_max, or the openings. One peak force, F_max^N (the peak of the sampled series, which
#: F/F0 and the figures use too; docs/metrics.md).
TABLE = ["case", "slope", "t0", "arch_height_over_Hbar", "pct_not_retained",
         "F_max_N", "M_max_over", "F_over_F0", "F_over_Fst", "t_lag", "froude",
         "jammed", "t_clog"]


@dataclass
class ReportResult:
    study_dir: Path
    metrics: pd.DataFrame
    summary: pd.DataFrame
    results: dict[str, CaseResult]
    figures: dict[str, list[Path]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    out: Path | None = None
    archive: bool = False
    comparison: pd.DataFrame | None = None
    design: DesignTables | None = None  # design.csv, its fits and cases (report.design)
    classes: pd.DataFrame | None = None  # per size class (classes.csv), graded studies only
    pictures: object = None  # slitflow.render.study.StudyPictures, when drawn

    def __post_init__(self):
        self.out = self.study_dir if self.out is None else self.out


def _fmt(v) -> str:
    """One value as given (:data:`slitflow.report.tables.GIVEN`), never with an exponent."""
    return format_value(v, BOOL if isinstance(v, bool | np.bool_) else GIVEN)


def _md_table(df: pd.DataFrame, cols) -> list[str]:
    """``df`` as a Markdown table of the columns ``cols``: registered keys, ``(key, header)``
    pairs or :class:`~slitflow.report.tables.Column` (:func:`~slitflow.report.tables.column`)."""
    return markdown_table(df, cols)


def render_markdown(rep: ReportResult, cfg: MetricsConfig) -> str:
    df, root = rep.metrics, rep.out
    study = load_manifest(rep.study_dir)
    done = df[df["state"] == "done"]
    skipped = df[df["state"] != "done"]
    flagged = [(cid, r) for cid, r in rep.results.items()
               if r.row.get("state") == "done" and r.problems]
    out = [f"# slitflow report: {study.get('name', rep.study_dir.name)}", "",
           f"{len(df)} cases: {len(done)} done, {len(skipped)} skipped, "
           f"{len(flagged)} flagged. Metric definitions: docs/metrics.md "
           "(paper Section 3). Tables in the paper's units (kN, kN m, s), "
           "`metrics.csv` in SI.", "", "## Metrics", ""]
    axes = [(c, c) for c in axis_columns(df)]
    outlet = outlet_of(df)
    out += _md_table(done, TABLE[:2] + list(outlet.columns) + axes + TABLE[2:])
    out += ["", "F_max^N is the peak of the barrier's normal force as sampled every series "
            "interval (F/F0 is its ratio to the closed barrier's); the step-averaged and "
            "moving-average peaks are `F_max_N_avg` and `F_max_N_ma` of `metrics.csv` "
            "(docs/metrics.md). Full table: `metrics.csv` (one row per case); replicate "
            "statistics and clogging probability: `replicates.csv`; arrays: `metrics.h5`.", ""]
    per_opening = [dict(o, case=cid) for cid, r in rep.results.items()
                   if r.row.get("state") == "done" for o in r.openings]
    if per_opening:
        out += barrier_section(rep, per_opening)
        out += ["## Per opening", "",
                "Passed grains are given to the opening whose rectangle holds their (y, z) at "
                "the gauge, else to the nearest (docs/metrics.md); the masses add up to the "
                "passed mass. Arch height over the opening's own height H_o<k>, at the last "
                "frame; jammed and t_clog by the case's clogging rule applied to the mass "
                "passed through the opening. Columns `passed_mass_o<k>`, `pct_passed_o<k>`, "
                "`arch_height_over_Ho<k>`, `jammed_o<k>`, `t_clog_o<k>` of `metrics.csv`; "
                "one figure per opening under Figures.", ""]
        out += _md_table(pd.DataFrame(per_opening), [
            "case", "opening", "y_low", "y_high", "z_low", "z_high", "width", "passed_mass",
            "pct_passed", ("arch_height_over_H", "H_arch/H_o"), "jammed", "t_clog"])
        out.append("")
    per_class = rep.classes
    if per_class is not None and not per_class.empty:
        out += ["## Per size class", "",
                "Each size class of the grain-size distribution: released and passed mass "
                "(passed grains given to the class of the nearest diameter), the percentage of "
                "the class that passed, and the retained grains of the class upstream of the "
                "barrier at the last frame with their mean and highest centre above the bed "
                "(docs/metrics.md). Full table: `classes.csv`.", ""]
        out += _md_table(per_class, ["case", "size_class", "diameter", "released_mass",
                                     "passed_mass", "pct_passed", "deposit_count",
                                     "deposit_mean_height", "deposit_max_height"])
        out.append("")
    if not rep.summary.empty and "clog_probability" in rep.summary:
        s = rep.summary[~rep.summary["closed"].astype(bool)]
        if not s.empty:
            out += ["## Replicates and clogging probability", ""]
            out += _md_table(s, ["slope", *outlet.columns, *axes, "n", "n_jammed",
                                 "clog_probability",
                                 ("clog_ci_low", f"{cfg.confidence:.0%} CI low"),
                                 "clog_ci_high", "F_max_N_mean", "F_max_N_std",
                                 "pct_not_retained_mean", "pct_not_retained_std"])
            out.append("")
    out += sweep_section(study, rep.summary, axes, outlet)
    if rep.comparison is not None:
        out += ["## Against the baseline", "",
                "Each case beside the baseline's case of the same slope, packing seed and open "
                "width (summed slit width): `comparison.csv`.", ""]
        out += _md_table(rep.comparison, [
            "case", "baseline_case", "open_over_r", "slit_count", "slit_spacing",
            "pct_not_retained", "pct_not_retained_baseline", "jammed", "jammed_baseline",
            "arch_height_over_Hbar", "arch_height_over_Hbar_baseline", "F_over_F0",
            "F_over_F0_baseline", "F_max_ratio"])
        out.append("")
    if rep.design is not None:
        from slitflow.report.design import markdown_section
        out += markdown_section(rep.design.fits, rep.design.cases, cfg)
        if outlet is OPENINGS:
            out += ["For a barrier given by its openings the S/D of this section is the "
                    "narrowest opening's width over D, the width that clogs first; the "
                    "per-opening verdicts are under *Per opening*.", ""]
    out += ["## Skipped and flagged cases", ""]
    if skipped.empty and not flagged:
        out.append("None.")
    for _, r in skipped.iterrows():
        out.append(f"- **{r['case']}** skipped: state `{r['state']}`"
                   + (f", {r['flags']}" if r["flags"] else ""))
    for cid, r in flagged:
        out.append(f"- **{cid}** flagged: {'; '.join(r.flags)}")
    notes = [f"- {cid}: {'; '.join(r.flags)}" for cid, r in rep.results.items()
             if r.ok and r.flags and not r.problems]
    if notes:
        out += ["", "Notes:", ""] + notes
    out += [""] + [f"- {n}" for n in rep.notes]
    if rep.figures:
        out += ["", "## Figures", ""]
        for title, paths in rep.figures.items():
            rel = paths[0].relative_to(root).as_posix()
            svg = paths[1].relative_to(root).as_posix() if len(paths) > 1 else None
            out += [f"### {title}", "", f"![{title}]({rel})", ""]
            if svg:
                out += [f"SVG: [{svg}]({svg})", ""]
    if rep.pictures is not None:
        from slitflow.render.report import markdown_section as pictures_section
        out += pictures_section(rep.pictures, root, rep.archive)
    out += ["## Settings", "", "```", json.dumps(cfg.to_dict(), indent=1), "```", ""]
    return "\n".join(out)


def barrier_section(rep: ReportResult, per_opening: list[dict]) -> list[str]:
    """The barrier by its openings (count, sizes, summed width, open area ratio) and what its
    closed reference is."""
    cid, first = next((c, r) for c, r in rep.results.items() if r.openings)
    rows = [o for o in per_opening if o["case"] == cid]
    text = barrier_words(rows, float(first.row.get("open_area_ratio", np.nan)))
    return ["## Barrier", "", f"A barrier given by its openings: {text}. Its closed reference "
            "(F0) is the same barrier with its openings shut, at the same place and of the same "
            "thickness (a CAD mesh: the same mesh with a lid over each opening).", ""]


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


def _io_hooks(case_dir: Path, *, h5: bool, vtk: bool) -> list[str]:
    """Per-case data files: case.h5 and the ParaView series. Returns flag strings (a corrupt
    dump found by the parser, or a writer that failed: one case's data file must not stop the
    report)."""
    from slitflow.io.h5 import write_case_h5
    from slitflow.io.vtk import write_case_pvd

    flags = []
    if h5:
        try:
            s = write_case_h5(case_dir)
            if s.flagged:
                flags.append(f"case.h5: {len(s.errors)} corrupt source(s)")
        except Exception as exc:
            flags.append(f"case.h5 not written: {exc}")
    if vtk:
        try:
            write_case_pvd(case_dir)
        except Exception as exc:
            flags.append(f"ParaView files not written: {exc}")
    return flags


def pooled_replicates(df: pd.DataFrame, pool: Sequence[str | Path], cfg: MetricsConfig
                      ) -> tuple[pd.DataFrame, list[str]]:
    """The finished cases of the studies or archives ``pool`` that are replicates of a case of
    ``df`` (same slope, S/r, slit count and spacing, closed, model and rolling) with a packing
    seed ``df`` does not have, and one note per pooled source.

    Why: replicates are often run as a study of their own (new seeds only) beside the study
    that holds the first seed; the clogging probability needs all of them together.
    """
    done = df[df["state"] == "done"]
    keys = set(zip(replicate_keys(done), done["seed"], strict=True))
    groups = {k for k, _ in keys}
    frames, notes = [], []
    for src in pool:
        other, _ = compute_study(Path(src), cfg)
        other = other[other["state"] == "done"]
        take = [k in groups and (k, s) not in keys
                for k, s in zip(replicate_keys(other), other["seed"], strict=True)]
        chosen = other[take].assign(source=Path(src).resolve().name)
        frames.append(chosen)
        notes.append(f"Replicates pooled from {src}: {len(chosen)} finished case(s) "
                     f"({', '.join(chosen['case']) or 'none'}) share a slope, S/r, slit count "
                     f"and spacing, closed, model and rolling with a case of this study and "
                     f"have another seed.")
    pooled = pd.concat(frames, ignore_index=True) if frames else df.iloc[0:0]
    return pooled, notes


def build_report(study_dir: str | Path, cfg: MetricsConfig = DEFAULT, *, figures: bool = True,
                 h5: bool = True, vtk: bool = True, progress=None,
                 out: str | Path | None = None,
                 pool: Sequence[str | Path] = (),
                 baseline: str | Path | None = None,
                 pictures: bool = True) -> ReportResult:
    """Compute every metric of a study (or an archive) and write the report files into ``out``
    (default: the study folder). From an archive the per-case ``case.h5`` and ParaView files
    are not written (their dumps are not archived); everything else is the same. The finished
    cases of the studies or archives ``pool`` that are further replicates of this study's cases
    join the replicate statistics (``replicates.csv``) only (:func:`pooled_replicates`).
    With a ``baseline`` study or archive, each case is set beside the baseline's case of the
    same open width (``comparison.csv``, :func:`~slitflow.metrics.baseline.baseline_comparison`)
    and a slope without a closed barrier of its own takes F0 from the baseline's.
    ``pictures``: rendered 3-D pictures of every finished case (:mod:`slitflow.render.report`),
    drawn in a second process while the figures are made, skipped with a note where there is
    no GL context."""
    from slitflow.archive.layout import is_archive

    root = Path(study_dir)
    dest = Path(out) if out is not None else root
    dest.mkdir(parents=True, exist_ok=True)
    archive = is_archive(root)
    df, results = compute_study(root, cfg, progress=progress)
    notes: list[str] = []
    if archive:
        notes.append("Source is an archive (docs/archive.md): per-case case.h5 and ParaView "
                     "files are not written from it; the tables and figures are.")
    else:
        dirs = {c["id"]: c.get("dir", c["id"]) for c in load_manifest(root)["cases"]}
        for cid, res in results.items():
            if res.ok:
                extra = _io_hooks(root / dirs.get(cid, cid), h5=h5, vtk=vtk)
                res.flags.extend(extra)
                if extra:
                    i = df.index[df["case"] == cid][0]
                    df.at[i, "flags"] = "; ".join(res.flags)
    comparison = None
    if baseline is not None:
        base, _ = compute_study(Path(baseline), cfg)
        borrowed = fill_f0(df, base)
        if borrowed:
            notes.append(f"F0 of {len(borrowed)} case(s) from the closed barriers of {baseline} "
                         "(this study has none at their slope).")
        comparison = baseline_comparison(df, base)
        notes.append(f"Baseline {baseline}: {len(comparison)} case(s) paired by slope, model, "
                     "rolling, packing seed and open width.")
    pooled, pool_notes = pooled_replicates(df, pool, cfg)
    notes += pool_notes
    everything = pd.concat([df.assign(source=root.resolve().name), pooled], ignore_index=True)
    summary = replicate_summary(everything, cfg)
    design = design_table(everything, cfg)
    per_class = class_table(results)
    rep = ReportResult(root, df, summary, results, notes=notes, out=dest, archive=archive,
                       comparison=comparison, design=design, classes=per_class)
    atomic_write_text(dest / "metrics.csv", df.to_csv(index=False))
    if comparison is not None:
        atomic_write_text(dest / "comparison.csv", comparison.to_csv(index=False))
    atomic_write_text(dest / "replicates.csv", summary.to_csv(index=False))
    if not per_class.empty:
        atomic_write_text(dest / "classes.csv", per_class.to_csv(index=False))
    atomic_write_text(dest / "design.csv", design.csv.to_csv(index=False))
    drawing = None
    if pictures:
        from slitflow.render.report import PicturesInBackground
        dirs = None if archive else {c["id"]: c.get("dir", c["id"])
                                     for c in load_manifest(root)["cases"]}
        drawing = PicturesInBackground(root, df, dest, archive=archive, dirs=dirs)
    try:
        write_metrics_h5(dest / "metrics.h5", df, summary, results, cfg)
        if figures:
            from slitflow.report.design_figures import design_figures
            from slitflow.report.figures import all_figures
            from slitflow.report.sweep_figures import sweep_figures
            figs = all_figures(df, results, summary, dest / "figures", comparison)
            figs.update(design_figures(everything, design, cfg.confidence, dest / "figures"))
            sweeps = sweep_figures(summary, dest / "figures",  # before the per-case ones
                                   outlet_of(df))
            per_case = {k: v for k, v in figs.items() if k.startswith("Case ")}
            rep.figures = {k: v for k, v in figs.items() if k not in per_case} | sweeps | per_case
    except BaseException:
        if drawing is not None:
            drawing.cancel()
        raise
    if drawing is not None:
        rep.pictures = drawing.result()
    md = render_markdown(rep, cfg)
    atomic_write_text(dest / "report.md", md)
    atomic_write_text(dest / "report.html", markdown_to_html(md, f"slitflow report {root.name}"))
    return rep
