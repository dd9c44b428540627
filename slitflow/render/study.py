"""Every picture of a study (or an archive), with one painter, one set of cameras and one
speed scale for all its cases; used by ``slitflow report`` (the Pictures section) and by
``slitflow render``.

Per case: the oblique view at the first arrival, the peak load and the end, and the view
through the slit at the end; the moving frames coloured by speed, the end (a deposit) by size
class or height (:func:`deposit_colouring`), on one scale for the study. From an archive only
the end exists (the archive keeps the last frame, not the dumps), so an archived case gets the
two views of its last frame. The contact
sheet (:mod:`slitflow.render.sheet`) tiles the oblique pictures of the end.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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
    colouring: str = "speed"

    @property
    def caption(self) -> str:
        return (f"{self.case_id}: {VIEWS[self.view]}, {self.moment.caption()}, coloured by "
                f"{COLOURING_WORDS[self.colouring]}")


#: What a caption says the grains are coloured by.
COLOURING_WORDS = {"speed": "speed", "height": "height above the floor",
                   "class": "size class"}


def deposit_colouring(scene) -> str:
    """How a deposit (the end of a run) is coloured: by size class for a grain-size
    distribution, else by height; speed, which is near zero everywhere at rest, is for the
    moving frames."""
    return "class" if scene.n_types > 1 else "height"


@dataclass
class StudyPictures:
    pictures: list[Picture] = field(default_factory=list)
    sheet: Path | None = None
    speed_max: float = math.nan
    notes: list[str] = field(default_factory=list)
    #: Why no picture was drawn at all (no GL context), else None.
    skipped: str | None = None
    #: The contact sheet's tiles: case id -> the oblique end picture without its colour bar,
    #: scaled to :data:`TILE_WIDTH` (kept in memory only, for :mod:`slitflow.render.sheet`).
    tiles: dict = field(default_factory=dict)
    #: The deposits' colouring and its range (the contact sheet's one colour bar).
    deposit: tuple | None = None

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
                   slit_view: bool, tiles: dict | None = None,
                   deposit: list | None = None) -> list[Picture]:
    """The pictures of one case. A frame that cannot be read (a damaged dump) or drawn raises,
    and the caller notes the case as without pictures: one damaged case never stops the
    pictures of the others, nor the report."""
    known = (times or {}).get(src.case_id)
    t0, tp = known[:2] if known else series_times(src.series)
    end = known[2] if known and len(known) > 2 else src.end_time
    names = ("end",) if src.archived else moments
    chosen = pick_moments(src.steps, src.scene.timestep, t0, tp, names, end)
    cache: dict[int, dict] = {}
    out = []
    for m in chosen:
        if m.step not in cache:
            cache[m.step] = src.load(m.step)
        cols = cache[m.step]
        views = ["oblique"] + (["slit"] if slit_view and m.name == "end" else [])
        colouring = deposit_colouring(src.scene) if m.name == "end" else "speed"
        for view in views:
            img = painter.draw(src.scene, cols, m.time, view, colouring=colouring,
                               time_text=m.time_text())
            path = write_png(out_dir / _name(src.case_id, m.name, view), img)
            out.append(Picture(src.case_id, view, m, path, colouring))
        if m.name == "end" and tiles is not None:
            tiles[src.case_id] = _tile(painter.draw(src.scene, cols, m.time, "oblique",
                                                    colouring=colouring, bar=False))
            deposit.append((colouring, painter.colour_range, src.scene.n_types))
    return out


#: Width [px] of a contact sheet's tile.
TILE_WIDTH = 320


def _tile(img):
    from PIL import Image

    im = Image.fromarray(img)
    h = int(round(im.height * TILE_WIDTH / im.width))
    return np.asarray(im.resize((TILE_WIDTH, h), Image.Resampling.BOX))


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
    deposits: list = []
    with Painter(cams, size) as painter:
        for src in sources:
            try:
                res.pictures += _case_pictures(painter, src, out_dir, times, moments,
                                               slit_view, res.tiles, deposits)
            except (ValueError, OSError, KeyError, IndexError) as exc:
                res.notes.append(f"{src.case_id}: no pictures ({exc})")
            res.notes += [f"{src.case_id}: {n}" for n in src.scene.notes + src.notes]
            if advance is not None:
                advance(src.case_id)
    if deposits:  # one study, one scale: the classes of the largest grading
        res.deposit = max(deposits, key=lambda d: d[2])[:2]
    return res
