"""``slitflow convert DUMP... --to h5|pvd [--out DIR] [--timestep DT] [--compression C]``.

A frame that cannot be read (a truncated or edited copy) is skipped with one
``skipped: FILE:LINE: reason`` line on stderr and the others are converted (exit 0);
``--strict`` makes it an error instead. Errors are raised as :class:`SlitflowIOError`, which the
command line prints as one line and exit code 2 (:mod:`slitflow.cli`), and never leave a
half-written output (the writers stage and rename).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from slitflow.io.dump import resolve_dump_paths
from slitflow.io.errors import SlitflowIOError
from slitflow.io.formats import Format, WriteResult, get_writer, writable_names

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
    p.add_argument("--to", required=True, choices=writable_names(), help="output format")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="output folder (default: the folder of the first dump)")
    p.add_argument("--timestep", type=float, default=None, metavar="DT",
                   help="LIGGGHTS timestep [s]: time = step * DT (default: the step number)")
    p.add_argument("--compression", choices=("none", "lzf", "gzip"), default="none",
                   help="HDF5 compression of the particle datasets (--to h5 only; default none: "
                        "lzf saves about a third of the file and doubles the time of a large "
                        "conversion, docs/dump-formats.md)")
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
    """Run ``convert``; returns 0, or raises a :class:`SlitflowIOError` (exit 2)."""
    if args.timestep is not None and not args.timestep > 0:
        raise SlitflowIOError(f"--timestep must be > 0, not {args.timestep}")
    try:
        paths = resolve_dump_paths(args.dumps)
    except FileNotFoundError as exc:
        raise SlitflowIOError(str(exc)) from None
    out = args.out if args.out is not None else paths[0].parent
    writer = get_writer(args.to)
    compression = getattr(args, "compression", "none")
    compression = None if compression == "none" else compression
    if compression is not None and compression not in writer.compressions:
        raise SlitflowIOError(f"--compression {compression}: --to {args.to} writes "
                              f"uncompressed files only (compression is for --to h5)")
    res = _convert(writer, paths, out, args.timestep, getattr(args, "strict", False),
                   compression)
    for note in res.notes:
        print(f"slitflow convert: note: {note}", file=sys.stderr)
    for p in res.problems:
        print(f"slitflow convert: skipped: {p}", file=sys.stderr)
    files = f"{len(paths)} file{'s' if len(paths) != 1 else ''}"
    skipped = len(res.problems)
    print(f"wrote {res.path} ({res.n_frames} frames from {files}"
          + (f"; {skipped} unreadable part{'s' if skipped != 1 else ''} skipped"
             if skipped else "") + ")")
    return 0


def _convert(writer: Format, paths: list[Path], out: Path, timestep: float | None,
             strict: bool, compression: str | None = None) -> WriteResult:
    """Write ``paths`` with ``writer``; with ``strict`` a skipped part, and always an output
    without frames, removes what was written and is an error."""
    before = set(out.iterdir()) if out.is_dir() else None
    try:
        res = writer.write(paths, out, output_stem(paths[0]), timestep, compression)
    except OSError as exc:
        raise SlitflowIOError(f"{out}: {exc.strerror or exc}") from None
    except SlitflowIOError:
        raise
    except (ValueError, KeyError) as exc:  # two frames of one time; a dump without x y z
        raise SlitflowIOError(exc.args[0] if exc.args else str(exc)) from None
    if res.problems and strict:
        _remove_new(out, before)
        raise SlitflowIOError(f"{res.problems[0]} (--strict: nothing written)")
    if res.n_frames == 0:
        _remove_new(out, before)
        raise SlitflowIOError(
            f"no readable frame in {len(paths)} file{'s' if len(paths) != 1 else ''}"
            + (f"; first problem: {res.problems[0]}" if res.problems else " (empty)"))
    return res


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
