"""The one way slitflow keeps things a user picks by name: file formats, run backends,
verification benchmarks.

A :class:`Registry` maps a name to a thing. Each thing registers itself from its own module
(``FORMATS.register(...)`` at the bottom of the module that defines it, as meshio's formats call
``register_format``), so adding a format, a backend or a benchmark is adding a module and its
name to the registry's list of built-in modules; no central table to edit beside it.

Why the list of modules: the command line stays lazy. ``slitflow --help`` imports no format,
backend or benchmark; a registry imports its modules the first time it is asked for a name
(:meth:`Registry.names`, ``registry[name]``), in the listed order, which is also the order its
names are shown in. A name registered twice is refused (:class:`DuplicateNameError`): two
modules claiming ``h5`` would otherwise make which one wins depend on the import order.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Sequence
from typing import Generic, TypeVar

from slitflow.errors import SlitflowError

__all__ = ["DuplicateNameError", "Registry", "UnknownNameError"]

T = TypeVar("T")


class DuplicateNameError(SlitflowError, ValueError):
    """A name is registered twice in one registry."""


class UnknownNameError(SlitflowError, KeyError):
    """No thing of that name is registered; the message lists the known names."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else type(self).__name__


class Registry(Generic[T]):
    """Things of one kind by name, filled by the modules that define them.

    Parameters
    ----------
    kind : str
        What the things are, for messages (``"format"``, ``"run backend"``).
    modules : sequence of str
        The modules that register the built-in things, imported on first use.
    unknown : type
        The error raised for a name nobody registered (a :class:`UnknownNameError` subclass).

    Examples
    --------
    >>> colours = Registry("colour")
    >>> colours.register("red", (1.0, 0.0, 0.0))
    (1.0, 0.0, 0.0)
    >>> colours["red"], colours.names()
    ((1.0, 0.0, 0.0), ['red'])
    >>> colours.register("red", (0.9, 0.0, 0.0))
    Traceback (most recent call last):
    ...
    slitflow.registry.DuplicateNameError: colour 'red' is registered twice
    >>> colours["blue"]
    Traceback (most recent call last):
    ...
    slitflow.registry.UnknownNameError: unknown colour 'blue' (known: red)
    """

    def __init__(self, kind: str, modules: Sequence[str] = (),
                 unknown: type[UnknownNameError] = UnknownNameError) -> None:
        self.kind = kind
        self.modules = tuple(modules)
        self.unknown = unknown
        self._items: dict[str, T] = {}
        self._loaded = not self.modules

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}, {len(self._items)} registered)"

    def register(self, name: str, item: T) -> T:
        """Add ``item`` as ``name``; returns it. A name already taken is a
        :class:`DuplicateNameError`."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"a {self.kind} needs a non-empty name, not {name!r}")
        if name in self._items:
            raise DuplicateNameError(f"{self.kind} {name!r} is registered twice")
        self._items[name] = item
        return item

    def load(self) -> None:
        """Import the modules of the built-in things (once; each registers its own)."""
        if self._loaded:
            return
        self._loaded = True
        for module in self.modules:
            importlib.import_module(module)

    def __getitem__(self, name: str) -> T:
        self.load()
        try:
            return self._items[name]
        except KeyError:
            raise self.unknown(f"unknown {self.kind} {name!r} "
                               f"(known: {', '.join(self._items) or 'none'})") from None

    def __contains__(self, name: object) -> bool:
        self.load()
        return name in self._items

    def __iter__(self) -> Iterator[str]:
        self.load()
        return iter(list(self._items))

    def __len__(self) -> int:
        self.load()
        return len(self._items)

    def names(self) -> list[str]:
        """The registered names, in registration order."""
        self.load()
        return list(self._items)

    def items(self) -> list[tuple[str, T]]:
        """``(name, thing)`` pairs, in registration order."""
        self.load()
        return list(self._items.items())

    def values(self) -> list[T]:
        """The registered things, in registration order."""
        self.load()
        return list(self._items.values())
