"""The contact sheet of a study: the final deposits side by side, one row per slope and one
column per S/r (the closed barrier last), each tile the oblique picture of a case's last frame.

The tiles are the case pictures scaled down (the same camera and speed scale for all, so the
sheet compares like with like). A cell with several cases (replicates, swept fields) shows the
first of them in the study's order; the caption says so. The sheet is a palette PNG at most
:data:`MAX_WIDTH` pixels wide.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slitflow.render.picture import write_png

__all__ = ["Tile", "contact_sheet"]

MAX_WIDTH = 2000
HEADER = 26  # pixels of the column header row and of the title
ROW_LABEL = 70  # pixels of the row label column


@dataclass(frozen=True)
class Tile:
    case_id: str
    slope: float
    slit_over_r: float  # NaN for the closed barrier
    closed: bool
    image: Path


def _column_key(t: Tile) -> tuple[int, float]:
    return (1, 0.0) if t.closed else (0, t.slit_over_r)


def _column_label(key: tuple[int, float]) -> str:
    return "closed" if key[0] else f"S/r = {key[1]:g}"


def contact_sheet(tiles: Sequence[Tile], path: Path, title: str) -> tuple[Path, int] | None:
    """Write the sheet of ``tiles`` to ``path``; (path, number of cells that held more than one
    case), or None without a tile."""
    from PIL import Image, ImageDraw, ImageFont

    if not tiles:
        return None
    rows = sorted({t.slope for t in tiles})
    cols = sorted({_column_key(t) for t in tiles})
    cells: dict[tuple, Tile] = {}
    crowded = 0
    for t in tiles:
        key = (t.slope, _column_key(t))
        if key in cells:
            crowded += 1
            continue
        cells[key] = t
    first = Image.open(tiles[0].image)
    aspect = first.height / first.width
    tw = min(320, (MAX_WIDTH - ROW_LABEL) // len(cols))
    th = int(round(tw * aspect))
    w, h = ROW_LABEL + tw * len(cols), 2 * HEADER + th * len(rows)
    sheet = Image.new("RGB", (w, h), "white")
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=14)  # Pillow's own font: no θ glyph, so "slope"
    draw.text((6, 5), title, fill="black", font=font)
    for j, c in enumerate(cols):
        draw.text((ROW_LABEL + j * tw + 6, HEADER + 5), _column_label(c), fill="black",
                  font=font)
    for i, s in enumerate(rows):
        draw.text((6, 2 * HEADER + i * th + th // 2 - 8), f"slope {s:g}°", fill="black",
                  font=font)
        for j, c in enumerate(cols):
            t = cells.get((s, c))
            if t is None:
                continue
            im = Image.open(t.image).convert("RGB").resize((tw, th), Image.Resampling.BOX)
            sheet.paste(im, (ROW_LABEL + j * tw, 2 * HEADER + i * th))
    write_png(path, np.asarray(sheet))
    return path, crowded


def tiles_of(pictures, rows: dict[str, dict]) -> list[Tile]:
    """The sheet's tiles: the oblique end picture of each case, with its slope and S/r from
    ``rows`` (case id -> metrics row)."""
    out = []
    for p in pictures:
        r = rows.get(p.case_id)
        if r is None or p.view != "oblique" or p.moment.name != "end":
            continue
        closed = bool(r.get("closed"))
        sr = float(r.get("slit_over_r") or math.nan) if not closed else math.nan
        out.append(Tile(p.case_id, float(r["slope"]), sr, closed, p.path))
    return out
