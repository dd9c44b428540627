"""The contact sheet of a study: the final deposits side by side, one row per slope and value
of the swept fields and one column per outlet (the closed barrier after the open ones, a
barrier-less companion last), each tile the oblique picture of a case's last frame.

The tiles are the case pictures scaled down (the same camera and colour scale for all, so the
sheet compares like with like), cut before their colour bar, which the sheet shows once. A
cell with several cases (replicates) shows the first of them in the study's order; the caption
says so. The sheet is a palette PNG at most :data:`MAX_WIDTH` pixels wide.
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
    column: tuple  # sort key of the column: the closed barrier last
    label: str  # the column's header: the outlet
    image: object  # the picture: a PNG path, or an (h, w, 3) array (a tile without its bar)
    row: tuple = ()  # sort key of the row within its slope: the swept-field values
    row_label: str = ""  # the row's label below the slope's, one line per swept field

    def row_lines(self) -> list[str]:
        """The row's label: the slope, then each swept field on its own line."""
        return [f"slope {self.slope:g}°"] + [x for x in self.row_label.split("\n") if x]


BAR_WIDTH = 110  # pixels of the sheet's colour bar column


def _open(image):
    from PIL import Image

    if isinstance(image, np.ndarray):
        return Image.fromarray(np.ascontiguousarray(image[..., :3], np.uint8), "RGB")
    return Image.open(image).convert("RGB")


def colour_bar(colouring: str, span: tuple[float, float], height: int):
    """The colour bar of a sheet as a picture: the colour map of ``colouring``
    (:data:`slitflow.render.picture.COLOURINGS`) over ``span``, its title and labels, as the
    pictures draw it (classes: one patch per class)."""
    import matplotlib
    from PIL import Image, ImageDraw, ImageFont

    from slitflow.render.picture import COLOURINGS

    _, title, cmap = COLOURINGS[colouring]
    lo, hi = span
    im = Image.new("RGB", (BAR_WIDTH, height), "white")
    draw = ImageDraw.Draw(im)
    font = ImageFont.load_default(size=12)
    top, bottom, x0, x1 = 40, height - 12, 10, 34
    draw.text((4, 6), title.replace(" (", "\n("), fill="black", font=font)
    if colouring == "class":
        n = max(1, int(round(hi - lo)))
        colours = matplotlib.colormaps[cmap].resampled(n)
        step = (bottom - top) / n
        for k in range(n):
            y1 = bottom - k * step
            rgb = tuple(int(255 * c) for c in colours(k)[:3])
            draw.rectangle((x0, y1 - step, x1, y1), fill=rgb)
            draw.text((x1 + 6, y1 - step / 2 - 7), str(k + 1), fill="black", font=font)
        return im
    colours = matplotlib.colormaps[cmap]
    for y in range(top, bottom + 1):
        rgb = tuple(int(255 * c) for c in colours((bottom - y) / max(1, bottom - top))[:3])
        draw.line((x0, y, x1, y), fill=rgb)
    for k in range(5):
        y = bottom - k * (bottom - top) / 4
        draw.text((x1 + 6, y - 7), f"{lo + k * (hi - lo) / 4:.3g}", fill="black", font=font)
    return im


def contact_sheet(tiles: Sequence[Tile], path: Path, title: str,
                  bar: tuple[str, tuple[float, float]] | None = None
                  ) -> tuple[Path, int] | None:
    """Write the sheet of ``tiles`` to ``path``, with one colour ``bar`` (colouring, range) at
    its right for all of them; (path, number of cells that held more than one case), or None
    without a tile."""
    from PIL import Image, ImageDraw, ImageFont

    if not tiles:
        return None
    rows = sorted({((t.slope, t.row), tuple(t.row_lines())) for t in tiles})
    cols = sorted({(t.column, t.label) for t in tiles})
    cells: dict[tuple, Tile] = {}
    crowded = 0
    for t in tiles:
        key = ((t.slope, t.row), t.column)
        if key in cells:
            crowded += 1
            continue
        cells[key] = t
    font = ImageFont.load_default(size=14)  # Pillow's own font: no θ glyph, so "slope"
    small = ImageFont.load_default(size=11)
    label_w = max([ROW_LABEL] + [int(font.getlength(line)) + 12 for _, lines in rows
                                 for line in lines])
    first = _open(tiles[0].image)
    aspect = first.height / first.width
    bar_w = BAR_WIDTH if bar is not None else 0
    tw = min(320, (MAX_WIDTH - label_w - bar_w) // len(cols))
    th = max(int(round(tw * aspect)), 18 * max(len(lines) for _, lines in rows))
    w, h = label_w + tw * len(cols) + bar_w, 2 * HEADER + th * len(rows)
    sheet = Image.new("RGB", (w, h), "white")
    draw = ImageDraw.Draw(sheet)
    draw.text((6, 5), title, fill="black", font=font)
    for j, (_, label) in enumerate(cols):
        draw.text((label_w + j * tw + 6, HEADER + 5), label, fill="black",
                  font=font if len(label) * 8 < tw else small)
    for i, (row, lines) in enumerate(rows):
        top = 2 * HEADER + i * th + th // 2 - 9 * len(lines)
        draw.multiline_text((6, top), "\n".join(lines), fill="black", font=font, spacing=4)
        for j, (c, _) in enumerate(cols):
            t = cells.get((row, c))
            if t is None:
                continue
            im = _open(t.image).resize((tw, int(round(tw * aspect))), Image.Resampling.BOX)
            sheet.paste(im, (label_w + j * tw, 2 * HEADER + i * th))
    if bar is not None:
        sheet.paste(colour_bar(bar[0], bar[1], min(h - 2 * HEADER, 360)),
                    (w - bar_w, 2 * HEADER))
    write_png(path, np.asarray(sheet))
    return path, crowded


def _sortable(value) -> tuple:
    """A swept value as a sort key: numbers in numeric order, then text."""
    try:
        return (0, float(value), "")
    except (TypeError, ValueError):
        return (1, 0.0, str(value))


def tiles_of(pictures, rows: dict[str, dict], images: dict | None = None) -> list[Tile]:
    """The sheet's tiles: the oblique end picture of each case (or its picture without the
    colour bar from ``images``, case id -> array), in a column per outlet (in the study's
    measure, :mod:`slitflow.report.language`), the closed barrier after the open ones and a
    barrier-less companion last, and a row per slope and value of the swept fields, so that a
    sweep reads as a grid of outlet by value (``rows``: case id -> metrics row)."""
    import pandas as pd

    from slitflow.report.language import outlet_of, value_text

    if not rows:
        return []
    outlet = outlet_of(pd.DataFrame(list(rows.values())))
    out = []
    for p in pictures:
        r = rows.get(p.case_id)
        if r is None or p.view != "oblique" or p.moment.name != "end":
            continue
        closed = bool(r.get("closed"))
        free = str(r.get("free_field")) == "True"  # a barrier-less companion
        axes = [c for c in r.keys() if "." in str(c)]
        value = math.nan if closed or free else float(r.get(outlet.key) or math.nan)
        label = "no barrier" if free else "closed" if closed else outlet.text(value)
        key = (2 if free else int(closed), value if value == value else 0.0)
        row = tuple(_sortable(r[c]) for c in axes)
        row_label = "\n".join(value_text(c, r[c]).split(".", 1)[-1] for c in axes)
        image = (images or {}).get(p.case_id, p.path)
        out.append(Tile(p.case_id, float(r["slope"]), key, label, image, row, row_label))
    return out
