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
from dataclasses import replace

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


def passed_curves(t, passed, masses, openings: Sequence[Sequence[float]]) -> np.ndarray | None:
    """Passed mass [kg] through each opening at the times ``t`` (openings x len(t)): the
    grains of the passed list summed in the order they crossed the gauge. None when the list
    has no crossing times (a deck written without ``writeTime``)."""
    t = np.asarray(t, float)
    if passed is None or "time" not in passed:
        return None
    k = assign(passed["y"], passed["z"], openings)
    crossed = np.asarray(passed["time"], float)
    m = np.asarray(masses, float)
    out = np.zeros((len(openings), t.size))
    for j in range(len(openings)):
        sel = k == j
        order = np.argsort(crossed[sel], kind="stable")
        when, cum = crossed[sel][order], np.cumsum(m[sel][order])
        n = np.searchsorted(when, t, side="right")
        out[j] = np.where(n > 0, cum[np.maximum(n - 1, 0)] if cum.size else 0.0, 0.0)
    return out


def opening_clogging(t, curve, grain_mass: float, arch: float, retained_ok: bool,
                     cfg: MetricsConfig = DEFAULT) -> tuple[bool, float]:
    """(jammed, t_clog) of one opening: the case's clogging rule
    (:func:`slitflow.metrics.core.is_jammed`, :func:`~slitflow.metrics.core.clog_time`)
    applied to the mass passed through that opening and its own arch height; the retention
    condition (``clog_min_retained``) is the barrier's, ``retained_ok``, since the deposit
    behind the barrier is one."""
    own = replace(cfg, clog_min_retained=0.0)
    jammed = retained_ok and core.is_jammed(t, curve, grain_mass, arch, own)
    return bool(jammed), (core.clog_time(t, curve, grain_mass, cfg) if jammed else math.nan)


def opening_rows(cj: dict, passed, final, released_mass: float, cfg: MetricsConfig = DEFAULT,
                 t=None) -> tuple[list[dict], np.ndarray | None]:
    """One dict per opening -- its rectangle, width, area, passed mass, percentage of the
    released mass, arch height over its height (NaN without a last frame), jammed and t_clog
    (from the passed list's crossing times on the series times ``t``) -- and the passed-mass
    curves of :func:`passed_curves` (None without crossing times or ``t``)."""
    openings = openings_of(cj)
    geom, _ = case_geometry(cj)
    curves = None
    if passed is not None and len(passed):
        grain = passed_masses(cj, passed["diameter"])
        masses = passed_by_opening(passed["y"], passed["z"], grain, openings)
        if t is not None:
            curves = passed_curves(t, passed, grain, openings)
    else:
        masses = np.zeros(len(openings))
        if t is not None:
            curves = np.zeros((len(openings), np.asarray(t).size))
    arch = (arch_by_opening(final.columns, geom, openings, cfg, grain_types(cj))
            if final is not None else np.full(len(openings), math.nan))
    grain_mass = float(Derived.of(cj).grain_mass)
    passed_total = float(masses.sum())
    retained_ok = (cfg.clog_min_retained <= 0
                   or 1.0 - passed_total / released_mass >= cfg.clog_min_retained)
    rows = []
    for k, o in enumerate(openings):
        jammed, t_clog = (math.nan, math.nan) if curves is None else opening_clogging(
            t, curves[k], grain_mass, float(arch[k]), retained_ok, cfg)
        rows.append({"opening": k + 1, "y_low": o[0], "y_high": o[1], "z_low": o[2],
                     "z_high": o[3], "width": o[1] - o[0], "area": (o[1] - o[0]) * (o[3] - o[2]),
                     "passed_mass": float(masses[k]),
                     "pct_passed": 100.0 * float(masses[k]) / released_mass,
                     "arch_height_over_H": float(arch[k]), "jammed": jammed, "t_clog": t_clog})
    return rows, curves


def opening_columns(rows: list[dict]) -> dict:
    """The metrics.csv columns of the per-opening rows (k from 1): passed_mass_o<k> [kg],
    pct_passed_o<k> [%], arch_height_over_Ho<k> (the arch height over opening k's height,
    H_o<k>), jammed_o<k> and t_clog_o<k> [s]."""
    out = {}
    for r in rows:
        k = r["opening"]
        out[f"passed_mass_o{k}"] = r["passed_mass"]
        out[f"pct_passed_o{k}"] = r["pct_passed"]
        out[f"arch_height_over_Ho{k}"] = r["arch_height_over_H"]
        out[f"jammed_o{k}"] = r["jammed"]
        out[f"t_clog_o{k}"] = r["t_clog"]
    return out
