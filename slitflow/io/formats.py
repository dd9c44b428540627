"""The file formats frames are read from and written to, each registering itself by name.

Why a registry: ``slitflow convert --to FORMAT`` and users' scripts pick a format by name, and
:func:`read_any` and the dump reader pick the reader of a file from its first bytes, whatever
its name (LIGGGHTS writes whatever name the deck gives, copies get renamed, a ``.gz`` may hold
any text format). A format is a subpackage of :mod:`slitflow.io` (``dump/``, ``h5/``, ``vtk/``)
whose ``format`` module defines a :class:`Format` and calls :func:`register_format`; the
registry imports those modules the first time a format is asked for (:data:`FORMATS`), so
importing this module costs nothing. Models: meshio's ``_helpers.register_format``, xarray's
``BackendEntrypoint`` (one typed interface, ``guess_can_open``) and ``plugins.guess_engine``
(:func:`guess_format`).

Every writer returns one :class:`WriteResult`.
"""

from __future__ import annotations

import gzip
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from slitflow.io.errors import UnknownFormatError
from slitflow.io.frame import Frame
from slitflow.registry import Registry

__all__ = ["FORMATS", "HEAD_BYTES", "Format", "WriteResult", "get_format", "get_writer",
           "guess_format", "read_any", "read_head", "register_format", "sniff"]

#: How much of a file :meth:`Format.can_open` looks at (decompressed, for a ``.gz``).
HEAD_BYTES = 512

#: Name -> format, filled by the format subpackages of :mod:`slitflow.io`; the order is the
#: order :func:`guess_format` asks them in.
FORMATS: Registry[Format] = Registry(
    "format", modules=("slitflow.io.dump.format", "slitflow.io.vtk.format",
                       "slitflow.io.h5.format"),
    unknown=UnknownFormatError)


@dataclass(frozen=True)
class WriteResult:
    """What a format's writer wrote.

    Parameters
    ----------
    path : Path
        The main output: the file to open (``.h5``, ``.pvd``).
    n_frames : int
        Frames written.
    problems : tuple of str
        The parts of the input it skipped, one line each, file and line first.
    notes : tuple of str
        What it changed on the way (e.g. a repeated column dropped).

    Examples
    --------
    >>> WriteResult(Path("out/particles.h5"), 3).problems
    ()
    """

    path: Path
    n_frames: int
    problems: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()


class Format:
    """A file format of frames: what it is called, which files are its own, how to read and
    write them. Subclass it, set the class attributes, implement :meth:`can_open_head` and
    :meth:`open` (a reader) and/or :meth:`write` (a writer), and register an instance with
    :func:`register_format`.

    Attributes
    ----------
    name : str
        The registry name (``slitflow convert --to NAME``).
    description : str
        One line for messages and ``--help``.
    suffixes : tuple of str
        The usual file-name endings (documentation only: files are recognised by content).
    one_frame_per_file : bool
        True for the formats the dump reader reads whole, one frame per file
        (:meth:`read_frame`), among the files of a dump glob.

    Notes
    -----
    One typed interface for every format, so that ``slitflow convert --to``, the dump
    reader and :func:`read_any` treat a new format as they treat the built-in ones.

    Examples
    --------
    >>> class Xyz(Format):
    ...     name = "xyz"
    ...     description = "XYZ atom list"
    ...     def can_open_head(self, head):
    ...         return head.split(b"\\n", 1)[0].strip().isdigit()
    >>> fmt = Xyz()
    >>> fmt.can_open_head(b"3\\nwater\\n"), fmt.readable, fmt.writable
    (True, False, False)
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    suffixes: ClassVar[tuple[str, ...]] = ()
    one_frame_per_file: ClassVar[bool] = False

    def __repr__(self) -> str:
        return f"<format {self.name!r}: {self.description}>"

    def can_open_head(self, head: bytes) -> bool:
        """True if ``head``, the first :data:`HEAD_BYTES` bytes of a file (decompressed for a
        ``.gz``), begins a file of this format."""
        raise NotImplementedError

    def can_open(self, path: str | os.PathLike) -> bool:
        """True if the file at ``path`` is of this format, from its first bytes alone (an
        unreadable file is no format's)."""
        try:
            head = read_head(path)
        except OSError:
            return False
        return self.can_open_head(head)

    @property
    def readable(self) -> bool:
        """This format has a reader (:meth:`open`)."""
        return type(self).open is not Format.open

    @property
    def writable(self) -> bool:
        """This format has a writer (:meth:`write`)."""
        return type(self).write is not Format.write

    def open(self, path: str | os.PathLike) -> Iterable[Frame]:
        """The frames of the file at ``path``."""
        raise UnknownFormatError(f"{path}: {self.name} files are written by slitflow, "
                                 "not read")

    def read_frame(self, path: str | os.PathLike, data: bytes) -> Frame:
        """The one frame of a whole file's bytes (formats with :attr:`one_frame_per_file`)."""
        raise NotImplementedError

    #: the compressions :meth:`write` accepts (none: it writes uncompressed files only)
    compressions: tuple[str, ...] = ()

    def write(self, dumps: Sequence[Path], out_dir: Path, stem: str,
              timestep: float | None, compression: str | None = None) -> WriteResult:
        """Convert the LIGGGHTS dumps ``dumps`` into ``out_dir`` (file names from ``stem``),
        with time = step x ``timestep`` [s] (the step itself when ``None``), compressed with
        ``compression`` (one of :attr:`compressions`; ``None`` uncompressed). Frames that cannot
        be read are skipped and listed in :attr:`WriteResult.problems`."""
        raise UnknownFormatError(f"format {self.name!r} cannot be written "
                                 f"(writable: {', '.join(writable_names())})")


def register_format(fmt: Format) -> Format:
    """Register a format under its :attr:`~Format.name`.

    Parameters
    ----------
    fmt : Format
        An instance of a :class:`Format` subclass.

    Returns
    -------
    Format
        ``fmt``.

    Raises
    ------
    DuplicateNameError
        The name is taken already: two modules claiming one name would make which one wins
        depend on the import order.
    TypeError
        ``fmt`` is not a :class:`Format`.

    Examples
    --------
    >>> register_format(get_format("h5"))
    Traceback (most recent call last):
    ...
    slitflow.registry.DuplicateNameError: format 'h5' is registered twice
    """
    if not isinstance(fmt, Format):
        raise TypeError(f"register_format takes a Format, not {type(fmt).__name__}")
    return FORMATS.register(fmt.name, fmt)


def get_format(name: str) -> Format:
    """The format registered as ``name``.

    Parameters
    ----------
    name : str
        A registered format (:data:`FORMATS`): ``lammps``, ``vtk``, ``stl``, ``pvd``, ``h5``.

    Returns
    -------
    Format
        The registered instance.

    Raises
    ------
    UnknownFormatError
        No format has that name; the message lists the known ones.

    Examples
    --------
    >>> get_format("h5").writable, get_format("lammps").writable
    (True, False)
    """
    return FORMATS[name]


def get_writer(name: str) -> Format:
    """The writable format ``name``, for ``slitflow convert --to name``.

    Parameters
    ----------
    name : str
        A registered format with a writer (``"h5"``, ``"pvd"``).

    Returns
    -------
    Format
        Call its :meth:`~Format.write`; it returns a :class:`WriteResult`.

    Raises
    ------
    UnknownFormatError
        ``name`` is not registered, or has no writer; the message lists the writable ones.

    Examples
    --------
    >>> get_writer("pvd").name
    'pvd'
    >>> get_writer("stl")
    Traceback (most recent call last):
    ...
    slitflow.io.errors.UnknownFormatError: unknown output format 'stl' (known: h5, pvd)
    """
    fmt = FORMATS[name] if name in FORMATS else None
    if fmt is None or not fmt.writable:
        raise UnknownFormatError(f"unknown output format {name!r} "
                                 f"(known: {', '.join(writable_names())})")
    return fmt


def writable_names() -> list[str]:
    """The names of the formats with a writer, sorted."""
    return sorted(n for n, f in FORMATS.items() if f.writable)


def read_head(path: str | os.PathLike, size: int = HEAD_BYTES) -> bytes:
    """The first ``size`` bytes of a file, decompressed if it is gzip (a ``.gz`` dump)."""
    with open(path, "rb") as f:
        head = f.read(size)
    if head[:2] == b"\x1f\x8b":
        try:
            with gzip.open(path, "rb") as g:
                head = g.read(size)
        except (OSError, EOFError):
            pass  # a broken gzip: its own bytes, which no format claims
    return head


def sniff(head: bytes) -> Format | None:
    """The registered format whose :meth:`~Format.can_open_head` claims ``head`` first, or
    ``None``."""
    return next((f for f in FORMATS.values() if f.can_open_head(head)), None)


def guess_format(path: str | os.PathLike) -> Format | None:
    """The format of a file from its first bytes (xarray's ``guess_engine``).

    Parameters
    ----------
    path : path
        Any file; a ``.gz`` is looked at decompressed.

    Returns
    -------
    Format or None
        The first registered format whose :meth:`~Format.can_open` claims it, ``None`` if
        none does (or the file cannot be read).

    Examples
    --------
    >>> guess_format("tests/data/liggghts_case/post/series.txt") is None
    True
    >>> guess_format("tests/data/liggghts_case/post/particles_0.dump").name
    'lammps'
    >>> guess_format("tests/data/liggghts_case/meshes/barrier.stl").name
    'stl'
    """
    try:
        head = read_head(path)
    except OSError:
        return None
    return sniff(head)


def read_any(path: str | os.PathLike) -> Iterable[Frame]:
    """The frames of any file slitflow reads, by content.

    Parameters
    ----------
    path : path
        A slitflow HDF5 file, a LIGGGHTS text dump (plain or gzip), a legacy VTK or STL
        dump, whatever its name.

    Returns
    -------
    iterable of Frame
        Its frames. A file no format claims is read as a text dump, whose reader then
        names its first line in the error.

    Raises
    ------
    UnknownFormatError
        The file is of a format slitflow writes but does not read (``pvd``).

    Examples
    --------
    >>> [fr.natoms for fr in read_any("tests/data/liggghts_case/post/particles_0.dump")]
    [108]
    """
    fmt = guess_format(path)
    if fmt is None:
        fmt = FORMATS["lammps"]
    return fmt.open(path)
