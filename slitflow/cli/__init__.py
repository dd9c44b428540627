"""The ``slitflow`` command: the one place for the command line of every stage.

Each subcommand is a module of this package (``prepare``, ``run``, ``status``, ``report``,
``render``, ``archive``, ``fields``, ``convert``, ``verify``, ``cancel``); the stages themselves
hold no argument parsing. A subcommand module provides ``add_parser(subparsers)`` (which sets
``func`` on its parser) and a ``run(args) -> int``. Every error slitflow raises derives from
:class:`slitflow.errors.SlitflowError`; it is printed one line per problem and exits with code 2,
never as a traceback. Output to a reader that has gone (``slitflow report ... | head -1``) is
dropped and the command finishes its work.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from slitflow import __version__
from slitflow.errors import SlitflowError

# Subcommands in the order of the data path: name -> (module, one-line help). Only the module
# of the command being run is imported (the others pull in matplotlib, h5py, pandas, ...), so
# `slitflow --help` and `slitflow status` start in a fraction of a second. ``None`` as help:
# a hidden subcommand its module registers along with another one.
COMMANDS: dict[str, tuple[str, str | None]] = {
    "prepare": ("slitflow.cli.prepare", "write one LIGGGHTS case folder per case of a study"),
    "run": ("slitflow.cli.run", "run the cases of a prepared study with LIGGGHTS"),
    "run-case": ("slitflow.cli.run", None),
    "status": ("slitflow.cli.status", "show the run state of every case of a study"),
    "report": ("slitflow.cli.report", "metrics, figures and report.md/html of a run study"),
    "archive": ("slitflow.cli.archive", "a compact, self-describing copy of a study's results"),
    "render": ("slitflow.cli.render", "3-D pictures or a movie of a case or a study "
                                      "(off-screen)"),
    "fields": ("slitflow.cli.fields", "coarse-grained density, velocity and stress fields of "
                                      "a case (NetCDF, ParaView)"),
    "convert": ("slitflow.cli.convert", "convert LIGGGHTS text dumps to HDF5 or a ParaView time "
                                   "series"),
    "verify": ("slitflow.cli.verify", "check LIGGGHTS' contact laws against the kernel and "
                                      "theory"),
    "cancel": ("slitflow.cli.cancel", "cancel a study's queued and running Slurm tasks"),
    "paraview": ("slitflow.cli.paraview", "a ParaView state of a case; open it or render it"),
}


def _command_in(argv: list[str]) -> str | None:
    """The subcommand named on the command line (the first word that is not an option)."""
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser, with the full argument set of the command in ``argv`` (all commands when
    ``argv`` is None) and a one-line entry for every other one."""
    parser = argparse.ArgumentParser(
        prog="slitflow",
        description="LIGGGHTS studies of granular flow into slit barriers: "
                    "prepare -> run -> report.")
    parser.add_argument("--version", action="version", version=f"slitflow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    wanted = None if argv is None else _command_in(argv)
    loaded: set[str] = set()
    for name, (module_name, help_text) in COMMANDS.items():
        if name in sub.choices:
            continue  # registered by a module loaded for an earlier name
        if argv is None or name == wanted or (
                wanted in COMMANDS and COMMANDS[wanted][0] == module_name):
            if module_name not in loaded:
                importlib.import_module(module_name).add_parser(sub)
                loaded.add(module_name)
        elif help_text is not None:
            sub.add_parser(name, help=help_text, add_help=False)
    return parser


class ClosedPipeSafe:
    """A text stream that, once its reader has gone, drops what it is given instead of raising
    BrokenPipeError: a report or archive is not abandoned half-way because ``head`` stopped
    reading its log. The stream's descriptor then points at /dev/null, so the interpreter's
    own flush at exit is quiet too (Python docs, "Note on SIGPIPE")."""

    def __init__(self, stream):
        self._stream = stream
        self.gone = False

    def _lost(self) -> None:
        from slitflow.runner.progress import silence_stream

        self.gone = True
        silence_stream(self._stream)

    def write(self, text: str) -> int:
        if not self.gone:
            try:
                return self._stream.write(text)
            except BrokenPipeError:
                self._lost()
        return len(text)

    def flush(self) -> None:
        if not self.gone:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._lost()

    def __getattr__(self, name):
        return getattr(self._stream, name)


def main(argv: list[str] | None = None) -> int:
    stdout = sys.stdout
    sys.stdout = ClosedPipeSafe(stdout)
    try:
        return _main(argv)
    finally:
        sys.stdout.flush()
        sys.stdout = stdout


def _main(argv: list[str] | None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except SlitflowError as exc:
        for line in exc.lines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
