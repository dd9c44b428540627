"""Grain fields: mass, momentum and kinetic-stress densities, and the quantities built on them.

With ``psi_i`` grain ``i``'s normalised kernel (:mod:`slitflow.fields.spread`), following
Weinhart, Thornton, Luding & Bokhove (2012, Granular Matter 14:289) and Goldhirsch (2010,
Granular Matter 12:239):

* density ``rho = sum_i m_i psi_i`` [kg/m3]; solid fraction ``phi = sum_i V_i psi_i`` with
  ``V_i = 4 pi r_i^3 / 3`` (the volume density of the grains' centres, not the volume of the
  spheres cut by the cell);
* momentum density ``j = sum_i m_i v_i psi_i`` and velocity ``V = j / rho`` [m/s];
* kinetic stress ``sigma^k = sum_i m_i (v_i - V)(v_i - V) psi_i`` [Pa], with the fluctuation
  taken against the field velocity at the point, not at the grain; it equals
  ``sum_i m_i v_i v_i psi_i - j j / rho`` exactly, which is how it is summed (one pass);
* granular temperature ``T = tr(sigma^k) / (3 rho)`` [m2/s2] (the mean square velocity
  fluctuation per component).

Stress is positive in compression (Weinhart et al. 2012): the balance of momentum reads
``d(j)/dt + div(j V) = -div(sigma) + rho g``.
"""

from __future__ import annotations

import math

import numpy as np

from slitflow.fields.boundary import Domain
from slitflow.fields.grid import Grid
from slitflow.fields.kernels import Kernel
from slitflow.fields.spread import spread

__all__ = ["TENSOR", "GrainFields", "grain_fields"]

#: The six components of a symmetric tensor, in this order everywhere (NetCDF names end in
#: them; VTK's symmetric-tensor order is xx yy zz xy yz xz, see :mod:`slitflow.fields.vti`).
TENSOR = ("xx", "yy", "zz", "xy", "xz", "yz")
_PAIRS = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]


class GrainFields:
    """The grain sums of one frame on a grid: ``density``, ``solid_fraction``, ``momentum``
    ``(3, ...)``, ``velocity`` ``(3, ...)`` (NaN where there is no mass), ``kinetic_stress``
    ``(6, ...)`` in :data:`TENSOR` order, ``temperature``; arrays ``[ix, iy, iz]``."""

    def __init__(self, sums: np.ndarray) -> None:
        self.density = sums[0]
        self.momentum = sums[1:4]
        second = sums[4:10]
        self.solid_fraction = sums[10]
        with np.errstate(divide="ignore", invalid="ignore"):
            has = self.density > 0.0
            inv = np.where(has, 1.0 / np.where(has, self.density, 1.0), 0.0)
            self.velocity = np.where(has, self.momentum * inv, np.nan)
            ks = np.stack([second[k] - self.momentum[a] * self.momentum[b] * inv
                           for k, (a, b) in enumerate(_PAIRS)])
            self.kinetic_stress = ks
            self.temperature = np.where(has, (ks[0] + ks[1] + ks[2]) * inv / 3.0, np.nan)


def grain_values(pos: np.ndarray, vel: np.ndarray, mass: np.ndarray, radius: np.ndarray
                 ) -> np.ndarray:
    """``(N, 11)``: what each grain carries: m, m v (3), m v v (6 in :data:`TENSOR` order), V."""
    m = mass[:, None]
    second = np.column_stack([vel[:, a] * vel[:, b] for a, b in _PAIRS]) * m
    volume = 4.0 * math.pi * radius**3 / 3.0
    return np.column_stack([mass, m * vel, second, volume])


def grain_fields(pos: np.ndarray, vel: np.ndarray, mass: np.ndarray, radius: np.ndarray,
                 grid: Grid, kernel: Kernel, w: float, domain: Domain) -> GrainFields:
    """The grain fields of one frame (positions, velocities [m/s], masses [kg], radii [m])."""
    sums = spread(pos, grain_values(pos, vel, mass, radius), grid, kernel, w, domain)
    return GrainFields(sums)
