"""Barrier meshes: the slit width read back from the STL vertices equals S to 1e-9 m."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from slitflow.prepare.barrier import Barrier, barrier_mesh, measured_slit_widths, write_stl


@pytest.mark.parametrize("count,spacing,width", [(1, 0.0, 0.1), (1, 0.0, 0.35), (2, 0.5, 0.2),
                                                 (3, 0.45, 0.15), (1, 0.0, 2.0 / 7.0)])
@pytest.mark.parametrize("thickness", [0.0, 0.1])
def test_slit_width_measured_from_the_written_stl(tmp_path, count, spacing, width, thickness):
    b = Barrier(x=8.0, width=2.1, height=1.35, thickness=thickness, slit_width=width,
                slit_count=count, slit_spacing=spacing)
    path = tmp_path / "barrier.stl"
    write_stl(path, *barrier_mesh(b))
    mesh = meshio.read(path)
    measured = measured_slit_widths(mesh.points, b)
    assert len(measured) == count
    assert np.allclose(measured, width, atol=1e-9, rtol=0)
    # the slits are centred on the channel axis
    centres = [0.5 * (lo + hi) for lo, hi in b.slits()]
    assert np.mean(centres) == pytest.approx(1.05, abs=1e-12)
    # panels + slits tile the width exactly
    solid = sum(hi - lo for lo, hi in b.panels())
    assert solid + count * width == pytest.approx(2.1, abs=1e-12)
    assert mesh.points[:, 2].min() == 0.0 and mesh.points[:, 2].max() == 1.35
    assert mesh.points[:, 0].min() == 8.0
    assert mesh.points[:, 0].max() == pytest.approx(8.0 + thickness)


def test_closed_barrier_is_one_full_panel(tmp_path):
    b = Barrier(x=8.0, width=2.1, height=1.35)
    pts, tris = barrier_mesh(b)
    assert b.slits() == [] and b.panels() == [(0.0, 2.1)]
    assert len(tris) == 2
    area = 0.5 * np.linalg.norm(np.cross(pts[tris[:, 1]] - pts[tris[:, 0]],
                                         pts[tris[:, 2]] - pts[tris[:, 0]]), axis=1).sum()
    assert area == pytest.approx(2.1 * 1.35)


def test_thin_plate_normals_face_upstream():
    pts, tris = barrier_mesh(Barrier(x=8.0, width=2.1, height=1.35, slit_width=0.3))
    n = np.cross(pts[tris[:, 1]] - pts[tris[:, 0]], pts[tris[:, 2]] - pts[tris[:, 0]])
    assert np.all(n[:, 0] < 0)


def test_reference_point_is_the_base_line_centre():
    assert Barrier(x=8.0, width=2.1, height=1.35).reference_point() == (8.0, 1.05, 0.0)


@pytest.mark.parametrize("name,width", [("paper_barrier_closed.stl", 0.0),
                                        ("paper_barrier_Sr5.stl", 0.25)])
def test_generator_reproduces_the_reference_meshes(tmp_path, name, width):
    from pathlib import Path

    ref = Path(__file__).resolve().parent.parent / "meshes" / name
    out = tmp_path / name
    write_stl(out, *barrier_mesh(Barrier(x=8.0, width=2.1, height=1.35, slit_width=width)))
    assert out.read_bytes() == ref.read_bytes()
