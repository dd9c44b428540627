"""The contact sheet's columns (slitflow.render.sheet.tiles_of): each finished case's oblique
end picture, headed by its outlet, the closed barrier after the open ones and a barrier-less
companion last, headed in words (the pictures' font has no dash for a NaN width)."""

from __future__ import annotations

import math
from types import SimpleNamespace

from slitflow.render.sheet import tiles_of


def _picture(case_id: str, view: str = "oblique", moment: str = "end"):
    return SimpleNamespace(case_id=case_id, view=view, moment=SimpleNamespace(name=moment),
                           path=f"{case_id}.png")


def _row(case: str, closed: bool, slit_over_r: float, free: bool = False) -> dict:
    return {"case": case, "slope": 30.0, "closed": closed, "slit_over_r": slit_over_r,
            "free_field": free}


def test_columns_open_then_closed_then_the_companion():
    rows = {"free": _row("free", False, math.nan, free=True),
            "closed": _row("closed", True, 0.0),
            "S10": _row("S10", False, 10.0),
            "S6": _row("S6", False, 6.0)}
    pictures = [_picture(c) for c in rows] + [_picture("S6", view="slit")]
    tiles = sorted(tiles_of(pictures, rows), key=lambda t: t.column)
    assert [t.case_id for t in tiles] == ["S6", "S10", "closed", "free"]
    assert [t.label for t in tiles] == ["S/r = 6", "S/r = 10", "closed", "no barrier"]


def test_a_swept_field_makes_rows_in_numeric_order():
    """Inlet Fr 1.5, 10 and 2 with two outlets: three rows ordered 1.5, 2, 10 (not as text),
    two columns, each row labelled with its slope and value."""
    rows = {}
    for fr in (1.5, 10.0, 2.0):
        for case, closed, sr in ((f"S6_{fr}", False, 6.0), (f"closed_{fr}", True, 0.0)):
            rows[case] = {**_row(case, closed, sr), "release.froude": fr}
    tiles = tiles_of([_picture(c) for c in rows], rows)
    assert len({t.column for t in tiles}) == 2
    order = sorted({(t.row, tuple(t.row_lines())) for t in tiles})
    assert [lines for _, lines in order] == [("slope 30°", "froude = 1.5"),
                                             ("slope 30°", "froude = 2"),
                                             ("slope 30°", "froude = 10")]


def test_the_sheet_is_a_grid_of_outlet_by_value(tmp_path):
    """Two outlets by three values: a sheet two tiles wide and three tall, each tile where its
    row and column say (a tile's colour marks it)."""
    import numpy as np
    from PIL import Image

    from slitflow.render.sheet import HEADER, Tile, contact_sheet

    tiles = []
    for i, fr in enumerate((1.0, 2.0, 4.0)):
        for j, closed in enumerate((False, True)):
            im = np.zeros((100, 320, 3), np.uint8)
            im[..., 0], im[..., 1] = 40 + 100 * j, 40 + 70 * i
            tiles.append(Tile(f"c{i}{j}", 30.0, (int(closed), 0.0), "closed" if closed
                              else "S/r = 6", im, (fr,), f"froude = {fr:g}"))
    path, crowded = contact_sheet(tiles, tmp_path / "sheet.png", "grid")
    sheet = np.asarray(Image.open(path).convert("RGB")).astype(int)
    assert crowded == 0 and sheet.shape[0] == 2 * HEADER + 3 * 100
    left = sheet.shape[1] - 2 * 320
    for i in range(3):
        for j in range(2):
            px = sheet[2 * HEADER + 100 * i + 50, left + 320 * j + 160]
            assert abs(px[0] - (40 + 100 * j)) < 8 and abs(px[1] - (40 + 70 * i)) < 8
