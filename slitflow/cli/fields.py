"""``slitflow fields CASE_OR_ARCHIVED_CASE``: coarse-grained continuum fields of a case.

Every option is checked against the case before a frame is read; a bad one is one line on
stderr naming the option and what is allowed, exit code 2, and nothing is written
(``docs/fields.md``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from slitflow.fields.errors import FieldsError
from slitflow.folders import CASE_FILES

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``fields`` subcommand (sets ``func=run``)."""
    p = subparsers.add_parser(
        "fields",
        help="coarse-grained density, velocity and stress fields of a case (NetCDF, ParaView)",
        description="Coarse-grain a case's grains (Weinhart et al. 2012; docs/fields.md) into "
                    "density, solid fraction, velocity, granular temperature, kinetic and "
                    "contact stress, pressure, inertial number and the channel's depth-averaged "
                    "quantities, on a regular grid; written as NetCDF (CF, xarray) and as a "
                    "ParaView .pvd series of .vti files. CASE is a case folder or an archived "
                    "case file (DIR/cases/<id>.h5: its last frame, without contacts).")
    p.add_argument("case", type=Path, metavar="CASE", help="case folder or DIR/cases/<id>.h5")
    p.add_argument("--times", nargs="+", metavar="T", default=None,
                   help="frames at these times [s] (nearest frame; 'last' the last one); "
                        "default: every dump frame")
    p.add_argument("--dims", default="xz",
                   help="resolved axes, e.g. x, xz, xyz; the others are averaged over their "
                        "range (default xz: averaged across the channel)")
    res = p.add_mutually_exclusive_group()
    res.add_argument("--cell", nargs="+", type=float, metavar="DX", default=None,
                     help="cell size [m], one or one per resolved axis (default: the width)")
    res.add_argument("--n", nargs="+", type=int, metavar="N", default=None,
                     help="cells, one count or one per resolved axis")
    for axis in "xyz":
        p.add_argument(f"--{axis}", nargs=2, type=float, metavar=("LO", "HI"), default=None,
                       help=f"the grid's {axis} range [m] (default: the domain's)")
    p.add_argument("--kernel", default="lucy", choices=("lucy", "gauss", "heaviside"),
                   help="coarse-graining kernel (default lucy; gauss is cut at 3 w)")
    p.add_argument("--width", type=float, default=None, metavar="W",
                   help="kernel width w [m]: the cutoff of lucy and heaviside, the standard "
                        "deviation of gauss (default: D50; between D50/2 and the channel "
                        "width)")
    p.add_argument("--contact-stress", default="auto", choices=("auto", "yes", "no"),
                   help="contact stress from the case's contact output (auto: when it has "
                        "one; yes: refuse a case without)")
    p.add_argument("--phi-min", type=float, default=0.25, metavar="PHI",
                   help="solid fraction of the flow's surface (depth) and of a dense cell "
                        "(inertial number, friction coefficient); default 0.25")
    p.add_argument("--out", type=Path, default=None, metavar="F.nc",
                   help="NetCDF file (default: CASE/fields/fields.nc, or <id>_fields.nc here "
                        "for an archived case); the ParaView series is F.pvd with F/ beside it")
    p.add_argument("--no-vti", action="store_true", help="write the NetCDF file only")
    p.set_defaults(func=run)
    return p


def _out(args: argparse.Namespace, src) -> Path:
    if args.out is None:
        if args.case.is_dir():  # the folder is made once every option has passed
            return args.case / CASE_FILES["fields"] / "fields.nc"
        return Path(f"{src.case_id}_fields.nc")
    if args.out.suffix != ".nc":
        raise FieldsError(f"--out {args.out}: a NetCDF file name ending in .nc")
    if not args.out.parent.is_dir():
        raise FieldsError(f"--out {args.out}: the folder {args.out.parent} does not exist")
    return args.out


def run(args: argparse.Namespace) -> int:
    """Run ``fields``; returns the exit code (0 ok; errors are raised as FieldsError)."""
    from slitflow.fields import Options, compute, open_source, plan, write_netcdf, write_pvd

    src = open_source(args.case)
    out = _out(args, src)
    ranges = {a: tuple(getattr(args, a)) for a in "xyz" if getattr(args, a) is not None}
    opts = Options(dims=args.dims, kernel=args.kernel, width=args.width,
                   cell=tuple(args.cell) if args.cell else None,
                   n=tuple(args.n) if args.n else None, ranges=ranges,
                   contact_stress=args.contact_stress, phi_min=args.phi_min,
                   times=tuple(args.times) if args.times else None)
    pl = plan(src, opts)
    if not pl.contacts:
        why = ("--contact-stress no" if args.contact_stress == "no"
               else "the case has no contact output (output.contacts)")
        print(f"note: kinetic stress only: {why}", file=sys.stderr)

    def progress(i: int, n: int, ref) -> None:
        print(f"  frame {i}/{n}  t = {ref.time:.4g} s", file=sys.stderr)

    fs = compute(pl, progress=progress if len(pl.frames) > 1 else None)
    out.parent.mkdir(exist_ok=True)
    write_netcdf(fs, out)
    g = pl.grid
    cells = " x ".join(str(g.n[a]) for a in g.resolved)
    mass = fs.variables["density"].reshape(len(fs.times), -1).sum(axis=1) * g.cell_volume
    err = float(abs(mass / fs.totals["mass"] - 1.0).max()) if fs.totals["mass"].all() else 0.0
    msg = (f"wrote {out} ({len(fs.times)} frame{'s' if len(fs.times) != 1 else ''}, "
           f"{g.dims} grid {cells}, kernel {pl.kernel.name} w = {pl.width:g} m; grid mass / "
           f"grain mass - 1 <= {err:.1e})")
    if not args.no_vti:
        pvd = write_pvd(fs, out.with_suffix(".pvd"))
        msg += f" and {pvd}"
    print(msg)
    return 0
