"""Grain-size distributions: the mass-passing curve, its size classes, the seeded draw.

Every distribution is a curve of *mass fraction passing* F(D) between the bounds D_min and
D_max, the way a geotechnical laboratory reports a sieve analysis (ASTM D6913, ISO 17892-4):

* ``uniform``: F linear in D on [D_min, D_max] (equal mass per size interval);
* ``lognormal``: ln D normal by mass with median ln D50 and standard deviation ``spread``,
  truncated to [D_min, D_max] and renormalised (with bounds symmetric about D50 in log size,
  the truncated curve's D50 is D50 itself);
* ``sieve``: the laboratory's points (size, mass fraction passing), interpolated linearly in
  log size, the first and last sizes bounding it (passing rescaled to 0 and 1 there).

The curve is represented by ``particles.size_classes`` classes with edges geometric between
the bounds; every grain of class k has the one diameter D_k, the class's number-weighted
volume mean ``D_k^3 = w_k / int_k dF / D^3`` (w_k the class's mass fraction), which keeps both
the mass and the number of grains per unit mass of the class. The grains then are K discrete
sizes, LIGGGHTS atom types 1..K, and the per-type-pair contact tables are exact for every pair
of sizes that can meet (``docs/deck.md`` says why this beats continuous sizes with binned
tables).

The released mass is the target: :func:`draw` picks class indices with the number
probabilities ``q_k ~ w_k / m_k`` until their mass first reaches it, so the count follows.
D10, D50, D90 are by mass (the size below which 10, 50, 90 % of the mass lies).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slitflow import physics

MONODISPERSE = "monodisperse"
KINDS = ("uniform", "lognormal", "sieve")
#: Largest solid fraction of the released block a distribution may ask for: below the random
#: close packing of a graded sphere mix (0.64 monodisperse, higher when graded).
MAX_SOLID_FRACTION = 0.6
_SUB = 400  # quadrature points per class
_SEED_STREAM = 0x67726164  # the draw's own random stream beside the packing's


def is_graded(particles: dict) -> bool:
    """True when ``[particles]`` asks for a distribution rather than one diameter."""
    return particles.get("distribution", MONODISPERSE) != MONODISPERSE


def bounds(p: dict) -> tuple[float, float]:
    """(D_min, D_max) [m] of the curve."""
    if p["distribution"] == "sieve":
        return float(p["sieve_sizes"][0]), float(p["sieve_sizes"][-1])
    return float(p["d_min"]), float(p["d_max"])


def passing(p: dict, d: np.ndarray) -> np.ndarray:
    """Mass fraction passing F(d) of the study's curve, for sizes ``d`` inside its bounds."""
    d = np.asarray(d, float)
    lo, hi = bounds(p)
    kind = p["distribution"]
    if kind == "uniform":
        f = (d - lo) / (hi - lo)
    elif kind == "lognormal":
        s = float(p["spread"])

        def cdf(x):
            z = (np.log(x) - math.log(p["d50"])) / (s * math.sqrt(2.0))
            return 0.5 * (1.0 + _erf(z))

        a, b = cdf(np.float64(lo)), cdf(np.float64(hi))
        f = (cdf(d) - a) / (b - a)
    elif kind == "sieve":
        sizes = np.log(np.asarray(p["sieve_sizes"], float))
        pp = np.asarray(p["sieve_passing"], float)
        f = (np.interp(np.log(d), sizes, pp) - pp[0]) / (pp[-1] - pp[0])
    else:
        raise ValueError(f"unknown distribution {kind!r}")
    return np.clip(f, 0.0, 1.0)


def _erf(z: np.ndarray) -> np.ndarray:
    return np.vectorize(math.erf, otypes=[float])(z)


@dataclass(frozen=True)
class Grading:
    """The size classes of a distribution: edges [m] (K + 1), representative diameters D_k
    [m], mass fractions w_k, and the number probabilities q_k of a drawn grain."""

    kind: str
    edges: tuple[float, ...]
    diameters: tuple[float, ...]
    mass_fractions: tuple[float, ...]
    number_fractions: tuple[float, ...]

    @property
    def classes(self) -> int:
        return len(self.diameters)


def grading(p: dict) -> Grading:
    """The :class:`Grading` of a resolved ``[particles]`` section with a distribution."""
    lo, hi = bounds(p)
    k = int(p["size_classes"])
    edges = np.geomspace(lo, hi, k + 1)
    diam, w = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sub = np.geomspace(a, b, _SUB + 1)
        df = np.diff(passing(p, sub))
        mid = np.sqrt(sub[:-1] * sub[1:])
        wk = float(df.sum())
        inv = float((df / mid**3).sum())
        w.append(wk)
        diam.append(float((wk / inv) ** (1.0 / 3.0)) if wk > 0.0 else float(math.sqrt(a * b)))
    w_arr = np.asarray(w) / sum(w)
    n = w_arr / np.asarray(diam) ** 3
    return Grading(p["distribution"], tuple(map(float, edges)), tuple(diam),
                   tuple(map(float, w_arr)), tuple(map(float, n / n.sum())))


def target_mass(p: dict) -> float:
    """The released mass [kg]: ``particles.mass``, or ``count`` spheres of ``diameter`` (the
    Table-1 block: 7640 x 1.309 kg = 10 000 kg)."""
    if p.get("mass") is not None:
        return float(p["mass"])
    return p["count"] * physics.sphere_mass(p["diameter"], p["density"])


def draw(p: dict, seed: int) -> np.ndarray:
    """Class index (0..K-1) of every released grain, in draw order: seeded, and stopping at
    the first grain whose cumulative mass reaches :func:`target_mass`."""
    g = grading(p)
    masses = np.array([physics.sphere_mass(d, p["density"]) for d in g.diameters])
    q = np.asarray(g.number_fractions)
    target = target_mass(p)
    rng = np.random.default_rng([seed, _SEED_STREAM])
    mean = float(q @ masses)
    out: list[np.ndarray] = []
    total = 0.0
    while True:
        batch = rng.choice(g.classes, size=max(64, int(1.05 * (target - total) / mean) + 64),
                           p=q)
        cum = total + np.cumsum(masses[batch])
        hit = np.flatnonzero(cum >= target)
        if len(hit):
            out.append(batch[: hit[0] + 1])
            return np.concatenate(out)
        out.append(batch)
        total = float(cum[-1])


def mass_percentile(diameters: np.ndarray, masses: np.ndarray, q: float) -> float:
    """Size [m] below which the fraction ``q`` of the mass lies, for grains of discrete sizes:
    the cumulative mass taken at the middle of each size's step, interpolated in log size."""
    d = np.asarray(diameters, float)
    m = np.asarray(masses, float)
    sizes = np.unique(d)
    msum = np.array([m[d == s].sum() for s in sizes])
    cum = (np.cumsum(msum) - 0.5 * msum) / msum.sum()
    return float(np.exp(np.interp(q, cum, np.log(sizes))))


def curve_percentile(p: dict, q: float) -> float:
    """Size [m] below which the fraction ``q`` of the mass lies on the input curve."""
    lo, hi = bounds(p)
    d = np.geomspace(lo, hi, 4001)
    return float(np.exp(np.interp(q, passing(p, d), np.log(d))))


def reference_diameter(p: dict) -> float:
    """D50 of the curve for a distribution, else ``diameter``: the length slit widths
    (``sweep.slit_over_r``: S over D50/2) and the metrics' lengths in D are measured in."""
    return curve_percentile(p, 0.5) if is_graded(p) else float(p["diameter"])


def summary(p: dict, classes: np.ndarray) -> dict:
    """What ``case.json`` records of the released grains: D10, D50, D90 (by mass), the
    bounds, and the count and mass per size class (atom types 1..K)."""
    g = grading(p)
    diam = np.asarray(g.diameters)[classes]
    masses = np.array([physics.sphere_mass(d, p["density"]) for d in g.diameters])[classes]
    counts = np.bincount(classes, minlength=g.classes)
    present = np.asarray(g.diameters)[counts > 0]
    return {
        "distribution": g.kind,
        "percentiles_by": "mass",
        "d10": mass_percentile(diam, masses, 0.1),
        "d50": mass_percentile(diam, masses, 0.5),
        "d90": mass_percentile(diam, masses, 0.9),
        "d_min": float(present.min()),
        "d_max": float(present.max()),
        "curve": {"d10": curve_percentile(p, 0.1), "d50": curve_percentile(p, 0.5),
                  "d90": curve_percentile(p, 0.9), "d_min": bounds(p)[0],
                  "d_max": bounds(p)[1]},
        "target_mass": target_mass(p),
        "released_mass": float(masses.sum()),
        "count": int(len(classes)),
        "classes": [
            {"type": k + 1, "diameter": g.diameters[k], "lo": g.edges[k], "hi": g.edges[k + 1],
             "mass_fraction_curve": g.mass_fractions[k], "count": int(counts[k]),
             "mass": float(masses[classes == k].sum())}
            for k in range(g.classes)
        ],
    }


def _only_with(p: dict, names: tuple[str, ...], kinds: str) -> list[str]:
    return [f"particles.{n} = {p[n]!r}: only used with particles.distribution = {kinds}"
            for n in names if p.get(n) is not None]


def problems(study: dict) -> list[str]:
    """Consistency of a distribution with the rest of the study, one line per problem."""
    p, g = study["particles"], study["geometry"]
    kind = p["distribution"]
    if kind == MONODISPERSE:
        return _only_with(p, ("d_min", "d_max", "d50", "spread", "sieve_sizes",
                              "sieve_passing", "mass"), "'uniform', 'lognormal' or 'sieve'")
    out = []
    block = study.get("release", {}).get("mode", "block") == "block"
    if p["packing"] == "lattice" and block:
        out.append(f"particles.packing = 'lattice': the lattice is monodisperse; "
                   f"particles.distribution = {kind!r} needs packing = 'settled'")
    if kind == "sieve":
        out += _only_with(p, ("d_min", "d_max", "d50", "spread"), "'uniform' or 'lognormal' "
                          "(a sieve curve is bounded by its first and last sizes)")
        sizes, frac = p.get("sieve_sizes"), p.get("sieve_passing")
        if sizes is None or frac is None:
            return out + ["particles.sieve_sizes and particles.sieve_passing: both are "
                          "required with distribution = 'sieve'"]
        if len(sizes) != len(frac) or len(sizes) < 2:
            return out + [f"particles.sieve_passing: must have one value per sieve size "
                          f"({len(sizes)} sizes, {len(frac)} values), at least two"]
        if any(b <= a for a, b in zip(sizes, sizes[1:], strict=False)):
            out.append(f"particles.sieve_sizes = {list(sizes)}: must increase strictly")
        if any(b <= a for a, b in zip(frac, frac[1:], strict=False)):
            out.append(f"particles.sieve_passing = {list(frac)}: not monotone; the mass "
                       f"fraction passing must increase strictly with the sieve size")
        if any(not 0.0 <= f <= 1.0 for f in frac):
            out.append(f"particles.sieve_passing = {list(frac)}: fractions must be in [0, 1]")
        if out:
            return out
    else:
        out += _only_with(p, ("sieve_sizes", "sieve_passing"), "'sieve'")
        need = ("d_min", "d_max") + (("d50", "spread") if kind == "lognormal" else ())
        missing = [n for n in need if p.get(n) is None]
        if missing:
            return out + [f"particles.{n}: required with distribution = {kind!r}"
                          for n in missing]
        if p["d_min"] >= p["d_max"]:
            return out + [f"particles.d_min = {p['d_min']}: must be < particles.d_max = "
                          f"{p['d_max']}"]
        if kind == "lognormal" and not p["d_min"] < p["d50"] < p["d_max"]:
            return out + [f"particles.d50 = {p['d50']}: must lie inside (d_min, d_max) = "
                          f"({p['d_min']}, {p['d_max']})"]
    if out:
        return out
    if not block:  # an inflow inserts the grains: no block for them to fit
        return out
    lo, hi = bounds(p)
    for name in ("block_length", "block_width", "block_height"):
        if g[name] < 2.0 * hi:
            out.append(f"geometry.{name} = {g[name]}: must be >= 2 D_max = {2.0 * hi:g} m "
                       f"(the largest grain of the distribution)")
    solid = target_mass(p) / p["density"]
    phi = solid / (g["block_length"] * g["block_width"] * g["block_height"])
    if phi > MAX_SOLID_FRACTION:
        field = "particles.mass" if p.get("mass") is not None else "particles.count"
        out.append(f"{field}: the released mass {target_mass(p):.6g} kg does not fit the block "
                   f"(solid fraction {phi:.3f} > {MAX_SOLID_FRACTION}); at most "
                   f"{MAX_SOLID_FRACTION * solid / phi * p['density']:.6g} kg")
    return out
