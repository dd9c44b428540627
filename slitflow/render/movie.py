"""A movie of the dumps: every frame drawn with the study's oblique camera, the time stamp and
the colour bar, written as MP4 (H.264 by the ffmpeg that imageio-ffmpeg ships) or as an
animated GIF (Pillow).

A study becomes one grid movie of its cases: each tile is a case (smaller window), and every
movie frame shows all tiles at the same time, each case's latest dump at or before that time
(a case that has stopped holds its last frame). Frames are streamed to the encoder one at a
time, so memory does not grow with the length of the movie.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from slitflow.errors import SlitflowError
from slitflow.render.sources import FrameSource

__all__ = ["MovieError", "grid_shape", "movie_times", "write_movie"]

#: Largest width of a grid movie [px]; the tiles are scaled to fit.
GRID_WIDTH = 1600


class MovieError(SlitflowError):
    """A movie that cannot be made from what was given (the message says why)."""


def grid_shape(n: int) -> tuple[int, int]:
    """(rows, columns) of a grid of ``n`` tiles, about as wide as 16:9 tiles allow."""
    cols = max(1, math.ceil(math.sqrt(n)))
    return math.ceil(n / cols), cols


def movie_times(sources: Sequence[FrameSource]) -> np.ndarray:
    """The times of a movie's frames: every dump time of any of the cases, in order."""
    t = sorted({round(s.time(step), 9) for s in sources for step in s.steps})
    return np.asarray(t, float)


def _writer(path: Path, fps: float, gif: bool):
    import imageio.v2 as iio

    if gif:
        return iio.get_writer(path, mode="I", duration=1000.0 / fps, loop=0)
    return iio.get_writer(path, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                          quality=7, pixelformat="yuv420p", macro_block_size=2,
                          ffmpeg_log_level="error")


def _even(size: tuple[int, int]) -> tuple[int, int]:
    return size[0] - size[0] % 2, size[1] - size[1] % 2


def write_movie(sources: Sequence[FrameSource], path: Path, *, fps: float = 10.0,
                gif: bool = False, size: tuple[int, int] = (800, 450), view: str = "oblique",
                advance: Callable[[int, int], None] | None = None) -> tuple[Path, int]:
    """Write the movie of ``sources`` (one case, or the tiles of a grid) to ``path``;
    (path, number of frames). ``advance(done, total)`` after each frame."""
    from slitflow.render.camera import study_cameras
    from slitflow.render.picture import Painter

    sources = [s for s in sources if s.steps]
    if not sources:
        raise MovieError(f"{path}: no dump frame to make a movie of")
    if any(s.archived for s in sources):
        raise MovieError("an archive keeps only the last frame of a case; a movie needs the "
                         "dumps of a run folder")
    rows, cols = grid_shape(len(sources))
    if len(sources) > 1:
        tw = min(size[0], GRID_WIDTH // cols)
        size = (tw, int(round(tw * size[1] / size[0])))
    size = _even(size)
    cams = study_cameras([s.scene for s in sources], size[0] / size[1])
    times = movie_times(sources)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    shown: dict[str, tuple[int, np.ndarray]] = {}
    try:
        with Painter(cams, size) as painter, _writer(tmp, fps, gif) as out:
            for k, t in enumerate(times):
                canvas = np.full((rows * size[1], cols * size[0], 3), 255, np.uint8)
                for i, src in enumerate(sources):
                    steps = [s for s in src.steps if src.time(s) <= t + 1e-9]
                    step = steps[-1] if steps else src.steps[0]
                    if src.case_id not in shown or shown[src.case_id][0] != step:
                        img = painter.draw(src.scene, src.load(step), src.time(step), view)
                        shown[src.case_id] = (step, img)
                    r, c = divmod(i, cols)
                    canvas[r * size[1]:(r + 1) * size[1],
                           c * size[0]:(c + 1) * size[0]] = shown[src.case_id][1]
                out.append_data(canvas)
                if advance is not None:
                    advance(k + 1, len(times))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path, len(times)
