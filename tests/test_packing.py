"""The released block: exact count, inside the block, no overlaps, deterministic per seed."""

from __future__ import annotations

import numpy as np
import pytest

from slitflow.prepare.packing import block_positions
from slitflow.study.load import resolve


@pytest.fixture(scope="module")
def paper():
    return resolve(None)


def test_count_and_bounds(paper):
    pos = block_positions(paper, 7)
    g, r = paper["geometry"], 0.05
    assert pos.shape == (7640, 3)
    assert pos[:, 0].max() + r <= g["block_front"] + 1e-12
    assert pos[:, 0].min() - r >= g["block_front"] - g["block_length"] - 1e-12
    assert pos[:, 1].min() - r >= 0.1 - 1e-12 and pos[:, 1].max() + r <= 2.0 + 1e-12
    assert pos[:, 2].min() - r >= -1e-12 and pos[:, 2].max() + r <= 1.0 + 1e-12


def test_deterministic_for_a_seed_and_different_across_seeds(paper):
    assert np.array_equal(block_positions(paper, 3), block_positions(paper, 3))
    assert not np.array_equal(block_positions(paper, 3), block_positions(paper, 4))


@pytest.mark.parametrize("jitter", [0.0, 1.0])
def test_no_two_spheres_overlap(jitter):
    s = resolve(f'preset = "demo"\n[particles]\njitter = {jitter}\n[geometry]\n'
                'block_length = 2.2\nblock_width = 1.1\nblock_height = 0.55\n')
    pos = block_positions(s, 11)
    d = np.sqrt(((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 0.1 - 1e-12
    if jitter:
        assert d.min() < 0.11  # the jitter did move spheres off the lattice
