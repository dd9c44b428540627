"""Every variable ``slitflow fields`` writes: its unit and its meaning, in one table.

The NetCDF writer takes each variable's ``units`` and ``long_name`` from here (CF
conventions: none of these quantities has a CF standard name, so ``long_name`` carries the
meaning), and ``docs/fields.md`` lists the same table.
"""

from __future__ import annotations

from slitflow.fields.sums import TENSOR

__all__ = ["VARIABLES", "describe"]

_AXIS = {"x": "along the channel", "y": "across the channel", "z": "normal to the bed"}

VARIABLES: dict[str, tuple[str, str]] = {
    "density": ("kg m-3", "coarse-grained mass density of the grains"),
    "solid_fraction": ("1", "coarse-grained solid volume fraction of the grains"),
    **{f"velocity_{c}": ("m s-1", f"grain velocity {_AXIS[c]} (momentum over mass density)")
       for c in "xyz"},
    "granular_temperature": ("m2 s-2", "granular temperature, trace of the kinetic stress "
                                       "over three times the density"),
    **{f"kinetic_stress_{c}": ("Pa", f"kinetic stress {c}, velocity fluctuations "
                                     f"(compression positive)") for c in TENSOR},
    **{f"contact_stress_{c}": ("Pa", f"contact stress {c}, contact forces along their branch "
                                     f"vectors (compression positive)") for c in TENSOR},
    **{f"stress_{c}": ("Pa", f"total stress {c}, kinetic plus contact (compression positive)")
       for c in TENSOR},
    "shear_rate": ("s-1", "shear rate sqrt(2 D':D') of the velocity field"),
    "pressure": ("Pa", "pressure, a third of the trace of the total stress"),
    "deviatoric_stress": ("Pa", "deviatoric stress invariant sqrt(J2) of the total stress"),
    "inertial_number": ("1", "inertial number shear_rate D50 / sqrt(pressure / grain "
                             "density), where the flow is dense"),
    "friction_coefficient": ("1", "friction coefficient deviatoric_stress / pressure, where "
                                  "the flow is dense"),
    "depth": ("m", "flow depth: top of the dense layer over the bed"),
    "depth_averaged_solid_fraction": ("1", "depth-averaged solid fraction, column solid "
                                           "volume per area over the depth"),
    "depth_averaged_velocity_x": ("m s-1", "depth-averaged velocity along the channel, "
                                           "column momentum over column mass"),
    "depth_averaged_velocity_y": ("m s-1", "depth-averaged velocity across the channel, "
                                           "column momentum over column mass"),
    "normal_weight": ("Pa", "bed-normal weight per unit bed area, g cos(theta) times the "
                            "column mass per area"),
    "bed_normal_stress": ("Pa", "bed-normal total stress stress_zz in the lowest cells"),
    "bed_shear_stress": ("Pa", "bed shear total stress stress_xz in the lowest cells"),
    "depth_averaged_inertial_number": ("1", "mean inertial number over the column's dense "
                                            "cells"),
    "depth_averaged_friction_coefficient": ("1", "mean friction coefficient over the "
                                                 "column's dense cells"),
}


def describe(name: str) -> tuple[str, str]:
    """``(units, long_name)`` of a variable (``KeyError`` for a name not in the table)."""
    return VARIABLES[name]
