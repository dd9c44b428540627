"""``slitflow convert DUMP... --to h5|pvd [--out DIR] [--timestep DT]``.

A frame that cannot be read (a truncated or edited copy) is skipped with one
``skipped: FILE:LINE: reason`` line on stderr and the others are converted (exit 0);
``--strict`` makes it an error instead. Errors are one line on stderr and exit code 2, never a
traceback, and never a half-written output (the writers stage and rename).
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
    p.add_argument("--strict", action="store_true",
                   help="fail (exit 2, nothing written) if any frame cannot be read, instead of "
                        "skipping it with a message")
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
        stem = output_stem(paths[0])
        before = set(out.iterdir()) if out.is_dir() else None
        res = writer(paths, out, stem, args.timestep)
        main, n = res[0], res[1]
        problems, notes = (list(res[2]), list(res[3])) if len(res) > 3 else ([], [])
        if problems and getattr(args, "strict", False):
            _remove_new(out, before)
            raise SlitflowIOError(f"{problems[0]} (--strict: nothing written)")
        if n == 0:
            _remove_new(out, before)
            raise SlitflowIOError(
                f"no readable frame in {len(paths)} file{'s' if len(paths) != 1 else ''}"
                + (f"; first problem: {problems[0]}" if problems else " (empty)"))
    except (SlitflowIOError, OSError, ValueError, KeyError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"slitflow convert: error: {msg}", file=sys.stderr)
        return 2
    for note in notes:
        print(f"slitflow convert: note: {note}", file=sys.stderr)
    for p in problems:
        print(f"slitflow convert: skipped: {p}", file=sys.stderr)
    print(f"wrote {main} ({n} frames from {len(paths)} file{'s' if len(paths) != 1 else ''}"
          + (f"; {len(problems)} unreadable part{'s' if len(problems) != 1 else ''} skipped"
             if problems else "") + ")")
    return 0


def _remove_new(out: Path, before: set[Path] | None) -> None:
    """Remove what a writer produced when there was nothing to write (no empty series)."""
    import shutil

    if before is None:
        shutil.rmtree(out, ignore_errors=True)
        return
    for p in set(out.iterdir()) - before:
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
