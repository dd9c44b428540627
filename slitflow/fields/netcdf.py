"""The fields as NetCDF-4 (CF-1.8), through xarray and h5netcdf.

Layout: dimensions ``time`` and the resolved axes in CF order ``(time, z, y, x)``; coordinate
variables ``x``, ``y``, ``z`` [m] at the cell centres with ``axis`` X, Y, Z and ``bounds``
(``x_bnds``, ... the cell edges), ``time`` [s] since the release with ``axis = "T"`` and the
LIGGGHTS ``step`` beside it. An averaged axis is a scalar coordinate at the middle of its
range, with its bounds, and every variable says so in ``cell_methods`` (``"y: mean"``). The
column quantities have no ``z``. Global attributes record the case, the kernel and its width,
the grid and slitflow's version, the barrier's x and the approach gauge's centre
(``barrier_x_m``, ``approach_x_m``: where the report reads the approach profiles). Written to
a temporary file and renamed (:func:`slitflow.atomic.atomic_write`).

Why h5netcdf: NetCDF-4 is HDF5, which slitflow already reads and writes with h5py; h5netcdf
writes it through h5py, with no second C library. ``xarray.open_dataset(path)`` reads it back
(with the h5netcdf or the netCDF4 engine), and so does any NetCDF-4 reader.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from slitflow import __version__
from slitflow.atomic import atomic_write
from slitflow.fields.catalogue import describe
from slitflow.fields.compute import FieldSet
from slitflow.fields.grid import AXES
from slitflow.study.derive import APPROACH_GAUGE_UPSTREAM_D

__all__ = ["to_dataset", "write_netcdf"]

_LONG = {"x": "distance along the channel from its upstream wall",
         "y": "distance across the channel from its side wall",
         "z": "height normal to the bed"}


def _cf_order(a: np.ndarray, grid, keep_z: bool = True) -> np.ndarray:
    """``(T, nx, ny, nz)`` -> ``(T, [z], [y], [x])`` with the averaged axes dropped."""
    a = np.transpose(a, (0, 3, 2, 1)) if keep_z else np.transpose(a, (0, 2, 1))
    axes = [c for c in ("zyx" if keep_z else "yx")]
    drop = tuple(1 + k for k, c in enumerate(axes) if c not in grid.dims)
    return np.squeeze(a, axis=drop) if drop else a


def to_dataset(fs: FieldSet):
    """The :class:`xarray.Dataset` of a :class:`~slitflow.fields.compute.FieldSet`."""
    import xarray as xr

    p = fs.plan
    grid = p.grid
    averaged = [AXES[a] for a in grid.averaged]
    methods = " ".join(f"{c}: mean" for c in averaged)
    coords: dict = {
        "time": ("time", fs.times, {"units": "s", "axis": "T", "long_name":
                                    "time since the release (LIGGGHTS step times timestep)"}),
        "step": ("time", fs.steps, {"long_name": "LIGGGHTS step"}),
    }
    for a, c in enumerate(AXES):
        centre = grid.centres(a)
        edges = grid.edges(a)
        attrs = {"units": "m", "axis": c.upper(), "long_name": _LONG[c], "bounds": f"{c}_bnds"}
        bnds = np.column_stack([edges[:-1], edges[1:]])
        if c in grid.dims:
            coords[c] = (c, centre, attrs)
            coords[f"{c}_bnds"] = ((c, "nv"), bnds, {"units": "m"})
        else:
            coords[c] = ((), float(centre[0]), attrs)
            coords[f"{c}_bnds"] = (("nv",), bnds[0], {"units": "m"})
    dims3 = ("time", *[c for c in "zyx" if c in grid.dims])
    dims2 = ("time", *[c for c in "yx" if c in grid.dims])
    data = {}
    for name, arr in fs.variables.items():
        units, long = describe(name)
        attrs = {"units": units, "long_name": long}
        if methods:
            attrs["cell_methods"] = methods
        data[name] = (dims3, _cf_order(arr, grid), attrs)
    for name, arr in fs.columns.items():
        units, long = describe(name)
        attrs = {"units": units, "long_name": long}
        col_methods = " ".join(f"{c}: mean" for c in averaged if c != "z")
        if col_methods:
            attrs["cell_methods"] = col_methods
        data[name] = (dims2, _cf_order(arr, grid, keep_z=False), attrs)
    src = p.source
    attrs = {
        "Conventions": "CF-1.8",
        "title": f"coarse-grained fields of slitflow case {src.case_id}",
        "source": f"slitflow {__version__} fields; LIGGGHTS dumps of {src.path.name}",
        "history": f"slitflow fields {src.path.name}",
        "references": "Weinhart, Thornton, Luding & Bokhove 2012, Granular Matter 14:289; "
                      "Goldhirsch 2010, Granular Matter 12:239",
        "case_id": src.case_id,
        "kernel": p.kernel.name,
        "kernel_width_m": p.width,
        "kernel_cutoff_m": p.kernel.cutoff(p.width),
        "dims": grid.dims,
        "cell_size_m": [float(grid.cell[a]) for a in grid.resolved],
        "averaged_axes": "".join(averaged),
        "slope_deg": src.slope,
        "d50_m": src.d50,
        "barrier_x_m": float(src.params.geometry.barrier_x),
        "approach_x_m": float(src.params.geometry.barrier_x
                              - APPROACH_GAUGE_UPSTREAM_D * src.d50),
        "grain_density_kg_m3": src.grain_density,
        "phi_min": p.phi_min,
        "contact_stress": int(p.contacts),
        "boundary": "kernels mirrored in the box walls and barrier faces, hidden behind the "
                    "barrier, then normalised per point on the grid (docs/fields.md)",
        "grain_mass_kg": fs.totals["mass"].tolist(),
    }
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)


def write_netcdf(fs: FieldSet, path: str | Path) -> Path:
    """Write the fields to ``path`` (NetCDF-4), atomically; returns the path."""
    ds = to_dataset(fs)
    enc = {n: {"zlib": True, "complevel": 4} for n in ds.data_vars}
    path = Path(path)
    atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf", encoding=enc),
                 suffix=".nc")
    return path
