"""Build a study's report: metrics.csv, replicates.csv, metrics.h5, figures, report.md/html
(and comparison.csv against a baseline study). The Markdown itself is
:mod:`slitflow.report.markdown`, a function per section.

Everything is written atomically (:mod:`slitflow.atomic`: a temporary file in the same folder,
then :func:`os.replace`), so a reader never sees half a file even if the report is interrupted.
A case that has not finished is listed as skipped; a case with corrupt output is listed as
flagged; neither stops the report.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from slitflow.atomic import atomic_write_text
from slitflow.folders import StudyFolder
from slitflow.io.h5.metrics import write_metrics_h5
from slitflow.metrics.baseline import baseline_comparison
from slitflow.metrics.case import CaseResult
from slitflow.metrics.classes import class_table
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.study import (
    compute_study,
    fill_f0,
    replicate_keys,
    replicate_summary,
)
from slitflow.report.design import DesignTables, design_table
from slitflow.report.language import outlet_of
from slitflow.report.markdown import markdown_to_html, render_markdown


@dataclass
class ReportResult:
    """What :func:`build_report` computed and wrote: the metrics and replicate tables, each
    case's result, the baseline comparison, the design tables, the per-class table, the
    figures and pictures, and the notes; ``out`` is where the files went."""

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
    fields: list = field(default_factory=list)  # report.fields_section.FieldsCase per case

    def __post_init__(self):
        self.out = self.study_dir if self.out is None else self.out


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
    """Compute every metric of a study (or an archive) and write the report files.

    Parameters
    ----------
    study_dir : path
        A run study folder or an archive.
    cfg : MetricsConfig
        The metric settings (``slitflow report``'s options, ``docs/metrics.md``).
    figures, h5, vtk, pictures : bool
        Draw the figures; write each case's ``case.h5`` and ParaView files (not from an
        archive: its dumps are not archived); render the 3-D pictures of every finished case
        (:mod:`slitflow.render.report`, in a second process while the figures are made;
        skipped with a note where there is no GL context).
    progress : callable, optional
        Called with each case id as its metrics are computed.
    out : path, optional
        Where the report files go (default: the study folder).
    pool : sequence of path
        Studies or archives whose finished cases that are further replicates of this study's
        cases join the replicate statistics (``replicates.csv``) and the design table only
        (:func:`pooled_replicates`).
    baseline : path, optional
        A study or archive each case is set beside, by open width (``comparison.csv``,
        :func:`~slitflow.metrics.baseline.baseline_comparison`); a slope without a closed
        barrier of its own takes F0 from the baseline's.

    Returns
    -------
    ReportResult
        The tables, results, figures and pictures the files were written from.

    Notes
    -----
    The steps: the metrics, each case's data files, the baseline, the pooled replicates, the
    tables (every file written atomically, so a reader never sees half a file even if the
    report is interrupted), metrics.h5 and the figures (the pictures drawn meanwhile), then
    report.md and report.html. A case that has not finished is listed as skipped, a case with
    corrupt output as flagged; neither stops the report.

    Examples
    --------
    >>> rep = build_report("docs/reproduction/paper", out="/tmp/r")  # doctest: +SKIP
    """
    from slitflow.archive.layout import is_archive

    root = Path(study_dir)
    dest = Path(out) if out is not None else root
    dest.mkdir(parents=True, exist_ok=True)
    archive = is_archive(root)
    df, results = compute_study(root, cfg, progress=progress)
    notes = _case_files(root, df, results, archive, h5=h5, vtk=vtk)
    comparison = _against_baseline(df, baseline, cfg, notes)
    pooled, pool_notes = pooled_replicates(df, pool, cfg)
    notes += pool_notes
    everything = pd.concat([df.assign(source=root.resolve().name), pooled], ignore_index=True)
    rep = ReportResult(root, df, replicate_summary(everything, cfg), results, notes=notes,
                       out=dest, archive=archive, comparison=comparison,
                       design=design_table(everything, cfg), classes=class_table(results))
    _write_tables(rep, dest)
    drawing = None
    if pictures:
        from slitflow.render.report import PicturesInBackground
        dirs = None if archive else StudyFolder(root).case_dir_names()
        drawing = PicturesInBackground(root, df, dest, archive=archive, dirs=dirs)
    try:
        write_metrics_h5(dest / "metrics.h5", df, rep.summary, results, cfg)
        if figures:
            rep.figures = _draw_figures(rep, everything, cfg, dest / "figures")
            rep.fields = _fields(rep, dest / "figures")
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


def _case_files(root: Path, df: pd.DataFrame, results: dict[str, CaseResult], archive: bool,
                *, h5: bool, vtk: bool) -> list[str]:
    """Each finished case's ``case.h5`` and ParaView files (a run folder only), their flags
    added to its row; returns the report's notes so far."""
    if archive:
        return ["Source is an archive (docs/archive.md): per-case case.h5 and ParaView "
                "files are not written from it; the tables and figures are."]
    folders = StudyFolder(root).folders_by_id()
    for cid, res in results.items():
        if res.ok:
            extra = _io_hooks(folders[cid].path, h5=h5, vtk=vtk)
            res.flags.extend(extra)
            if extra:
                i = df.index[df["case"] == cid][0]
                df.at[i, "flags"] = "; ".join(res.flags)
    return []


def _against_baseline(df: pd.DataFrame, baseline: str | Path | None, cfg: MetricsConfig,
                      notes: list[str]) -> pd.DataFrame | None:
    """``comparison.csv`` against ``baseline`` (None without one), and F0 borrowed from its
    closed barriers for the slopes that have none here; notes say both."""
    if baseline is None:
        return None
    base, _ = compute_study(Path(baseline), cfg)
    borrowed = fill_f0(df, base)
    if borrowed:
        notes.append(f"F0 of {len(borrowed)} case(s) from the closed barriers of {baseline} "
                     "(this study has none at their slope).")
    comparison = baseline_comparison(df, base)
    notes.append(f"Baseline {baseline}: {len(comparison)} case(s) paired by slope, model, "
                 "rolling, packing seed and open width.")
    return comparison


def _write_tables(rep: ReportResult, dest: Path) -> None:
    """metrics.csv, comparison.csv (with a baseline), replicates.csv, classes.csv (graded
    studies) and design.csv."""
    atomic_write_text(dest / "metrics.csv", rep.metrics.to_csv(index=False))
    if rep.comparison is not None:
        atomic_write_text(dest / "comparison.csv", rep.comparison.to_csv(index=False))
    atomic_write_text(dest / "replicates.csv", rep.summary.to_csv(index=False))
    if rep.classes is not None and not rep.classes.empty:
        atomic_write_text(dest / "classes.csv", rep.classes.to_csv(index=False))
    atomic_write_text(dest / "design.csv", rep.design.csv.to_csv(index=False))


def _fields(rep: ReportResult, folder: Path) -> list:
    """The Fields section's records and figures (:mod:`slitflow.report.fields_section`)."""
    from slitflow.report.fields_section import fields_figures, find_field_files

    dirs = None if rep.archive else {cid: f.path for cid, f in
                                     StudyFolder(rep.study_dir).folders_by_id().items()}
    files = find_field_files(rep.study_dir, dirs)
    cases = set(rep.metrics["case"])
    files = {cid: p for cid, p in files.items() if cid in cases}
    return fields_figures(files, rep.metrics, folder)[0] if files else []


def _draw_figures(rep: ReportResult, everything: pd.DataFrame, cfg: MetricsConfig,
                  folder: Path) -> dict[str, list[Path]]:
    """Every figure, by title, in report order: the study's, the design's, the swept
    fields', then the per-case ones."""
    from slitflow.report.design_figures import design_figures
    from slitflow.report.figures import all_figures
    from slitflow.report.sweep_figures import sweep_figures

    figs = all_figures(rep.metrics, rep.results, rep.summary, folder, rep.comparison)
    figs.update(design_figures(everything, rep.design, cfg.confidence, folder))
    sweeps = sweep_figures(rep.summary, folder, outlet_of(rep.metrics))  # before the per-case
    per_case = {k: v for k, v in figs.items() if k.startswith("Case ")}
    return {k: v for k, v in figs.items() if k not in per_case} | sweeps | per_case
