"""Benchmark: ``slitflow fields`` on a Table-1 frame and on a synthetic million-grain frame.

Run::

    .venv/bin/python benchmarks/bench_fields.py [--part table1|million|both] [--kernel lucy]

What it times (the coarse-graining itself: grain sums, contact stress, derived quantities;
the frame is in memory, as after the dump reader):

* ``table1``: the last frame of the paper archive's 40 deg closed case (7640 grains, 0.1 m,
  ``docs/reproduction/paper/cases/theta40_closed.h5``) onto an ``xz`` grid of 200 x 30 cells
  with the default width (D50), with synthetic contacts (every pair of grains closer than
  1.01 D, found with scipy's cKDTree, a random force each, and every grain within a radius of
  the bed on the floor) since an archive keeps none. Target: under 1 s.
* ``million``: 1e6 grains of 0.1 m on a jittered cubic lattice filling 100 m x 4 m x 2.5 m of a
  100 m x 4 m x 3 m channel with a closed barrier at 100 m, random velocities, and the contacts
  of every pair closer than 1.01 D (about 3 per grain), onto a 3-D grid of 0.1 m cells
  (1000 x 40 x 30). Target: under 60 s and a peak resident memory under 2 GB (the process's
  ``ru_maxrss``, building the synthetic frame included).

Run the million-grain part once, holding the simulation lock on the shared machine
(``flock /tmp/slitflow-sim.lock``); the load average is printed beside the numbers, and the
measured numbers are quoted in ``docs/fields.md``.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from slitflow.fields.boundary import Barrier, Domain
from slitflow.fields.contacts import KINDS, Contacts, contact_stress
from slitflow.fields.derived import column_quantities, dense_ratios, shear_rate
from slitflow.fields.grid import make_grid
from slitflow.fields.kernels import KERNELS
from slitflow.fields.sums import TENSOR, grain_fields
from slitflow.physics import GRAVITY

ROOT = Path(__file__).resolve().parent.parent
ARCHIVED = ROOT / "docs/reproduction/paper/cases/theta40_closed.h5"


def _contacts(pos: np.ndarray, radius: float, rng) -> Contacts:
    """Pairs closer than 1.01 D and the floor contacts, with random repulsive forces."""
    pairs = cKDTree(pos).query_pairs(2.02 * radius, output_type="ndarray")
    a, b = pos[pairs[:, 0]], pos[pairs[:, 1]]
    n = (a - b) / np.linalg.norm(a - b, axis=1)[:, None]
    f = n * rng.uniform(1.0, 50.0, len(n))[:, None] + rng.normal(0.0, 5.0, (len(n), 3))
    on = pos[:, 2] < 1.05 * radius
    foot = pos[on].copy()
    foot[:, 2] = 0.0
    ff = np.column_stack([rng.normal(0, 5, on.sum()), rng.normal(0, 5, on.sum()),
                          rng.uniform(10, 60, on.sum())])
    kind = np.r_[np.full(len(f), KINDS.index("pair")), np.full(on.sum(), KINDS.index("plane"))]
    return Contacts(np.r_[b, foot], np.r_[a, pos[on]], np.r_[f, ff], kind)


def _all_fields(pos, vel, mass, radius, con, grid, kernel, w, dom, d50, rho_s, slope):
    g = grain_fields(pos, vel, mass, radius, grid, kernel, w, dom)
    sc = contact_stress(con, grid, kernel, w, dom)
    total = g.kinetic_stress + sc
    rate = shear_rate(g.velocity, grid)
    out = {"density": g.density, "solid_fraction": g.solid_fraction,
           **{f"velocity_{c}": g.velocity[k] for k, c in enumerate("xyz")},
           **{f"stress_{c}": total[k] for k, c in enumerate(TENSOR)}}
    out.update(dense_ratios(total, g.solid_fraction, rate, d50, rho_s, 0.25))
    column_quantities(out, grid, slope, GRAVITY, 0.25, True)
    return g


def _timed(label: str, fn, repeat: int = 1):
    """Best wall time of ``repeat`` calls, and the CPU time of that call (on a machine shared
    with other work the CPU time is what an idle one would take; numpy runs on one core)."""
    best, cpu = math.inf, math.inf
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        res = fn()
        wall = time.perf_counter() - t0
        if wall < best:
            best, cpu = wall, time.process_time() - c0
    print(f"  {label}: {best:.3f} s wall, {cpu:.3f} s CPU (best of {repeat})")
    return res, best


def table1(kernel: str) -> None:
    from slitflow.archive.layout import read_case_file

    t = read_case_file(ARCHIVED, ARCHIVED.name)
    c = t.final.columns
    pos = np.column_stack([c["x"], c["y"], c["z"]])
    vel = np.column_stack([c["vx"], c["vy"], c["vz"]])
    mass, radius = np.asarray(c["mass"]), np.asarray(c["radius"])
    rng = np.random.default_rng(1)
    con = _contacts(pos, float(radius[0]), rng)
    dom = Domain(np.zeros(3), np.array([20.0, 2.1, 1.35]), Barrier(8.0, 8.0, ()))
    grid = make_grid("xz", np.column_stack([dom.lo, dom.hi]), n=(200, 30), default_cell=0.1)
    print(f"table1: {len(pos)} grains, {len(con)} contacts, xz grid 200 x 30, kernel {kernel} "
          f"w = 0.1 m")
    _timed("grain fields + contact stress + derived",
           lambda: _all_fields(pos, vel, mass, radius, con, grid, KERNELS[kernel], 0.1, dom,
                               0.1, 2500.0, 40.0), repeat=3)


def million(kernel: str) -> None:
    rng = np.random.default_rng(2)
    d = 0.1
    axes = [np.arange(d / 2, hi, d) for hi in (100.0, 4.0, 2.5)]
    pos = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    pos += rng.uniform(-0.002, 0.002, pos.shape)
    n = len(pos)
    vel = rng.normal([2.0, 0.0, 0.0], 0.3, (n, 3))
    radius = np.full(n, d / 2)
    mass = np.full(n, 2500.0 * math.pi * d**3 / 6)
    con = _contacts(pos, d / 2, rng)
    dom = Domain(np.zeros(3), np.array([100.0, 4.0, 3.0]), Barrier(100.0, 100.0, ()))
    grid = make_grid("xyz", np.column_stack([dom.lo, dom.hi]), cell=(d,), default_cell=d)
    print(f"million: {n} grains, {len(con)} contacts, xyz grid "
          f"{' x '.join(map(str, grid.n))} ({grid.size} cells), kernel {kernel} w = {d} m")
    g, _ = _timed("grain fields + contact stress + derived",
                  lambda: _all_fields(pos, vel, mass, radius, con, grid, KERNELS[kernel], d,
                                      dom, d, 2500.0, 20.0))
    m = g.density.sum() * grid.cell_volume
    print(f"  grid mass / grain mass - 1 = {m / mass.sum() - 1:.1e}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"  peak resident memory: {peak:.0f} MB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--part", choices=("table1", "million", "both"), default="both")
    ap.add_argument("--kernel", choices=sorted(KERNELS), default="lucy")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    if args.part in ("table1", "both"):
        table1(args.kernel)
    if args.part in ("million", "both"):
        million(args.kernel)


if __name__ == "__main__":
    main()
