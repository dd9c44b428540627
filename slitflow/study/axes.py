"""Sweep axes over any scalar field (``[sweep.fields]``): their names, points and id tokens.

A study may vary any scalar field of a case section besides the classic axes (slopes, outlet
widths, model, rolling, seeds): ``"contact.friction" = [0.4, 0.577, 0.7]``. The axes combine
with each other as a product (every combination) or, with ``sweep.combine = "zip"``, value by
value; the resulting points multiply the classic axes, so each slope x outlet x model x rolling
x replicate runs at every point, and each point gets its own closed reference (F0 depends on
the friction as much as F_max does).

An axis is named by the field's own key (``friction`` for ``contact.friction``), which is what
case ids, ``run --filter``, the ``metrics.csv`` column and the report's figures use. Where that
key would be ambiguous -- the same key in another swept section, or a name the case entries and
metrics tables already have (``slit_count``, ``seed``, ``theta``) -- the name is
``section_key`` (``barrier_slit_count``).
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from dataclasses import dataclass
from typing import Any

#: What a case id may be: a folder name and a deck word (``slitflow.prepare.deck.word``, which
#: also allows '/' and '*', but not in a folder name), without '..'.
CASE_ID = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]{0,127}$")
_UNSAFE = re.compile(r"[^A-Za-z0-9.\-]+")

#: Names the case entries of study.json, ``run --filter`` and metrics.csv already use.
RESERVED = frozenset({
    "id", "dir", "input_hash", "axes", "case", "slope", "theta", "sr", "s_r", "s", "rep",
    "slit_width", "slit_over_r", "slit_count", "slit_spacing", "open_width", "open_area_ratio",
    "closed",
    "replicate", "seed", "model", "rolling", "state", "reason", "flags", "n", "released_mass",
    "passed_mass", "retained_mass",
})


@dataclass(frozen=True)
class Axis:
    """One swept field: its short ``name``, dotted ``field`` and values in study order."""

    name: str
    field: str
    values: tuple

    def token(self, value: Any) -> str:
        """The case-id part of ``value`` on this axis: ``friction0.4``, ``packing-settled``."""
        return self.name + format_value(value)

    def to_json(self) -> dict:
        return {"name": self.name, "field": self.field, "values": list(self.values)}


def _number(x: float) -> str:
    """The shortest ``%g`` text that reads back as ``x`` (what the user typed, as a rule), with
    the exponent without '+' or leading zeros: 0.4, 2500.5, 1e6, 2.5e-5."""
    for digits in range(1, 18):
        text = f"{x:.{digits}g}"
        if float(text) == x:
            break
    mantissa, _, exponent = text.partition("e")
    if exponent:
        sign = "-" if exponent.startswith("-") else ""
        text = f"{mantissa}e{sign}{exponent.lstrip('+-').lstrip('0') or '0'}"
    return text


def format_value(value: Any) -> str:
    """A compact, exact text of one axis value for case ids and labels: numbers as their
    shortest ``%g`` (distinct values give distinct texts), booleans and words after a '-'."""
    if isinstance(value, bool):
        return "-" + str(value).lower()
    if isinstance(value, float):
        if math.isfinite(value) and value == int(value) and abs(value) < 1e5:
            return str(int(value))
        return _number(value)
    if isinstance(value, int):
        return str(value)
    return "-" + _UNSAFE.sub("-", str(value)).replace("..", "-")


def axes_of(fields: dict[str, list]) -> list[Axis]:
    """The :class:`Axis` of each entry of a resolved ``sweep.fields`` table, in file order."""
    keys = [name.split(".", 1)[1] for name in fields]
    out = []
    for (name, values), key in zip(fields.items(), keys, strict=True):
        short = key
        if keys.count(key) > 1 or key.lower() in RESERVED:
            short = name.replace(".", "_")
        out.append(Axis(short, name, tuple(values)))
    return out


def study_axes(study: dict) -> list[Axis]:
    """The axes of a resolved study (none without ``sweep.fields``)."""
    return axes_of(study["sweep"].get("fields") or {})


def sweep_points(study: dict) -> list[dict[str, Any]]:
    """Each point of the ``sweep.fields`` axes as {dotted field: value}: the product of the axes
    (or, with ``sweep.combine = "zip"``, their i-th values together); ``[{}]`` without axes."""
    fields = study["sweep"].get("fields") or {}
    if not fields:
        return [{}]
    names = list(fields)
    if study["sweep"].get("combine") == "zip":
        combos = zip(*fields.values(), strict=True)
    else:
        combos = itertools.product(*fields.values())
    return [dict(zip(names, combo, strict=True)) for combo in combos]


def apply_point(study: dict, point: dict[str, Any]) -> dict:
    """A copy of ``study`` with each field of ``point`` set in its own section: the study as if
    the user had written those values there (what a case of that point is built from)."""
    out = copy.deepcopy(study)
    for name, value in point.items():
        section, key = name.split(".", 1)
        out[section][key] = value
    return out
