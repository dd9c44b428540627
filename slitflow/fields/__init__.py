"""Continuum fields from the grains: coarse-grained density, velocity and stress.

The coarse-graining of Weinhart, Thornton, Luding & Bokhove (2012) and Goldhirsch (2010), as
in MercuryDPM's MercuryCG, for LIGGGHTS output: a kernel of width ``w`` turns the grains into
mass and momentum densities, the velocity fluctuations into the kinetic stress and the contact
forces, spread along their branch vectors, into the contact stress, so that the fields balance
mass and momentum exactly (``docs/fields.md``).

Modules, one job each: :mod:`~slitflow.fields.kernels` (gauss, lucy, heaviside),
:mod:`~slitflow.fields.grid` (resolved and averaged axes), :mod:`~slitflow.fields.boundary`
(walls and barrier), :mod:`~slitflow.fields.spread` (the kernel sums), :mod:`~slitflow.fields.
sums` (mass, momentum, kinetic stress), :mod:`~slitflow.fields.contacts` (contact stress),
:mod:`~slitflow.fields.derived` (invariants, inertial number, depth-averaged quantities),
:mod:`~slitflow.fields.source` (case folders and archived cases), :mod:`~slitflow.fields.
compute` (options to fields), :mod:`~slitflow.fields.catalogue` (units and names),
:mod:`~slitflow.fields.netcdf` and :mod:`~slitflow.fields.vti` (the writers).

Example::

    from slitflow.fields import Options, compute, open_source, plan, write_netcdf
    fs = compute(plan(open_source("runs/s/theta40_closed"), Options(dims="xz")))
    write_netcdf(fs, "theta40_closed.nc")
"""

from __future__ import annotations

from slitflow.fields.compute import FieldSet, Options, Plan, compute, plan
from slitflow.fields.errors import FieldsError
from slitflow.fields.netcdf import to_dataset, write_netcdf
from slitflow.fields.source import open_source
from slitflow.fields.vti import write_pvd

__all__ = ["FieldSet", "FieldsError", "Options", "Plan", "compute", "open_source", "plan",
           "to_dataset", "write_netcdf", "write_pvd"]
