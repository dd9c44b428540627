"""``slitflow render CASE_OR_STUDY``: the 3-D pictures of a case or a study, or a movie.

Without ``--movie``: the pictures ``slitflow report`` puts in its Pictures section (oblique
view at the first arrival, the peak load and the end, the view through the slit at the end;
the contact sheet for a study) into ``--out`` (default ``<CASE_OR_STUDY>/pictures``). With
``--movie``: an MP4 (``--gif``: an animated GIF) of every dump frame, one grid movie of all
the cases for a study. Without an OpenGL context for off-screen rendering it stops with a
one-line error naming what is missing (exit 2), before writing anything.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from slitflow.errors import SlitflowError


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "render", help="3-D pictures or a movie of a case or a study (off-screen)",
        description="Render the pictures of a case folder, a study folder or an archive "
                    "(docs/pictures.md), or with --movie an MP4/GIF of the dumps.")
    p.add_argument("target", metavar="CASE_OR_STUDY",
                   help="a case folder (holds case.json), a study folder or an archive")
    p.add_argument("--movie", action="store_true",
                   help="a movie of every dump frame (a study: one grid movie of its cases)")
    p.add_argument("--gif", action="store_true", help="the movie as an animated GIF")
    p.add_argument("--out", metavar="PATH", default=None,
                   help="pictures folder (default CASE_OR_STUDY/pictures) or movie file "
                        "(default CASE_OR_STUDY/movie.mp4 or .gif)")
    p.add_argument("--fps", type=float, default=10.0, help="movie frames per second (10)")
    p.add_argument("--view", choices=("oblique", "slit"), default="oblique",
                   help="the camera of the movie (oblique)")
    p.add_argument("--case", action="append", default=[], metavar="ID",
                   help="only this case of a study (repeat)")
    p.set_defaults(func=run)
    return p


def _sources(target: Path, only: list[str], notes: list[str]):
    from slitflow.archive.layout import is_archive
    from slitflow.folders import StudyFolder, load_manifest
    from slitflow.render.sources import folder_source
    from slitflow.render.study import study_sources

    if (target / "case.json").is_file() and not (target / "study.json").is_file():
        return [folder_source(target)], False
    load_manifest(target)  # one-line error when this is neither
    cases = list(StudyFolder(target).case_dir_names().items())
    if only:
        unknown = sorted(set(only) - {c for c, _ in cases})
        if unknown:
            raise SlitflowError(f"{target / 'study.json'}: no case {', '.join(unknown)}")
        cases = [c for c in cases if c[0] in only]
    archive = is_archive(target)
    return study_sources(target, cases, archive, notes), True


def run(args) -> int:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    from slitflow.render import gl

    target = Path(args.target)
    if not target.is_dir():
        raise SlitflowError(f"{target}: no such case or study folder")
    if args.fps <= 0:
        raise SlitflowError("--fps must be positive")
    gl.require()
    notes: list[str] = []
    sources, is_study = _sources(target, args.case, notes)
    if not sources:
        raise SlitflowError(f"{target}: no finished case with a dump frame to draw"
                            + (f" ({'; '.join(notes)})" if notes else ""))
    columns = [BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()]
    with Progress("{task.description}", *columns, transient=True) as bar:
        if args.movie:
            from slitflow.render.movie import write_movie

            ext = ".gif" if args.gif else ".mp4"
            out = Path(args.out) if args.out else target / f"movie{ext}"
            task = bar.add_task("movie", total=None)
            out, n = write_movie(sources, out, fps=args.fps, gif=args.gif, view=args.view,
                                 advance=lambda k, total: bar.update(task, completed=k,
                                                                     total=total))
            what = f"{n} frames of {len(sources)} case(s)"
        else:
            from slitflow.render.sheet import contact_sheet
            from slitflow.render.study import render_sources

            out = Path(args.out) if args.out else target / "pictures"
            task = bar.add_task("pictures", total=len(sources))
            res = render_sources(sources, out, advance=lambda cid: bar.advance(task))
            notes += res.notes
            if is_study:
                rows = _rows(sources)
                from slitflow.render.sheet import tiles_of
                from slitflow.render.study import COLOURING_WORDS
                ends = [p for p in res.pictures if p.moment.name == "end"]
                colour = COLOURING_WORDS[ends[0].colouring] if ends else "speed"
                contact_sheet(tiles_of(res.pictures, rows, res.tiles),
                              out / "contact_sheet.png",
                              f"final deposits: oblique view, coloured by {colour}",
                              res.deposit)
            what = f"{len(res.pictures)} pictures of {len(sources)} case(s)"
    print(f"render: {what} -> {out}")
    for n in notes:
        print(f"  {n}")
    return 0


def _rows(sources) -> dict[str, dict]:
    """Slope, S/r and closed of each case (the contact sheet's rows and columns)."""
    return {s.case_id: {"slope": s.scene.slope, "slit_over_r": s.scene.slit_over_r,
                        "closed": s.scene.closed} for s in sources}
