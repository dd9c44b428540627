"""A rough bed: a monolayer of fixed grains resting on the channel floor (``geometry.bed``).

Granular chute studies roughen the base with glued grains (e.g. Silbert et al. 2001, Phys.
Rev. E 64, 051302) because a flat wall lets the bottom layer slide and roll freely. Here the bed
grains sit on the sites of a hexagonal close-packed monolayer of spacing ``bed_diameter`` (centres
at z = d/2), of which a seeded random subset is kept so that the discs cover ``bed_coverage``
of the floor (the full lattice covers pi / (2 sqrt 3) = 0.9069). No grain touches the barrier
(sites within d/2 of its x span are left out) or a side, back or end wall.

In the deck the bed grains are atoms of the walls' type (2 for one grain size, K + 1 for a
distribution in K size classes), after the released grains, in
the group ``bed``: ``fix freeze`` makes LIGGGHTS' granular pair styles treat them as of infinite
mass, and they are left out of the integration, so they never move. Why the walls' type: a
moving grain meets a frozen grain with the effective mass of a wall contact (its own mass m,
not m/2), and the grain-wall properties are the ones whose damping slitflow solves for that
mass, so a grain-bed impact has ``contact.restitution_wall`` exactly; with the grain-grain
properties (solved for m/2) a linear contact at e = 0.2 would rebound from the bed at 0.07. The
bed is part of the channel, with the channel's friction and rolling friction. Everything that
counts grains -- released, retained and passed mass, the halt energy, the approach gauge, the
dumps -- uses the group ``flow`` of the moving grains.
"""

from __future__ import annotations

import math

import numpy as np

HEX_COVERAGE = math.pi / (2.0 * math.sqrt(3.0))  # area fraction of the close-packed monolayer


def bed_sites(length: float, width: float, d: float, gap: tuple[float, float]) -> np.ndarray:
    """Centres (n x 3) of the close-packed monolayer on the floor, none within d/2 of the walls
    or of the barrier's x span ``gap`` = (x_low, x_high)."""
    r = 0.5 * d
    dx = d * math.sqrt(3.0) / 2.0  # row pitch along x
    rows = np.arange(r, length - r + 1e-12, dx)
    out = []
    for k, x in enumerate(rows):
        if gap[0] - r < x < gap[1] + r:
            continue
        y = np.arange(r + (r if k % 2 else 0.0), width - r + 1e-12, d)
        out.append(np.column_stack([np.full(y.size, x), y, np.full(y.size, r)]))
    return np.concatenate(out) if out else np.zeros((0, 3))


def bed_positions(length: float, width: float, d: float, coverage: float,
                  gap: tuple[float, float], seed: int) -> np.ndarray:
    """The bed grains: ``coverage / HEX_COVERAGE`` of the sites, drawn with ``seed``, in site
    order (so the same seed gives the same bed byte for byte)."""
    sites = bed_sites(length, width, d, gap)
    n = int(round(min(1.0, coverage / HEX_COVERAGE) * len(sites)))
    keep = np.sort(np.random.default_rng(seed).choice(len(sites), size=n, replace=False))
    return sites[keep]


def append_bed(data: bytes, bed: np.ndarray, d: float, density: float,
               bed_type: int) -> tuple[bytes, int]:
    """The data file ``data`` with the bed grains appended as atoms of ``bed_type`` after its
    own; returns it and the id of the first bed grain. ``bed_type`` is the walls' atom type
    (``wall_type`` of the deck, the last type of the data file and of every per-type-pair
    property table), so that a grain-bed contact has the grain-wall properties."""
    lines = data.decode("ascii").splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.endswith(" atoms"))
    n = int(lines[k].split()[0])
    lines[k] = f"{n + len(bed)} atoms"
    if "Atoms" not in lines:  # an empty box (an inflow): the bed is its only atoms
        lines += ["", "Atoms", ""]
    lines += [f"{n + 1 + i} {bed_type} {d!r} {density!r} {x!r} {y!r} {z!r}"
              for i, (x, y, z) in enumerate(bed.tolist())]
    return ("\n".join(lines) + "\n").encode("ascii"), n + 1
