"""The released block: a cubic lattice of spheres with seeded site deletion.

Why a lattice and not insertion-and-settling behind a gate: it is exact and instant. The count
is exactly the requested one, the result is bit-identical for a given seed (replicates differ
only by their seed), and no settling run is needed. With the paper's block (4.60 x 1.90 x 1.00 m,
D = 0.1 m) the lattice has 46 x 19 x 10 = 8740 sites; keeping 7640 of them gives a solid
fraction of 7640 (pi D^3 / 6) / 8.74 m3 = 0.458, which is exactly the paper's released mass
in the paper's block volume. Lattice spacing along each axis is ``block size / sites >= D``, so
no two spheres overlap at t = 0. An optional jitter moves each sphere by a random fraction of
the free gap, breaking the lattice's symmetry without creating overlaps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from slitflow.study.load import lattice_sites


def block_positions(study: dict, seed: int) -> np.ndarray:
    """Centres (count x 3) of the released grains, sorted by lattice index."""
    g, p = study["geometry"], study["particles"]
    nx, ny, nz = lattice_sites(study)
    D = p["diameter"]
    a = np.array([g["block_length"] / nx, g["block_width"] / ny, g["block_height"] / nz])
    origin = np.array([g["block_front"] - g["block_length"],
                       0.5 * (g["width"] - g["block_width"]), 0.0])
    idx = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"),
                   axis=-1).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    keep = np.sort(rng.choice(len(idx), size=p["count"], replace=False))
    pos = origin + (idx[keep] + 0.5) * a
    if p["jitter"] > 0.0:
        gap = a - D  # free space per axis around each sphere
        pos += rng.uniform(-0.5, 0.5, size=pos.shape) * gap * p["jitter"]
    return pos


def packing_fraction(study: dict) -> float:
    """Solid volume fraction of the released block."""
    g, p = study["geometry"], study["particles"]
    v = g["block_length"] * g["block_width"] * g["block_height"]
    return p["count"] * np.pi * p["diameter"] ** 3 / 6.0 / v


def write_data_file(path: Path, positions: np.ndarray, diameter: float, density: float,
                    box: tuple[float, float, float]) -> None:
    """A LIGGGHTS data file (``atom_style granular``: id type diameter density x y z)."""
    n = len(positions)
    lines = [
        "LIGGGHTS data file written by slitflow: released block",
        "",
        f"{n} atoms",
        "2 atom types",
        "",
        f"0.0 {box[0]!r} xlo xhi",
        f"0.0 {box[1]!r} ylo yhi",
        f"0.0 {box[2]!r} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    body = "\n".join(
        f"{i + 1} 1 {diameter!r} {density!r} {x!r} {y!r} {z!r}"
        for i, (x, y, z) in enumerate(positions.tolist())
    )
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(lines) + "\n" + body + "\n", encoding="ascii")
    tmp.replace(path)
