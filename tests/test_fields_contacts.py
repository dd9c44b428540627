"""The contact files LIGGGHTS wrote (tests/data/contacts_case): read with slitflow's dump
reader and turned into branch segments with the right geometry and signs."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from slitflow.fields.contacts import KINDS, read_contacts
from slitflow.fields.source import open_source
from slitflow.io import read_frames

CASE = Path(__file__).parent / "data" / "contacts_case"
STEP = 11034


def _contacts(step=STEP):
    src = open_source(CASE)
    ref = next(f for f in src.frames if f.step == step)
    g = src.grains(ref)
    return src, g, read_contacts(CASE, step, src.contacts, g.ids, g.pos, g.radius)


def test_the_dump_reader_reads_dump_local_entries():
    fr = read_frames(CASE / f"post/contacts_{STEP}.dump")[0]
    assert fr.natoms == 184 and len(fr.names) == 12
    assert fr.names[0] == "c_pair_contacts[1]"
    empty = read_frames(CASE / "post/wall_contacts_0.dump")[0]  # nobody on the barrier yet
    assert empty.natoms == 0


def test_pairs_are_touching_grains_pushed_apart():
    src, g, c = _contacts()
    pair = c.kind == KINDS.index("pair")
    assert pair.sum() == 184
    branch = c.end[pair] - c.start[pair]
    length = np.linalg.norm(branch, axis=1)
    d = 2 * g.radius[0]
    assert np.all((length > 0.95 * d) & (length <= d * (1 + 1e-4)))  # touching (6 digits)
    normal = np.einsum("ij,ij->i", c.force[pair], branch) / length
    assert np.mean(normal > 0) > 0.99  # repulsive: the force on grain 1 points away from 2


def test_barrier_contacts_lie_on_its_face_and_push_upstream():
    src, g, c = _contacts()
    bar = c.kind == KINDS.index("barrier")
    assert bar.sum() == 20
    x0 = src.case_json["derived"]["barrier"]["x"]
    assert np.allclose(c.start[bar, 0], x0)
    gap = np.linalg.norm(c.end[bar] - c.start[bar], axis=1)
    assert np.all(np.abs(gap - g.radius[0]) < 0.05 * g.radius[0])
    assert np.all(c.force[bar, 0] < 0)


def test_plane_walls_give_contacts_at_the_foot_of_the_centre():
    src, g, c = _contacts()
    plane = c.kind == KINDS.index("plane")
    floor = plane & (c.start[:, 2] == 0.0)
    assert floor.sum() > 10
    assert np.all(c.force[floor, 2] > 0)  # the floor pushes up
    assert np.all(np.abs(c.end[floor, 2] - g.radius[0]) < 0.05 * g.radius[0])
    assert np.allclose(c.start[floor, :2], c.end[floor, :2])
    side = plane & ((c.start[:, 1] == 0.0) | (c.start[:, 1] == 0.6))
    assert np.all(np.abs(np.abs(c.end[side, 1] - c.start[side, 1]) - g.radius[0])
                  < 0.05 * g.radius[0])
