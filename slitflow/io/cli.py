"""``slitflow convert DUMP... --to h5|pvd [--out DIR] [--timestep DT]``.

The lead CLI (``slitflow/cli.py``) wires this in with :func:`add_parser`; until then
``python -m slitflow.io convert ...`` runs it. Errors are one line on stderr and exit code 2,
never a traceback, and never a half-written output (the writers stage and rename).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from slitflow.io.dump import resolve_dump_paths
from slitflow.io.errors import SlitflowIOError
from slitflow.io.formats import WRITERS, get_writer

__all__ = ["add_parser", "run", "output_stem"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``convert`` subcommand (sets ``func=run``)."""
    p = subparsers.add_parser(
        "convert",
        help="convert LIGGGHTS text dumps to HDF5 or a ParaView time series",
        description="Convert LIGGGHTS text dumps (files or globs; one or many frames per file; "
                    "any columns) into one slitflow HDF5 file (--to h5) or a ParaView .pvd "
                    "series of .vtp files (--to pvd). Per-frame files are ordered by the "
                    "timestep in their name; *_boundingBox_* files are skipped.",
    )
    p.add_argument("dumps", nargs="+", metavar="DUMP", help="dump file or glob (quote globs)")
    p.add_argument("--to", required=True, choices=sorted(WRITERS), help="output format")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="output folder (default: the folder of the first dump)")
    p.add_argument("--timestep", type=float, default=None, metavar="DT",
                   help="LIGGGHTS timestep [s]: time = step * DT (default: the step number)")
    p.set_defaults(func=run)
    return p


def output_stem(first: Path) -> str:
    """``particles_2000.dump`` -> ``particles``; ``dump.liggghts`` -> ``dump``."""
    stem = first.name.split(".")[0]
    return re.sub(r"[_.-]*\d+$", "", stem) or stem


def run(args: argparse.Namespace) -> int:
    """Run ``convert``; returns the exit code (0 ok, 2 error)."""
    try:
        if args.timestep is not None and not args.timestep > 0:
            raise ValueError(f"--timestep must be > 0, not {args.timestep}")
        paths = resolve_dump_paths(args.dumps)
        out = args.out if args.out is not None else paths[0].parent
        writer = get_writer(args.to)
        main, n = writer(paths, out, output_stem(paths[0]), args.timestep)
    except (SlitflowIOError, OSError, ValueError, KeyError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"slitflow convert: error: {msg}", file=sys.stderr)
        return 2
    print(f"wrote {main} ({n} frames from {len(paths)} file{'s' if len(paths) != 1 else ''})")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m slitflow.io")
    sub = parser.add_subparsers(dest="command", required=True)
    add_parser(sub)
    args = parser.parse_args(argv)
    return args.func(args)
