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
