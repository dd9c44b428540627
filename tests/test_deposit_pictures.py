"""A deposit at rest is coloured by what differs in it (the height of each grain, or its size
class for a grain-size distribution), not by a speed that is zero everywhere; a contact sheet
shows one colour bar, not one per tile. Drawn for real (VTK off-screen), checked in pixels."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.test_render import frame, has_gl, synthetic_case  # noqa: F401 (fixture)

#: A heap at rest against the barrier: one column of grains from the bed up.
HEAP = [(1.7, 0.5, 0.05 + 0.1 * k) for k in range(7)]


def _colours(img: np.ndarray, px: np.ndarray) -> np.ndarray:
    return np.asarray([img[int(round(r)), int(round(c))].astype(int) for c, r in px])


def test_a_deposit_at_rest_is_coloured_by_height_and_a_grading_by_class(has_gl):  # noqa: F811
    from slitflow.render.camera import study_cameras
    from slitflow.render.picture import Painter
    from slitflow.render.scene import case_scene

    scene = case_scene(synthetic_case())
    cams = study_cameras([scene], 800 / 450)
    cols = frame(HEAP, [0.05] * len(HEAP), [0.0] * len(HEAP))
    with Painter(cams) as p:
        px = p.project(np.asarray(HEAP), "oblique")
        by_speed = _colours(p.draw(scene, cols, 7.9, "oblique"), px)
        by_height = _colours(p.draw(scene, cols, 7.9, "oblique", colouring="height"), px)
        graded = dict(cols, type=np.array([1, 1, 2, 2, 3, 3, 3]))
        scene.n_types = 3
        by_class = _colours(p.draw(scene, graded, 7.9, "oblique", colouring="class"), px)
    spread = lambda c: np.abs(c - c[0]).max()  # noqa: E731
    assert spread(by_speed) < 25  # at rest: one colour
    assert spread(by_height) > 100  # bed to top: the colour map's range
    # cividis: dark blue at the bed, light yellow at the top, brighter with every grain up
    assert by_height[0][2] > by_height[0][0] and by_height[-1][0] > by_height[-1][2]
    assert all(np.diff(by_height.sum(axis=1)) > 0)
    same = np.abs(by_class[0] - by_class[1]).max(), np.abs(by_class[4] - by_class[6]).max()
    assert max(same) < 25 and np.abs(by_class[0] - by_class[4]).max() > 100


def test_the_end_picture_says_when_the_run_ended():
    from slitflow.render.moments import pick_moments

    m = pick_moments([0, 1000, 2000], 0.00395, 0.7, 3.0, end_time=8.0)
    end = next(x for x in m if x.name == "end")
    assert end.time == pytest.approx(7.9)
    assert end.time_text() == "t = 7.90 s (last dump; run ended at 8.00 s)"
    assert end.caption() == "end of the run at t = 8.00 s (last dump frame t = 7.90 s)"
    halted = next(x for x in pick_moments([0, 1000], 0.0065, 0.7, 3.0, end_time=6.5)
                  if x.name == "end")
    assert halted.time_text() == "t = 6.50 s" and "end, t = 6.50 s" == halted.caption()
    unknown = pick_moments([0, 1000], 0.0065, 0.7, 3.0)[-1]
    assert math.isnan(unknown.target) and unknown.time_text() == "t = 6.50 s"


def test_a_contact_sheet_has_one_colour_bar(has_gl, tmp_path):  # noqa: F811
    from PIL import Image

    from slitflow.render.camera import study_cameras
    from slitflow.render.picture import Painter
    from slitflow.render.scene import case_scene
    from slitflow.render.sheet import BAR_WIDTH, Tile, contact_sheet

    scene = case_scene(synthetic_case())
    cams = study_cameras([scene], 800 / 450)
    cols = frame(HEAP, [0.05] * len(HEAP), [0.0] * len(HEAP))
    with Painter(cams) as p:
        with_bar = p.draw(scene, cols, 7.9, "oblique", colouring="height")
        tile = p.draw(scene, cols, 7.9, "oblique", colouring="height", bar=False)
        span = p.colour_range
    strip = (slice(40, 400), slice(712, 784))  # where the painter puts its bar
    assert np.abs(with_bar[strip].astype(int) - tile[strip].astype(int)).max() > 100
    tiles = [Tile(f"c{k}", 35.0, (0, k), f"S/r = {k}", tile) for k in (3, 6, 9)]
    path, crowded = contact_sheet(tiles, tmp_path / "sheet.png", "deposits", ("height", span))
    sheet = np.asarray(Image.open(path).convert("RGB")).astype(int)
    assert crowded == 0 and 70 <= sheet.shape[1] - 3 * 320 - BAR_WIDTH < 90  # the row labels
    # the bar, at the right below the headers (52 px): cividis from light yellow at its top
    # (40 px down, below its title) to dark blue at its foot (12 px above its end)
    top, foot = sheet[52 + 42, -BAR_WIDTH + 12:-BAR_WIDTH + 32], sheet[sheet.shape[0] - 14,
                                                                       -BAR_WIDTH + 12:-BAR_WIDTH + 32]
    assert top.mean(axis=0)[0] > 150 and top.mean(axis=0)[2] < 120
    assert foot.mean(axis=0)[2] > foot.mean(axis=0)[0] + 30 and foot.mean() < 120
    colourful = (sheet.max(axis=2) - sheet.min(axis=2)) > 60
    assert colourful[:, -BAR_WIDTH:].any()
