"""Rendering LIGGGHTS decks from the Jinja templates in ``templates/``.

A LIGGGHTS deck is a program: ``shell``, ``include`` and variable substitution make any string
that reaches it executable. So the environment is strict: undefined names fail
(``StrictUndefined``), numbers go through :func:`num` (finite ints/floats only, rendered with
``repr`` precision), and strings through :func:`word`, which accepts only a short identifier or a
relative path of safe characters. Nothing else is autoescaped or passed through.
"""

from __future__ import annotations

import functools
import math
import os
import re
from pathlib import Path
from typing import Any

import jinja2

from slitflow.errors import SlitflowError

TEMPLATE_ENV = "SLITFLOW_TEMPLATES"
_WORD = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-/*]{0,127}$")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


class DeckValueError(SlitflowError, ValueError):
    """A value that may not be written into a deck."""


def templates_dir() -> Path:
    """The deck templates: ``$SLITFLOW_TEMPLATES``, else the package's ``templates`` (in the
    repository a link to the top-level ``templates/``; in a wheel a copy of it)."""
    env = os.environ.get(TEMPLATE_ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parent.parent / "templates"


def num(value: Any) -> str:
    """Render a finite number exactly (``repr``), refusing anything that is not a number."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise DeckValueError(f"not a number: {value!r}")
    if isinstance(value, float):
        if not math.isfinite(value):
            raise DeckValueError(f"not a finite number: {value!r}")
        return _Checked(repr(value))
    return _Checked(str(value))


def word(value: Any) -> str:
    """Render a whitelisted identifier or relative path (no spaces, quotes, ``$``, ``..``)."""
    if not isinstance(value, str) or not _WORD.match(value) or ".." in value:
        raise DeckValueError(f"not an allowed deck word: {value!r}")
    return _Checked(value)


def environment(root: Path | None = None, extra: tuple[Path, ...] = ()) -> jinja2.Environment:
    """The Jinja environment every deck is rendered with; ``extra`` folders are searched first
    (for decks that live elsewhere but include the shared partials)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader([str(p) for p in (*extra, root or templates_dir())]),
        undefined=jinja2.StrictUndefined,
        autoescape=False,
        keep_trailing_newline=True,
        trim_blocks=False,
        lstrip_blocks=False,
    )
    env.filters["num"] = num
    env.filters["word"] = word
    env.finalize = _finalize
    return env


def _finalize(value: Any) -> Any:
    """Every ``{{ }}`` output passes here: numbers are rendered by :func:`num`, strings must be
    deck words unless they were produced by a filter (already a checked str subclass)."""
    if isinstance(value, jinja2.Undefined):
        return str(value)  # StrictUndefined raises here, naming the missing variable
    if isinstance(value, _Checked):
        return str(value)
    if isinstance(value, bool):
        raise DeckValueError(f"booleans are not deck values: {value!r}")
    if isinstance(value, int | float):
        return num(value)
    if isinstance(value, str):
        return word(value)
    raise DeckValueError(f"not a deck value: {value!r}")


class _Checked(str):
    """A string built by slitflow itself from checked parts (e.g. a model argument list)."""


def trusted(text: str) -> _Checked:
    """Mark a string assembled by slitflow from fixed keywords and :func:`num` output.

    Each token must be a deck word or a number, so even a trusted string cannot smuggle a
    quote, a ``$`` or a command separator into the deck.
    """
    for tok in text.split():
        if _NUMBER.match(tok):
            continue
        if not _WORD.match(tok) or ".." in tok:
            raise DeckValueError(f"not an allowed deck token: {tok!r}")
    return _Checked(text)


@functools.lru_cache(maxsize=32)
def _shared_environment(root: Path, extra: tuple[Path, ...]) -> jinja2.Environment:
    """One :func:`environment` per template search path for :func:`render`: Jinja keeps the
    templates it compiled per environment (and recompiles one whose file changed), and
    compiling is most of the cost of rendering a study's decks anew for every case."""
    return environment(root, extra)


def render(template: str, context: dict[str, Any], root: Path | None = None,
           extra: tuple[Path, ...] = ()) -> str:
    """Render ``template`` (a path inside the templates folder) with ``context``."""
    env = _shared_environment(Path(root or templates_dir()), tuple(map(Path, extra)))
    return env.get_template(template).render(**context)
