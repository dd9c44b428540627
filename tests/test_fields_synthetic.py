"""Coarse-grained fields of synthetic frames: conservation, uniform fields, rigid motion.

What each proves:
* mass and momentum: the grid integral of ``density`` (of ``density * velocity``) is the
  grains' mass (momentum) for every kernel and grid, with a block that touches the bed, both
  side walls and the barrier (with and without a slit, thin and thick): the kernels' boundary
  treatment (mirror, then normalise on the grid) keeps everything in the flow;
* a uniform lattice gives its solid fraction pi/6 in the interior and also next to the bed,
  the walls and the barrier (the mirror keeps a uniform field uniform up to a wall, which a
  plain per-grain renormalisation does not);
* a rigid translation gives the translation velocity everywhere and no kinetic stress;
* the contact stress integrates to the contacts' virial ``sum f (x) l`` exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slitflow.fields.boundary import Barrier, Domain
from slitflow.fields.contacts import Contacts, contact_stress
from slitflow.fields.grid import make_grid
from slitflow.fields.kernels import KERNELS
from slitflow.fields.sums import grain_fields

BOX = np.array([[0.0, 2.0], [0.0, 0.6], [0.0, 0.5]])
D = 0.05
BARRIERS = {
    "closed": Barrier(1.2, 1.2, ()),
    "slit": Barrier(1.2, 1.2, ((0.2, 0.35, 0.0, 0.5),)),
    "thick": Barrier(1.2, 1.3, ((0.25, 0.4, 0.0, 0.5),)),
}


def _block(n: int = 3000, seed: int = 3) -> tuple[np.ndarray, ...]:
    """Grains filling x in [0.7, 1.2], the whole width and 0.25 m from the bed: touching the
    bed, both side walls and the barrier's face (centres a radius off each)."""
    rng = np.random.default_rng(seed)
    r = np.full(n, 0.5 * D)
    pos = rng.uniform([0.7 + D / 2, D / 2, D / 2], [1.2 - D / 2, 0.6 - D / 2, 0.25], (n, 3))
    vel = rng.normal([2.0, 0.1, -0.3], 0.5, (n, 3))
    mass = 2500.0 * 4.0 / 3.0 * math.pi * r**3 * rng.uniform(0.5, 1.5, n)
    return pos, vel, mass, r


@pytest.mark.parametrize("barrier", sorted(BARRIERS))
@pytest.mark.parametrize("kernel", sorted(KERNELS))
@pytest.mark.parametrize("dims,cell", [("x", 0.02), ("xz", 0.025), ("xyz", 0.04), ("z", 0.01)])
def test_mass_and_momentum_are_conserved_next_to_bed_walls_and_barrier(dims, cell, kernel,
                                                                        barrier):
    pos, vel, mass, r = _block()
    dom = Domain(BOX[:, 0], BOX[:, 1], BARRIERS[barrier])
    grid = make_grid(dims, BOX, cell=(cell,), default_cell=cell)
    f = grain_fields(pos, vel, mass, r, grid, KERNELS[kernel], D, dom)
    m = f.density.sum() * grid.cell_volume
    assert m == pytest.approx(mass.sum(), rel=5e-3)
    assert abs(m / mass.sum() - 1.0) < 1e-10  # exact by construction, not just within 0.5 %
    p = np.nansum(f.density * f.velocity, axis=(1, 2, 3)) * grid.cell_volume
    assert p == pytest.approx((mass[:, None] * vel).sum(axis=0), rel=5e-3)


def test_a_closed_barrier_keeps_the_kernel_upstream_and_a_slit_lets_it_through():
    pos, vel, mass, r = _block()
    grid = make_grid("xyz", BOX, cell=(0.025,), default_cell=0.025)
    x = grid.centres(0)
    down = {}
    for name in ("closed", "slit"):
        dom = Domain(BOX[:, 0], BOX[:, 1], BARRIERS[name])
        f = grain_fields(pos, vel, mass, r, grid, KERNELS["gauss"], D, dom)
        down[name] = f.density[x > 1.2].sum() * grid.cell_volume
    assert down["closed"] == 0.0
    assert down["slit"] > 0.0


def _lattice(a: float = D) -> np.ndarray:
    """Touching spheres of diameter ``a`` on a cubic lattice filling x in [0, 1.2] (up to the
    barrier), the whole width and 0.45 m of height."""
    axes = [np.arange(a / 2, hi, a) for hi in (1.2, 0.6, 0.45)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_a_uniform_lattice_gives_its_solid_fraction_up_to_the_walls(kernel):
    pos = _lattice()
    n = len(pos)
    r = np.full(n, 0.5 * D)
    dom = Domain(BOX[:, 0], BOX[:, 1], BARRIERS["closed"])
    # cells commensurate with the lattice, kernel wider than its spacing (gauss: 3 w cutoff)
    grid = make_grid("xz", BOX, cell=(D / 2,), default_cell=D / 2)
    w = D if kernel == "gauss" else 2 * D
    f = grain_fields(pos, np.zeros((n, 3)), np.ones(n), r, grid, KERNELS[kernel], w, dom)
    phi = f.solid_fraction[:, 0, :]
    x, z = grid.centres(0), grid.centres(2)
    # interior, the cells on the bed and those on the barrier's face: all pi / 6; the only
    # departure is at the free surface (z = 0.45), a cutoff deep
    below = z < 0.45 - KERNELS[kernel].cutoff(w)
    assert phi[np.ix_((x > 0.3) & (x < 0.9), below)] == pytest.approx(math.pi / 6, rel=1e-3)
    assert phi[np.ix_(x < 1.2, z < D)] == pytest.approx(math.pi / 6, rel=1e-3)
    assert phi[np.ix_((x > 1.2 - D) & (x < 1.2), below)] == pytest.approx(math.pi / 6,
                                                                         rel=1e-3)
    assert phi[x > 1.2].max() == 0.0  # nothing behind the closed barrier


@pytest.mark.parametrize("kernel", sorted(KERNELS))
@pytest.mark.parametrize("dims", ["xz", "xyz"])
def test_a_rigid_translation_gives_its_velocity_and_no_kinetic_stress(kernel, dims):
    pos, _, mass, r = _block()
    u = np.array([3.0, -0.4, 0.7])
    vel = np.tile(u, (len(pos), 1))
    dom = Domain(BOX[:, 0], BOX[:, 1], BARRIERS["slit"])
    grid = make_grid(dims, BOX, cell=(0.05,), default_cell=0.05)
    f = grain_fields(pos, vel, mass, r, grid, KERNELS[kernel], D, dom)
    has = f.density > 1e-9 * f.density.max()
    for k in range(3):
        assert np.allclose(f.velocity[k][has], u[k], rtol=0, atol=1e-9)
    scale = f.density.max() * (u @ u)
    assert np.abs(f.kinetic_stress).max() < 1e-9 * scale
    assert np.nanmax(np.abs(f.temperature)) < 1e-9 * (u @ u)


def test_kinetic_stress_is_the_velocity_variance_of_a_random_gas():
    rng = np.random.default_rng(5)
    n = 200_000
    pos = rng.uniform([0.1, 0.1, 0.1], [1.1, 0.5, 0.4], (n, 3))
    sd = np.array([0.3, 0.2, 0.1])
    vel = rng.normal(0.0, sd, (n, 3))
    mass = np.full(n, 0.01)
    dom = Domain(BOX[:, 0], BOX[:, 1], None)
    grid = make_grid("z", BOX, cell=(0.05,), ranges={"x": (0.1, 1.1), "y": (0.1, 0.5)},
                     default_cell=0.05)
    f = grain_fields(pos, vel, mass, np.full(n, 0.01), grid, KERNELS["lucy"], 0.1, dom)
    z = grid.centres(2)
    mid = (z > 0.2) & (z < 0.3)
    rho = f.density[0, 0, mid]
    for k in range(3):  # sigma_kk = rho <v_k'^2>
        assert f.kinetic_stress[k][0, 0, mid] / rho == pytest.approx(sd[k] ** 2, rel=0.05)


def test_contact_stress_integrates_to_the_virial_next_to_the_walls():
    rng = np.random.default_rng(7)
    n = 4000
    end = rng.uniform([0.7, 0.0, 0.0], [1.2, 0.6, 0.3], (n, 3))
    start = end + rng.normal(0.0, D / 2, (n, 3))
    start = np.clip(start, [0.0, 0.0, 0.0], [1.2, 0.6, 0.5])  # branches end on the walls
    force = rng.normal(0.0, 10.0, (n, 3))
    c = Contacts(start, end, force, np.zeros(n, dtype=np.int64))
    dom = Domain(BOX[:, 0], BOX[:, 1], BARRIERS["closed"])
    branch = end - start
    want = np.array([(force[:, a] * branch[:, b] + force[:, b] * branch[:, a]).sum() / 2
                     for a, b in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]])
    for kernel in KERNELS:
        grid = make_grid("xz", BOX, cell=(0.02,), default_cell=0.02)
        s = contact_stress(c, grid, KERNELS[kernel], D, dom)
        got = s.reshape(6, -1).sum(axis=1) * grid.cell_volume
        assert got == pytest.approx(want, rel=1e-9, abs=1e-9 * np.abs(want).max())
