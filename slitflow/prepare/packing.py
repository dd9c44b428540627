"""The released block: a cubic lattice with seeded site deletion, or a poured column to settle.

``particles.packing = "lattice"`` (the default) is exact and instant. The count is exactly the
requested one, the result is bit-identical for a given seed (replicates differ only by their
seed), and no settling run is needed. With the paper's block (4.60 x 1.90 x 1.00 m,
D = 0.1 m) the lattice has 46 x 19 x 10 = 8740 sites; keeping 7640 of them gives a solid
fraction of 7640 (pi D^3 / 6) / 8.74 m3 = 0.458, which is exactly the paper's released mass
in the paper's block volume. Lattice spacing along each axis is ``block size / sites >= D``, so
no two spheres overlap at t = 0. An optional jitter moves each sphere by a random fraction of
the free gap, breaking the lattice's symmetry without creating overlaps. Its bottom layer,
though, stands on the bed in rows that can roll like a bearing.

``particles.packing = "settled"`` pours the same grains at random above the block's footprint
(:func:`poured_positions`); the deck lets them settle behind a gate before the flow's clock
starts (``templates/partials/settle.j2``), which gives a random packing in contact with the
bed at the price of a settle stage. :func:`settle_plan` is what that stage needs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from slitflow.study.derive import lattice_sites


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


def write_data_file(path: Path, positions: np.ndarray, diameter: float | np.ndarray,
                    density: float, box: tuple[float, float, float],
                    types: np.ndarray | None = None, ntypes: int = 2) -> None:
    """A LIGGGHTS data file (``atom_style granular``: id type diameter density x y z).

    One ``diameter`` and type 1 for every grain, or per-grain ``diameter`` and ``types`` (the
    size classes, 1..ntypes-1; the last type is the walls')."""
    n = len(positions)
    lines = [
        "LIGGGHTS data file written by slitflow: released block",
        "",
        f"{n} atoms",
        f"{ntypes} atom types",
        "",
        f"0.0 {box[0]!r} xlo xhi",
        f"0.0 {box[1]!r} ylo yhi",
        f"0.0 {box[2]!r} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    if n == 0:  # an empty box (an inflow): LIGGGHTS refuses an empty Atoms section
        lines = lines[:-3]
    if types is None:
        body = "\n".join(
            f"{i + 1} 1 {diameter!r} {density!r} {x!r} {y!r} {z!r}"
            for i, (x, y, z) in enumerate(positions.tolist())
        )
    else:
        body = "\n".join(
            f"{i + 1} {t} {d!r} {density!r} {x!r} {y!r} {z!r}"
            for i, ((x, y, z), t, d) in enumerate(zip(positions.tolist(), types.tolist(),
                                                      np.asarray(diameter).tolist(),
                                                      strict=True))
        )
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(lines) + "\n" + (body + "\n" if n else ""), encoding="ascii")
    tmp.replace(path)


# ---- settled packing: grains poured in layers, settled behind a gate by LIGGGHTS --------------
#
# Why layers of randomly placed disks and not random points in the volume: random sequential
# addition in 3-D jams at a solid fraction of 0.38, and the walls of a narrow block (5 x 8
# diameters on the smoke preset) lower the reachable fraction further, so placing the grains
# of the block directly takes thousands of tries per grain or does not finish. In 2-D layers
# D apart no two layers can overlap, each layer is a random sequential addition of disks
# (jamming at 0.547 of the area) filled to LAYER_FILL, fast and exact, and the column is only
# about twice the settled height, so the fall and the settling stay short.

LAYER_FILL = 0.45  # area fraction of the footprint a layer's disks cover (2-D RSA jams at 0.547)
LAYER_PITCH = 1.1  # vertical distance of two layers, in D
LAYER_JITTER = 0.1  # vertical spread of the centres within a layer, in D (< pitch - 1)
_BATCH = 256  # candidates drawn at once
_IDLE = 40  # batches without a placement after which a layer is closed


def footprint(study: dict) -> tuple[float, float, float, float]:
    """The released block's footprint on the bed: x0, x1 (= block_front), y0, y1."""
    g = study["geometry"]
    y0 = 0.5 * (g["width"] - g["block_width"])
    return g["block_front"] - g["block_length"], g["block_front"], y0, y0 + g["block_width"]


def _layer(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, D: float,
           m: int) -> np.ndarray:
    """Up to ``m`` random non-overlapping disk centres (distance >= D) in the box lo..hi.

    A grid of cells of side D / sqrt(2) holds at most one centre per cell, so a candidate is
    checked against the 5 x 5 cells around its own; the draws come in batches, checked against
    the placed centres at once and then in draw order against each other, which is exactly
    random sequential addition over the sequence of draws.
    """
    cell = D / np.sqrt(2.0)
    n = np.maximum(1, np.ceil((hi - lo) / cell).astype(int))
    owner = np.full((n[0] + 4, n[1] + 4), -1, dtype=np.int64)
    pts = np.empty((m, 2))
    k, idle, d2min = 0, 0, D * D
    offsets = [(i, j) for i in range(-2, 3) for j in range(-2, 3)]
    while k < m and idle < _IDLE:
        cand = rng.uniform(lo, hi, size=(_BATCH, 2))
        c = np.minimum(((cand - lo) / cell).astype(int), n - 1) + 2
        ok = np.ones(_BATCH, dtype=bool)
        for i, j in offsets:
            o = owner[c[:, 0] + i, c[:, 1] + j]
            has = np.flatnonzero(o >= 0)
            d2 = ((pts[o[has]] - cand[has]) ** 2).sum(axis=1)
            ok[has[d2 < d2min]] = False
            if i == 0 and j == 0:
                ok[has] = False  # a cell holds one centre
        s = np.flatnonzero(ok)
        conflict = ((cand[s, None, :] - cand[None, s, :]) ** 2).sum(axis=-1) < d2min
        blocked = np.zeros(len(s), dtype=bool)
        placed = 0
        for a in range(len(s)):
            if blocked[a] or owner[c[s[a], 0], c[s[a], 1]] >= 0 or k == m:
                continue
            pts[k] = cand[s[a]]
            owner[c[s[a], 0], c[s[a], 1]] = k
            blocked |= conflict[a]
            k += 1
            placed += 1
        idle = 0 if placed else idle + 1
    return pts[:k]


def poured_positions(study: dict, seed: int) -> np.ndarray:
    """Centres (count x 3) of the grains poured above the block's footprint, layer by layer
    from the bed up, none overlapping another or the footprint's faces."""
    p = study["particles"]
    D, r, count = p["diameter"], 0.5 * p["diameter"], p["count"]
    x0, x1, y0, y1 = footprint(study)
    lo, hi = np.array([x0 + r, y0 + r]), np.array([x1 - r, y1 - r])
    per_layer = max(1, int(LAYER_FILL * (x1 - x0) * (y1 - y0) / (np.pi * r * r)))
    rng = np.random.default_rng(seed)
    layers, placed = [], 0
    while placed < count:
        xy = _layer(rng, lo, hi, D, min(per_layer, count - placed))
        z = r + len(layers) * LAYER_PITCH * D + rng.uniform(0.0, LAYER_JITTER * D, len(xy))
        layers.append(np.column_stack([xy, z]))
        placed += len(xy)
    return np.concatenate(layers)


def settle_plan(study: dict, positions: np.ndarray, gravity: float, slope_deg: float,
                diameters: np.ndarray | None = None) -> dict:
    """What the settle stage of the deck needs and case.json records: the mould (gate at
    block_front; rear and side faces of the footprint where they are not the domain's own
    walls), the poured column and the free-fall time of its top grain along the bed normal,
    the earliest the settled state can be checked."""
    g, p = study["geometry"], study["particles"]
    x0, x1, y0, y1 = footprint(study)
    D = p["diameter"] if diameters is None else float(np.max(diameters))
    r = 0.5 * D
    top = float(positions[:, 2].max() + r)
    solid = (len(positions) * np.pi * D**3 / 6.0 if diameters is None
             else float(np.sum(np.pi * np.asarray(diameters) ** 3 / 6.0)))
    g_normal = gravity * np.cos(np.radians(slope_deg))
    fall = float(np.sqrt(2.0 * max(top - 2.0 * r, r) / g_normal))
    tiny = 1e-9 * g["length"]
    return {
        "gate_x": x1,
        "rear_x": x0 if x0 > tiny else None,
        "side_y": [y0, y1] if y0 > tiny else None,
        "column_height": top,
        "layers": int(round((positions[:, 2].max() - r) / (LAYER_PITCH * D))) + 1,
        "column_solid_fraction": float(solid / ((x1 - x0) * (y1 - y0) * top)),
        "fall_time": fall,
        "solid_volume": float(solid),
        "area": (x1 - x0) * (y1 - y0),
    }
