"""Coarse-graining kernels: the weight a grain at distance r gives a point, in d dimensions.

The kernels of MercuryCG (Weinhart, Thornton, Luding & Bokhove 2012, Granular Matter 14:289;
Weinhart, Labra, Luding & Ooi 2016, Powder Technol. 293:138), with its convention for the
width ``w``:

* ``gauss``: ``phi = (2 pi w^2)^(-d/2) exp(-r^2 / (2 w^2))``, cut off at ``3 w`` along each
  axis (``w`` is the standard deviation along each axis). The cut is a cube rather than
  MercuryCG's sphere of radius ``3 w`` so that the kernel stays a product of 1-D factors, which
  is what makes it fast (:mod:`slitflow.fields.spread`); it keeps 99.2 % of the Gaussian's
  mass in 3-D against the sphere's 97.1 %, and the weights are normalised anyway;
* ``lucy``: Lucy's polynomial (Lucy 1977, Astron. J. 82:1013), ``phi = N_d (1 + 3 q)(1 - q)^3``
  with ``q = r / w`` for ``r < w`` (``w`` is the cutoff; the standard deviation along an axis
  is 0.31 w in 1-D, 0.30 w in 2-D and 0.29 w in 3-D), ``N_1 = 5 / (4 w)``,
  ``N_2 = 5 / (pi w^2)``, ``N_3 = 105 / (16 pi w^3)``;
* ``heaviside``: ``phi = 1 / V_d(w)`` for ``r < w`` (a uniform ball of radius ``w``; ``V_1 =
  2 w``, ``V_2 = pi w^2``, ``V_3 = 4 pi w^3 / 3``).

``d`` is the number of resolved axes of the grid: the averaged-out axes are integrated out
exactly (MercuryCG's ``LucyXZ`` and the like), so a kernel is normalised in the resolved
dimensions only. On the grid the weights are normalised again per grain
(:mod:`slitflow.fields.spread`), so the analytic prefactors matter only where no boundary is
near and the grid is fine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["KERNELS", "Kernel", "get_kernel"]


@dataclass(frozen=True)
class Kernel:
    """One kernel family: its name, its cutoff radius as a multiple of ``w``, its profile."""

    name: str
    cutoff_over_width: float

    def cutoff(self, w: float) -> float:
        """Radius beyond which the kernel is zero [m]."""
        return self.cutoff_over_width * w

    @property
    def separable(self) -> bool:
        """A product of 1-D factors, one per axis (:meth:`factor`)."""
        return self.name == "gauss"

    def factor(self, d2: np.ndarray, w: float) -> np.ndarray:
        """The 1-D factor [1/m] of a separable kernel at squared distances ``d2`` along an
        axis."""
        c = self.cutoff(w)
        return np.where(d2 < c * c, np.exp(d2 * (-0.5 / (w * w))) / math.sqrt(
            2.0 * math.pi * w * w), 0.0)

    def __call__(self, r2: np.ndarray, w: float, d: int) -> np.ndarray:
        """Kernel values [1/m^d] at squared distances ``r2`` [m^2] in ``d`` dimensions (for
        the Gaussian: on the axes; off them its cube cut is :meth:`factor`'s). The profile is
        evaluated inside the cutoff only (most of a window of cells lies outside it)."""
        c = self.cutoff(w)
        r2 = np.asarray(r2, dtype=float)
        out = np.zeros(r2.shape)
        inside = r2 < c * c
        r = r2[inside]
        if self.name == "gauss":
            out[inside] = np.exp(r * (-0.5 / (w * w))) * (2.0 * math.pi * w * w) ** (-0.5 * d)
        elif self.name == "lucy":
            q = np.sqrt(r) * (1.0 / w)
            norm = {1: 5.0 / (4.0 * w), 2: 5.0 / (math.pi * w * w),
                    3: 105.0 / (16.0 * math.pi * w**3)}[d]
            out[inside] = norm * (1.0 + 3.0 * q) * (1.0 - q) ** 3
        else:
            vol = {1: 2.0 * w, 2: math.pi * w * w, 3: 4.0 * math.pi * w**3 / 3.0}[d]
            out[inside] = 1.0 / vol
        return out


KERNELS: dict[str, Kernel] = {
    "gauss": Kernel("gauss", 3.0),
    "lucy": Kernel("lucy", 1.0),
    "heaviside": Kernel("heaviside", 1.0),
}


def get_kernel(name: str) -> Kernel:
    """The kernel named ``name`` (``KeyError`` for another name; the CLI offers the choices)."""
    return KERNELS[name]
