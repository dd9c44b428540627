"""Quantities derived from the coarse-grained fields: stress invariants, the inertial number,
the friction coefficient, and the channel's depth-averaged quantities.

With the total stress ``sigma = sigma^k + sigma^c`` (compression positive):

* pressure ``p = tr(sigma) / 3`` and deviatoric invariant ``tau = sqrt(s:s / 2)`` with
  ``s = sigma - p I`` (the second invariant ``J2 = tau^2``) [Pa];
* shear rate ``gamma_dot = sqrt(2 D':D')`` with ``D = (grad V + grad V^T) / 2`` and ``D'`` its
  deviator (``gamma_dot`` of a simple shear ``V_x = gamma_dot z``) [1/s], from centred
  differences on the grid along the resolved axes (zero along an averaged axis);
* inertial number ``I = gamma_dot d / sqrt(p / rho_s)`` (GDR MiDi 2004, Eur. Phys. J. E 14:341;
  da Cruz et al. 2005, Phys. Rev. E 72:021309) with ``d`` the D50 and ``rho_s`` the grains'
  density, and friction coefficient ``mu = tau / p`` (Jop, Forterre & Pouliquen 2006, Nature
  441:727), both only where the flow is dense (``solid_fraction >= phi_min`` and ``p > 0``;
  NaN elsewhere).

Along the channel (a grid that resolves z, from the bed up), per column:

* depth ``h``: the height over the grid's floor of the top of the dense layer, where the solid
  fraction falls below ``phi_min`` above the highest cell that reaches it (linear between cell
  centres; 0 for a column without a dense cell);
* ``depth_averaged_solid_fraction = int phi dz / h`` and ``depth_averaged_velocity_x =
  int rho V_x dz / int rho dz`` (over the whole column), the definitions under which the
  depth-averaged mass balance ``d(phi h)/dt + d(phi h u)/dx = 0`` holds exactly (Savage &
  Hutter 1989, J. Fluid Mech. 199:177);
* ``normal_weight = g cos(theta) int rho dz`` [Pa], the weight per unit bed area normal to the
  bed (``rho_b g h cos theta`` with ``rho_b h = int rho dz``), and ``bed_normal_stress``,
  ``bed_shear_stress``: ``sigma_zz`` and ``sigma_xz`` in the lowest row of cells; at rest on a
  uniform layer the first equals the second (the statics check, ``docs/fields.md``);
* ``depth_averaged_inertial_number`` and ``depth_averaged_friction_coefficient``: the means of
  ``I`` and ``mu`` over the column's dense cells.
"""

from __future__ import annotations

import math

import numpy as np

from slitflow.fields.grid import Grid

__all__ = ["column_quantities", "invariants", "shear_rate"]


def invariants(stress: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pressure and ``tau = sqrt(J2)`` of ``(6, ...)`` stresses in xx yy zz xy xz yz order."""
    p = (stress[0] + stress[1] + stress[2]) / 3.0
    sxx, syy, szz = stress[0] - p, stress[1] - p, stress[2] - p
    j2 = 0.5 * (sxx**2 + syy**2 + szz**2) + stress[3] ** 2 + stress[4] ** 2 + stress[5] ** 2
    return p, np.sqrt(np.maximum(j2, 0.0))


def shear_rate(velocity: np.ndarray, grid: Grid) -> np.ndarray:
    """``gamma_dot`` [1/s] from the ``(3, nx, ny, nz)`` velocity field."""
    grad = np.zeros((3, 3, *velocity.shape[1:]))
    for a in grid.resolved:
        if grid.n[a] < 2:
            continue
        for i in range(3):
            grad[i, a] = np.gradient(velocity[i], grid.cell[a], axis=a)
    d = 0.5 * (grad + grad.transpose(1, 0, *range(2, grad.ndim)))
    tr = (d[0, 0] + d[1, 1] + d[2, 2]) / 3.0
    for i in range(3):
        d[i, i] = d[i, i] - tr
    return np.sqrt(2.0 * np.einsum("ij...,ij...->...", d, d))


def dense_ratios(stress: np.ndarray, solid_fraction: np.ndarray, gamma_dot: np.ndarray,
                 d50: float, rho_s: float, phi_min: float) -> dict[str, np.ndarray]:
    """Pressure, ``tau``, and ``I`` and ``mu`` where the flow is dense (NaN elsewhere)."""
    p, tau = invariants(stress)
    dense = (solid_fraction >= phi_min) & (p > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        inertial = np.where(dense, gamma_dot * d50 / np.sqrt(p / rho_s), np.nan)
        mu = np.where(dense, tau / p, np.nan)
    return {"pressure": p, "deviatoric_stress": tau, "inertial_number": inertial,
            "friction_coefficient": mu}


def _depth(phi: np.ndarray, z: np.ndarray, phi_min: float) -> np.ndarray:
    """Height of the top of the dense layer (z last): where ``phi`` falls below ``phi_min``
    above the highest cell that reaches it, linear between cell centres; 0 for a column with
    no such cell. Scanning down from the top rather than up from the bed, because the grains'
    centres keep a radius off the bed, so a kernel narrower than a grain sees a thin layer of
    low solid fraction at the bed under any deposit."""
    dense = phi >= phi_min
    nz = phi.shape[-1]
    top = nz - 1 - np.argmax(dense[..., ::-1], axis=-1)  # highest dense cell
    has = dense.any(axis=-1)
    above = np.clip(top + 1, 0, nz - 1)
    f0 = np.take_along_axis(phi, top[..., None], -1)[..., 0]
    f1 = np.take_along_axis(phi, above[..., None], -1)[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where((above > top) & (f0 > f1), (f0 - phi_min) / (f0 - f1), 0.0)
    h = z[top] + frac * (z[above] - z[top])
    return np.where(has, h - (z[0] - 0.5 * (z[1] - z[0]) if nz > 1 else 0.0), 0.0)


def column_quantities(fields: dict[str, np.ndarray], grid: Grid, slope_deg: float,
                      gravity: float, phi_min: float, at_bed: bool) -> dict[str, np.ndarray]:
    """The channel's per-column quantities (arrays ``[ix, iy]``, z dropped); ``at_bed``: the
    grid's lowest cells touch the bed (then the bed stresses are given)."""
    dz = float(grid.cell[2])
    z = grid.centres(2)
    rho, phi = fields["density"], fields["solid_fraction"]
    mass = rho.sum(axis=-1) * dz
    h = _depth(phi, z, phi_min)
    out = {"depth": h}
    with np.errstate(divide="ignore", invalid="ignore"):
        out["depth_averaged_solid_fraction"] = np.where(h > 0, phi.sum(axis=-1) * dz / h,
                                                        np.nan)
        for comp in ("x", "y"):
            j = np.nansum(rho * fields[f"velocity_{comp}"], axis=-1) * dz
            out[f"depth_averaged_velocity_{comp}"] = np.where(mass > 0, j / mass, np.nan)
        out["normal_weight"] = gravity * math.cos(math.radians(slope_deg)) * mass
        for name in ("inertial_number", "friction_coefficient"):
            v = fields[name]
            count = np.isfinite(v).sum(axis=-1)
            out[f"depth_averaged_{name}"] = np.where(count > 0, np.nansum(v, axis=-1) / count,
                                                     np.nan)
    if at_bed:
        out["bed_normal_stress"] = fields["stress_zz"][..., 0]
        out["bed_shear_stress"] = fields["stress_xz"][..., 0]
    return out
