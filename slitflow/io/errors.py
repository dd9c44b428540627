"""Errors raised while reading LIGGGHTS output.

A corrupt or truncated dump is an expected event (a run killed mid-write, a full disk), not a
programming error, so it gets its own exception type that carries the file and the 1-based line
number: ``report`` prints it as one line, flags the case and carries on with the frames it has.
"""

from __future__ import annotations

from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.registry import UnknownNameError


class SlitflowIOError(SlitflowError):
    """Base class for every error of :mod:`slitflow.io` (one clear line, no traceback needed)."""


class DumpFormatError(SlitflowIOError, ValueError):
    """A LIGGGHTS dump (or series) file does not follow the expected layout.

    Attributes
    ----------
    path:
        The file that is broken.
    line:
        1-based line number of the first offending line (``None`` if unknown).
    reason:
        What is wrong, without the location.
    """

    def __init__(self, path: str | Path, line: int | None, reason: str) -> None:
        self.path = str(path)
        self.line = line
        self.reason = reason
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {reason}")

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form, stored in the case HDF5 file so the report can flag the case."""
        return {"path": self.path, "line": self.line, "reason": self.reason}


class UnknownFormatError(SlitflowIOError, UnknownNameError, ValueError):
    """No format of that name is registered, or it cannot do what was asked (read or write)."""
