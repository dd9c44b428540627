"""The ``slitflow`` command: one thin entry point; each subcommand lives in its own module.

A subcommand module provides ``add_parser(subparsers)`` (which sets ``func`` on its parser) and a
``run(args) -> int``. Errors a user can fix raise :class:`slitflow.errors.UserError` (or a
subclass such as ``StudyError``); they are printed one per line and exit with code 2, never as a
traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from slitflow import __version__
from slitflow.errors import UserError
from slitflow.study.load import StudyError

# Subcommand modules, in the order of the data path.
COMMANDS = (
    "slitflow.commands.prepare",
    "slitflow.runner.cli",
    "slitflow.commands.status",
    "slitflow.report.cli",
    "slitflow.io.cli",
    "slitflow.verify.cli",
    "slitflow.runner.cancel_cli",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="slitflow",
        description="LIGGGHTS studies of granular flow into slit barriers: "
                    "prepare -> run -> report.")
    parser.add_argument("--version", action="version", version=f"slitflow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name and name.startswith(exc.name):
                continue  # that subcommand is not part of this build yet
            raise
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except StudyError as exc:
        for p in exc.problems:
            print(f"error: {exc.source}: {p}", file=sys.stderr)
        return 2
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
