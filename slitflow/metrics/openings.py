"""Metrics per opening of a barrier given by its openings (``barrier.openings``).

Passed mass per opening: LIGGGHTS' ``fix massflow/mesh`` lists every grain that crosses the
gauge plane with its position there (``post/passed_particles.txt``). A grain is given to the
opening whose rectangle (in y and z) contains its (y, z) at the gauge, else to the nearest one
(Euclidean distance from the point to the rectangle in the y-z plane). The gauge lies
``geometry.gauge_offset`` downstream of the barrier, so a grain that left a window above the bed
may have fallen by then: the assignment is exact for openings apart in y, and for openings
stacked in z it gives the lower one the grains that dropped below the upper one's sill. Every
passed grain is given to exactly one opening, so the per-opening masses add up to the passed
mass of the list. A grain's mass is the D sphere's scaled by (d / D)^3 for one grain size, and
pi d^3 rho / 6 from its own listed diameter d for a grain-size distribution.

Arch per opening: the paper's arch metric (Sec. 3) applied to one opening's window -- the
grains (every size class, types 1..K) whose centres are inside the opening's y range, in the
slit window in x
(:meth:`slitflow.metrics.core.SlitGeometry.window`) and between the opening's sill and lintel,
in ``n_intervals`` intervals over the opening's height, at the last dump frame. The arch height
is the top of the halted, occupied intervals (contiguous from the sill, or the highest, as the
case's arch), over the opening's height.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from slitflow import physics
from slitflow.folders import Derived
from slitflow.metrics import core
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.tables import case_geometry, grain_types


def openings_of(cj: dict) -> list[tuple[float, float, float, float]]:
    """The declared openings (y_low, y_high, z_low, z_high) [m] of a case; [] for a slit or a
    closed barrier."""
    return [tuple(float(v) for v in o) for o in Derived.of(cj).barrier.openings]


def assign(y, z, openings: Sequence[Sequence[float]]) -> np.ndarray:
    """Index of the opening each point (y, z) is given to: the one containing it, else the
    nearest (distance to the rectangle); ties go to the first."""
    y, z = np.asarray(y, float), np.asarray(z, float)
    dist = np.empty((len(openings), y.size))
    for k, (y0, y1, z0, z1) in enumerate(openings):
        dy = np.maximum(np.maximum(y0 - y, y - y1), 0.0)
        dz = np.maximum(np.maximum(z0 - z, z - z1), 0.0)
        dist[k] = np.hypot(dy, dz)
    return np.argmin(dist, axis=0) if y.size else np.zeros(0, np.int64)


def passed_by_opening(y, z, mass, openings: Sequence[Sequence[float]]) -> np.ndarray:
    """Passed mass [kg] per opening, from each passed grain's ``mass``."""
    k = assign(y, z, openings)
    m = np.asarray(mass, float)
    return np.bincount(k, weights=m, minlength=len(openings)).astype(float)


def passed_masses(cj: dict, diameter) -> np.ndarray:
    """Mass [kg] of each passed grain from its listed diameter: ``grain_mass (d / D)^3`` for
    one grain size (exact for d = D), and the sphere of diameter d at ``particles.density``
    for a distribution (whose ``grain_mass`` is the D50 sphere's)."""
    d = np.asarray(diameter, float)
    derived = Derived.of(cj)
    if derived.grading is not None:
        return physics.sphere_mass(d, float(cj["parameters"]["particles"]["density"]))
    return float(derived.grain_mass) * (d / case_geometry(cj)[1]) ** 3


def arch_by_opening(columns: dict, geom: core.SlitGeometry,
                    openings: Sequence[Sequence[float]], cfg: MetricsConfig = DEFAULT,
                    n_types: int = 1) -> np.ndarray:
    """Arch height over the opening's height, per opening, from one frame's columns; the
    grains are types 1..``n_types`` (a rough bed's fixed grains are the walls' type)."""
    g = (np.asarray(columns["type"]) <= n_types if "type" in columns
         else np.ones(len(columns["x"]), bool))
    x, y, z, m = (np.asarray(columns[c], float)[g] for c in ("x", "y", "z", "mass"))
    v2 = sum(np.asarray(columns[c], float)[g] ** 2 for c in ("vx", "vy", "vz"))
    ke = 0.5 * m * v2
    if cfg.ke_rotational and all(c in columns for c in ("omegax", "omegay", "omegaz")):
        r = np.asarray(columns["radius"], float)[g]
        w2 = sum(np.asarray(columns[c], float)[g] ** 2 for c in ("omegax", "omegay", "omegaz"))
        ke = ke + 0.2 * m * r ** 2 * w2
    xlo, xhi = geom.window(cfg)
    n = cfg.n_intervals
    out = np.full(len(openings), math.nan)
    for k, (y0, y1, z0, z1) in enumerate(openings):
        sel = (y >= y0) & (y <= y1) & (x >= xlo) & (x <= xhi) & (z >= z0) & (z <= z1)
        idx = np.minimum(((z[sel] - z0) / ((z1 - z0) / n)).astype(int), n - 1)
        count = np.bincount(idx, minlength=n)
        halted = core.halted_intervals(count, np.bincount(idx, weights=ke[sel], minlength=n),
                                       cfg)
        out[k] = core.arch_top(halted, cfg) / n
    return out


def opening_rows(cj: dict, passed, final, released_mass: float, cfg: MetricsConfig = DEFAULT
                 ) -> list[dict]:
    """One dict per opening: its rectangle, passed mass, percentage of the released mass and
    arch height (NaN without a last frame). ``passed`` is the passed-grain table (or None)."""
    openings = openings_of(cj)
    geom, _ = case_geometry(cj)
    if passed is not None and len(passed):
        masses = passed_by_opening(passed["y"], passed["z"],
                                   passed_masses(cj, passed["diameter"]), openings)
    else:
        masses = np.zeros(len(openings))
    arch = (arch_by_opening(final.columns, geom, openings, cfg, grain_types(cj))
            if final is not None else np.full(len(openings), math.nan))
    return [{"opening": k + 1, "y_low": o[0], "y_high": o[1], "z_low": o[2], "z_high": o[3],
             "passed_mass": float(masses[k]),
             "pct_passed": 100.0 * float(masses[k]) / released_mass,
             "arch_height_over_H": float(arch[k])}
            for k, o in enumerate(openings)]


def opening_columns(rows: list[dict]) -> dict:
    """The metrics.csv columns of the per-opening rows: passed_mass_o<k>, pct_passed_o<k>,
    arch_height_o<k> (k from 1)."""
    out = {}
    for r in rows:
        k = r["opening"]
        out[f"passed_mass_o{k}"] = r["passed_mass"]
        out[f"pct_passed_o{k}"] = r["pct_passed"]
        out[f"arch_height_o{k}"] = r["arch_height_over_H"]
    return out
