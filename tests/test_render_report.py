"""The report's Pictures section, rendered for real: from an archive each case's final
deposit (oblique and through the slit) and the contact sheet; without a GL context the report
completes and says once that the pictures were skipped and why."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from slitflow.render import gl
from tests.conftest import slitflow_cli
from tests.test_render import NO_GL


@pytest.fixture(scope="module")
def has_gl():
    why = gl.probe()
    if why is not None:
        pytest.fail(f"off-screen rendering must work for these tests: {why}")


@pytest.fixture(scope="module")
def ran(smoke_ran, tmp_path_factory) -> Path:
    dst = tmp_path_factory.mktemp("render_report") / "smoke"
    shutil.copytree(smoke_ran, dst)
    return dst


def test_report_on_an_archive_shows_each_final_deposit(has_gl, ran, tmp_path):
    arch, rep = tmp_path / "arch", tmp_path / "rep"
    res = slitflow_cli("archive", str(ran), "--out", str(arch), timeout=3600)
    assert res.returncode == 0, res.stderr
    res = slitflow_cli("report", str(arch), "--out", str(rep), timeout=3600)
    assert res.returncode == 0, res.stderr
    md = (rep / "report.md").read_text()
    assert "## Pictures" in md and "pictures/contact_sheet.png" in md
    for cid in ("theta40_Sr4", "theta40_closed"):
        png = rep / "pictures" / f"{cid}_end_oblique.png"
        assert f"(pictures/{png.name})" in md and png.stat().st_size <= 150_000
        assert (rep / "pictures" / f"{cid}_end_slit.png").is_file()
    assert not list((rep / "pictures").glob("*_arrival_*"))  # an archive has no dumps


def test_without_gl_report_completes_and_says_so_once(ran, tmp_path):
    res = slitflow_cli("report", str(ran), "--out", str(tmp_path / "rep"), "--no-vtk",
                       "--no-h5", env=NO_GL, timeout=3600)
    assert res.returncode == 0, res.stderr
    assert res.stdout.count("pictures skipped: no OpenGL context") == 1
    md = (tmp_path / "rep" / "report.md").read_text()
    assert md.count("Pictures skipped: no OpenGL context") == 1
    assert not (tmp_path / "rep" / "pictures").exists()


@pytest.fixture(scope="module")
def two_cases(tmp_path_factory) -> tuple[Path, object]:
    from slitflow.metrics.study import compute_study
    from tests.conftest import paper_subset

    arch = paper_subset(tmp_path_factory.mktemp("bg") / "arch", ["theta30_Sr4", "theta40_closed"])
    df, _ = compute_study(arch)
    return arch, df


def test_pictures_drawn_in_the_background_equal_those_drawn_in_process(has_gl, two_cases,
                                                                       tmp_path):
    import numpy as np
    from PIL import Image

    from slitflow.render.report import PicturesInBackground, report_pictures

    arch, df = two_cases
    bg = PicturesInBackground(arch, df, tmp_path / "bg", archive=True).result()
    fg = report_pictures(arch, df, tmp_path / "fg", archive=True)
    assert bg.skipped is None and len(bg.pictures) == len(fg.pictures) == 4
    assert [p.path.name for p in bg.pictures] == [p.path.name for p in fg.pictures]
    assert bg.speed_max == fg.speed_max and bg.sheet is not None
    for a, b in zip(bg.pictures, fg.pictures, strict=True):
        pa, pb = (np.asarray(Image.open(f).convert("RGB"), int) for f in (a.path, b.path))
        assert pa.shape == pb.shape and np.abs(pa - pb).mean() < 1.0


def test_a_picture_process_that_dies_leaves_a_report_without_pictures(has_gl, two_cases,
                                                                      tmp_path):
    import os
    import signal

    from slitflow.render.report import PicturesInBackground

    arch, df = two_cases
    bg = PicturesInBackground(arch, df, tmp_path / "bg", archive=True)
    os.kill(bg._proc.pid, signal.SIGKILL)
    res = bg.result()
    assert not res.pictures
    assert res.skipped.startswith("drawing failed: the picture process died")
