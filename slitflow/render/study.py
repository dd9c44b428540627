"""Every picture of a study (or an archive), with one painter, one set of cameras and one
speed scale for all its cases; used by ``slitflow report`` (the Pictures section) and by
``slitflow render``.

Per case: the oblique view at the first arrival, the peak load and the end, and the view
through the slit at the end. From an archive only the end exists (the archive keeps the last
frame, not the dumps), so an archived case gets the two views of its last frame. The contact
sheet (:mod:`slitflow.render.sheet`) tiles the oblique pictures of the end.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from slitflow.render.moments import Moment, pick_moments, series_times
from slitflow.render.picture import VIEWS, WINDOW, Painter, write_png
from slitflow.render.sources import FrameSource, archive_source, folder_source

__all__ = ["Picture", "StudyPictures", "render_sources", "study_sources"]


@dataclass(frozen=True)
class Picture:
    case_id: str
    view: str
    moment: Moment
    path: Path

    @property
    def caption(self) -> str:
        return f"{self.case_id}: {VIEWS[self.view]}, {self.moment.caption()}"


@dataclass
class StudyPictures:
    pictures: list[Picture] = field(default_factory=list)
    sheet: Path | None = None
    speed_max: float = math.nan
    notes: list[str] = field(default_factory=list)
    #: Why no picture was drawn at all (no GL context), else None.
    skipped: str | None = None

    def of_case(self, case_id: str) -> list[Picture]:
        return [p for p in self.pictures if p.case_id == case_id]


def study_sources(root: Path, cases: Sequence[tuple[str, str]], archive: bool,
                  notes: list[str]) -> list[FrameSource]:
    """The frame sources of ``cases`` ((id, folder) pairs) of a study folder or archive; a case
    whose files cannot be read is left out with a note."""
    from slitflow.errors import SlitflowError

    out = []
    for cid, folder in cases:
        try:
            src = archive_source(root, cid) if archive else folder_source(root / folder)
        except (SlitflowError, OSError, ValueError, KeyError) as exc:
            notes.append(f"{cid}: no picture ({exc})")
            continue
        if not src.steps:
            notes.append(f"{cid}: no picture (no dump frame)")
            continue
        out.append(src)
    return out


def _name(cid: str, moment: str, view: str) -> str:
    return f"{cid}_{moment}_{view}.png"


def _case_pictures(painter: Painter, src: FrameSource, out_dir: Path, times, moments,
                   slit_view: bool) -> list[Picture]:
    """The pictures of one case. A frame that cannot be read (a damaged dump) or drawn raises,
    and the caller notes the case as without pictures: one damaged case never stops the
    pictures of the others, nor the report."""
    t0, tp = (times or {}).get(src.case_id) or series_times(src.series)
    names = ("end",) if src.archived else moments
    chosen = pick_moments(src.steps, src.scene.timestep, t0, tp, names)
    cache: dict[int, dict] = {}
    out = []
    for m in chosen:
        if m.step not in cache:
            cache[m.step] = src.load(m.step)
        cols = cache[m.step]
        views = ["oblique"] + (["slit"] if slit_view and m.name == "end" else [])
        for view in views:
            img = painter.draw(src.scene, cols, m.time, view)
            path = write_png(out_dir / _name(src.case_id, m.name, view), img)
            out.append(Picture(src.case_id, view, m, path))
    return out


def render_sources(sources: Sequence[FrameSource], out_dir: Path, *,
                   times: dict[str, tuple[float, float]] | None = None,
                   moments: Sequence[str] = ("arrival", "peak", "end"),
                   slit_view: bool = True, size: tuple[int, int] = WINDOW,
                   advance: Callable[[str], None] | None = None) -> StudyPictures:
    """Draw the pictures of ``sources`` into ``out_dir`` with the cameras of all of them.
    ``times``: (t0, t of F_max^N) per case id (the report's metrics); else from each case's
    series. :class:`~slitflow.render.gl.RenderUnavailable` without a GL context."""
    from slitflow.render.camera import study_cameras

    res = StudyPictures()
    if not sources:
        return res
    cams = study_cameras([s.scene for s in sources], size[0] / size[1])
    res.speed_max = cams.speed_max
    with Painter(cams, size) as painter:
        for src in sources:
            try:
                res.pictures += _case_pictures(painter, src, out_dir, times, moments,
                                               slit_view)
            except (ValueError, OSError, KeyError, IndexError) as exc:
                res.notes.append(f"{src.case_id}: no pictures ({exc})")
            res.notes += [f"{src.case_id}: {n}" for n in src.scene.notes + src.notes]
            if advance is not None:
                advance(src.case_id)
    return res
