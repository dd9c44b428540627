"""The report's pictures: drawn into ``pictures/`` of the report folder, and the Pictures
section of report.md.

Without a GL context the report still completes: the section says once that the pictures
were skipped and why (:func:`slitflow.render.gl.probe`), and ``slitflow report`` prints it once.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from slitflow.folders import STUDY_FILES
from slitflow.render.study import COLOURING_WORDS, StudyPictures

__all__ = ["PicturesInBackground", "markdown_section", "report_pictures"]

FOLDER = STUDY_FILES["pictures"]
SHEET = "contact_sheet.png"


def _moment_times(row) -> tuple[float, float, float]:
    """(t0, t of F_max^N, end of the run) [s] of a metrics row."""
    t0, lag = float(row.get("t0", math.nan)), float(row.get("t_lag", math.nan))
    return t0, t0 + lag, float(row.get("t_end", math.nan))


def report_pictures(root: Path, df: pd.DataFrame, dest: Path, *, archive: bool,
                    dirs: dict[str, str] | None = None) -> StudyPictures:
    """The pictures of the finished cases of ``df`` (the report's metrics) under
    ``dest/pictures``; the moments are the metrics' t0 and t(F_max^N)."""
    from slitflow.render import gl
    from slitflow.render.sheet import contact_sheet, tiles_of
    from slitflow.render.study import render_sources, study_sources

    why = gl.probe()
    if why is not None:
        return StudyPictures(skipped=why)
    done = df[df["state"] == "done"]
    rows = {r["case"]: r for _, r in done.iterrows()}
    notes: list[str] = []
    cases = [(cid, (dirs or {}).get(cid, cid)) for cid in rows]
    sources = study_sources(root, cases, archive, notes)
    times = {cid: _moment_times(r) for cid, r in rows.items()}
    out = dest / FOLDER
    res = render_sources(sources, out, times=times)
    res.notes = notes + res.notes
    ends = [p for p in res.pictures if p.moment.name == "end"]
    colour = COLOURING_WORDS[ends[0].colouring] if ends else "speed"
    made = contact_sheet(tiles_of(res.pictures, rows, res.tiles), out / SHEET,
                         f"final deposits: oblique view, coloured by {colour}", res.deposit)
    res.tiles = {}  # in memory for the sheet only, not sent back to the report
    if made is not None:
        res.sheet = made[0]
        if made[1]:
            res.notes.append(f"contact sheet: {made[1]} case(s) share a slope, outlet and "
                             "swept-field value with an earlier case (replicates); each cell "
                             "shows the first in study order")
    return res


def _draw_into(conn, args, kw) -> None:
    """The picture process: :func:`report_pictures`, its result (or its error) sent back.
    The parent has found a GL context, so the child does not probe again."""
    from slitflow.render import gl

    gl.assume(None)
    try:
        conn.send(("ok", report_pictures(*args, **kw)))
    except Exception as exc:  # noqa: BLE001 - any failure is reported to the parent
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


class PicturesInBackground:
    """:func:`report_pictures` in a separate process, so that the pictures are drawn on the
    second core while the report makes its figures and tables on the first (the pictures
    read only the archive or the case folders and the metrics table, which is passed in).

    ``result()`` waits for the pictures. Where the process cannot be started, the pictures
    are drawn in this process instead; where it fails (an error, or a crash of the GL driver,
    which would take this process down too), the report says the pictures were skipped and
    why. ``cancel()`` stops the process (the report failed before it needed the pictures).
    """

    def __init__(self, root: Path, df: pd.DataFrame, dest: Path, *, archive: bool,
                 dirs: dict[str, str] | None = None):
        import multiprocessing

        from slitflow.render import gl

        self._args = (root, df, dest)
        self._kw = dict(archive=archive, dirs=dirs)
        self._proc = None
        self._conn = None
        self._skipped = gl.probe()
        if self._skipped is not None:
            return
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_draw_into, args=(child, self._args, self._kw),
                                 name="slitflow-pictures", daemon=True)
        try:
            self._proc.start()
        except (OSError, RuntimeError):
            self._proc = None
        finally:
            child.close()

    def cancel(self) -> None:
        if self._proc is not None and self._proc.is_alive():
            self._proc.terminate()
        self._join()

    def _join(self) -> None:
        if self._proc is not None:
            self._proc.join()
            self._proc = None
        if self._conn is not None:
            self._conn.close()

    def result(self) -> StudyPictures:
        if self._skipped is not None:
            return StudyPictures(skipped=self._skipped)
        if self._proc is None:
            self._join()
            res = report_pictures(*self._args, **self._kw)
            res.notes.insert(0, "the picture process could not start; the pictures were "
                                "drawn in the report's own process")
            return res
        try:
            status, value = self._conn.recv()
        except (EOFError, OSError):
            self._proc.join(5)
            status, value = "error", (f"the picture process died (exit code "
                                      f"{self._proc.exitcode})")
        self._join()
        if status == "ok":
            return value
        return StudyPictures(skipped=f"drawing failed: {value}")


def markdown_section(pics: StudyPictures | None, root: Path, archive: bool) -> list[str]:
    """The Pictures section of report.md (relative links)."""
    if pics is None:
        return []
    out = ["## Pictures", ""]
    if pics.skipped:
        return out + [f"Pictures skipped: {pics.skipped}.", ""]
    if not pics.pictures:
        return out + ["No finished case has a frame to draw.", ""]
    source = ("From an archive only the last frame exists (the archive keeps it, not the "
              "dumps): each case shows its final deposit." if archive else
              "Each case at the first arrival, at the peak load (the dump frame nearest to "
              "t0 and to t(F_max^N) of the metrics; dumps are written every "
              "`output.dump_interval`) and at the end.")
    deposit = {p.colouring for p in pics.pictures if p.moment.name == "end"}
    words = " or ".join(sorted(COLOURING_WORDS[c] for c in deposit if c != "speed")) or "speed"
    out += ["Rendered off-screen with VTK (docs/pictures.md). Grains are spheres of their "
            "radius, the moving frames coloured by speed (the same scale, 0 to "
            f"{pics.speed_max:g} m/s, for every case), the end of each run, a deposit at rest, "
            f"by {words} (one scale for the study too), the barrier translucent, the channel in "
            "its own frame (x down the slope, z normal to the bed); the fixed grains of a "
            "rough bed are not drawn. The same two cameras for every case of the study: an "
            "oblique view from upstream, and a view through the slit from downstream (only "
            "the grains within 4 grain diameters upstream of the barrier and in the slit). "
            + source, ""]
    if pics.sheet is not None:
        rel = pics.sheet.relative_to(root).as_posix()
        out += ["### Contact sheet: final deposits by slope and outlet", "",
                f"![contact sheet]({rel})", ""]
    for cid in dict.fromkeys(p.case_id for p in pics.pictures):
        out += [f"### {cid}", ""]
        mine = pics.of_case(cid)
        out.append(" ".join(f"![{p.caption}]({p.path.relative_to(root).as_posix()})"
                            for p in mine))
        out += [""] + [f"- {p.view}: {p.moment.caption()}, coloured by "
                       f"{COLOURING_WORDS[p.colouring]}" for p in mine] + [""]
    if pics.notes:
        out += ["Notes on the pictures:", ""] + [f"- {n}" for n in pics.notes] + [""]
    return out
