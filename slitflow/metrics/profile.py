"""The set of values a profile likelihood does not reject, as computed: a union of pieces.

Why a set and not an interval: the profile deviance of a nonlinear function of the
coefficients (the critical width ``(logit p - b0) / b1`` of :mod:`slitflow.metrics.clogging`)
need not be convex, so the values within ``chi2_1(confidence)`` of the best fit can form
several disjoint pieces, and a piece can reach -inf or +inf. Like Fieller's interval of a ratio
of two estimates, the set of the critical width is unbounded on both sides exactly when the
denominator (the S/D coefficient) is not significantly different from 0 at the chosen level:
as ``x_c -> +-inf`` the constrained model tends to the model without S/D, so the profile
deviance tends to that model's deviance (:func:`scan_set` takes that limit as ``tail``).

Method (:func:`scan_set`): the function ``g(x) = D(x) - cut`` (negative inside the set) is
evaluated on a grid that covers the whole line, ``x = centre + scale tan(u)`` with ``u``
uniform in (-pi/2, pi/2), dense over the data and sparse far out (the outermost point lies
about 640 ``scale`` from the centre); each sign change between neighbouring grid points is a
crossing, refined by Brent's method; each sampled local minimum above the cut is searched by a
bounded minimisation for a dip below it between its neighbours (a piece narrower than the
grid step would otherwise be missed); beyond the last grid point on each side the set follows
the sign of ``tail``, and where the last grid point disagrees with it, the crossing is searched
outwards in growing steps. Limits: a piece narrower than the grid step that shows in no
sampled local minimum (an isolated sliver on a monotone stretch) can be missed; crossings are
located to ``xtol``; a tail's crossing beyond 10^8 ``scale`` is not searched (the set is then
reported as the grid shows it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import optimize

#: Grid points of the scan (odd: the centre is one of them).
GRID_POINTS = 121
#: A fit that fails (inf deviance) is above the cut; root finding sees this finite stand-in.
_BIG = 1e12


@dataclass(frozen=True)
class ProfileSet:
    """A union of disjoint closed pieces ``(low, high)``, sorted, with -inf/inf where a piece
    is unbounded; empty when nothing lies below the cut."""

    pieces: tuple[tuple[float, float], ...] = ()

    @property
    def low(self) -> float:
        """The smallest value of the set (-inf when unbounded below, NaN when empty)."""
        return self.pieces[0][0] if self.pieces else math.nan

    @property
    def high(self) -> float:
        """The largest value of the set (inf when unbounded above, NaN when empty)."""
        return self.pieces[-1][1] if self.pieces else math.nan

    @property
    def connected(self) -> bool:
        """True when the set is one piece (an interval, possibly open on a side)."""
        return len(self.pieces) == 1

    def __contains__(self, value: float) -> bool:
        return any(lo <= value <= hi for lo, hi in self.pieces)

    def text(self, spec: str = ".2f") -> str:
        """The set as written in ``design.csv``: ``[3.63, 4.10] ∪ [5.20, inf)``; a side that
        is unbounded has a round bracket and ``inf``; empty: ``∅``."""
        if not self.pieces:
            return "∅"

        def end(v: float) -> str:
            return ("-inf" if v < 0 else "inf") if math.isinf(v) else format(v, spec)

        return " ∪ ".join(f"{'(' if math.isinf(lo) else '['}{end(lo)}, "
                          f"{end(hi)}{')' if math.isinf(hi) else ']'}"
                          for lo, hi in self.pieces)


def _grid(centre: float, scale: float, n: int = GRID_POINTS) -> np.ndarray:
    u = np.linspace(-math.pi / 2, math.pi / 2, n + 2)[1:-1]
    return centre + scale * np.tan(u)


def _finite(g: Callable[[float], float]) -> Callable[[float], float]:
    def h(x: float) -> float:
        v = g(x)
        return min(v, _BIG) if not math.isnan(v) else _BIG
    return h


def _dips(h, xs: np.ndarray, vs: np.ndarray, xtol: float) -> list[float]:
    """Points below the cut found by a bounded minimisation around each sampled local minimum
    that lies above the cut."""
    found = []
    for k in range(1, len(xs) - 1):
        if 0 < vs[k] < vs[k - 1] and vs[k] <= vs[k + 1]:
            r = optimize.minimize_scalar(h, bounds=(xs[k - 1], xs[k + 1]), method="bounded",
                                         options={"xatol": xtol})
            if r.fun < 0:
                found.append(float(r.x))
    return found


def _tail_crossing(h, x_last: float, outward: float, scale: float, xtol: float) -> float | None:
    """The crossing beyond the last grid point when its side disagrees with the tail's: steps
    outward (4x each) until the sign changes, then Brent's method; None beyond 10^8 scale."""
    inner, v_inner, step = x_last, h(x_last), abs(x_last) + scale
    while step < 1e8 * scale:
        outer = inner + outward * step
        v_outer = h(outer)
        if (v_outer < 0) != (v_inner < 0):
            return float(optimize.brentq(h, *sorted((inner, outer)), xtol=xtol))
        inner, v_inner, step = outer, v_outer, step * 4
    return None


def scan_set(g: Callable[[float], float], *, centre: float, scale: float, tail: float,
             xtol: float = 1e-6) -> ProfileSet:
    """The set ``{x : g(x) <= 0}`` of a continuous ``g`` with limit ``tail`` at +-inf.

    Parameters
    ----------
    g
        ``D(x) - cut``: the profile deviance minus the cut (inf where the constrained fit
        fails, taken as above the cut).
    centre, scale
        Where the data are and how wide they spread: the grid is dense within a few ``scale``
        of ``centre``.
    tail
        The limit of ``g`` at -inf and +inf (negative: both tails are inside the set).
    xtol
        Absolute tolerance of every crossing.

    Returns
    -------
    ProfileSet
        The pieces, in order (method and limits: module docstring).
    """
    h = _finite(g)
    xs = _grid(centre, scale)
    vs = np.array([h(x) for x in xs])
    extra = _dips(h, xs, vs, xtol)
    if extra:
        xs = np.concatenate([xs, extra])
        order = np.argsort(xs)
        xs, vs = xs[order], np.concatenate([vs, [h(x) for x in extra]])[order]
    inside = vs < 0
    far_in = tail < 0
    # (position, entering the set?) of every crossing, left to right
    crossings = []
    if inside[0] != far_in:
        at = _tail_crossing(h, xs[0], -1.0, scale, xtol)
        if at is not None:
            crossings.append((at, bool(inside[0])))
    start_in = far_in if crossings or inside[0] == far_in else bool(inside[0])
    for k in np.flatnonzero(inside[1:] != inside[:-1]):
        at = float(optimize.brentq(h, xs[k], xs[k + 1], xtol=xtol))
        crossings.append((at, bool(inside[k + 1])))
    if inside[-1] != far_in:
        at = _tail_crossing(h, xs[-1], 1.0, scale, xtol)
        if at is not None:
            crossings.append((at, far_in))
    pieces, opened = [], (-math.inf if start_in else None)
    for at, entering in crossings:
        if entering and opened is None:
            opened = at
        elif not entering and opened is not None:
            pieces.append((opened, at))
            opened = None
    if opened is not None:
        pieces.append((opened, math.inf))
    return ProfileSet(tuple((float(a), float(b)) for a, b in pieces))
