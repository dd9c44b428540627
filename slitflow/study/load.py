"""Reading, merging and validating study files.

A study is resolved in layers: the schema defaults (Table 1), then an optional preset, then the
user's file. Every problem found is collected, so that a user fixing a file sees all of them at
once, one line each, naming the field, the value and what is allowed.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from slitflow.errors import SlitflowError
from slitflow.study.consistency import consistency_problems, shown, sweep_point_problems
from slitflow.study.schema import BY_PATH, SECTIONS, Field, defaults

PRESET_PACKAGE = "slitflow.study.presets"
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\-]{0,63}$")


class StudyError(SlitflowError):
    """A study that cannot be used; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str], source: str = "study"):
        self.problems = problems
        self.source = source
        super().__init__("\n".join(f"{source}: {p}" for p in problems))

    def lines(self) -> list[str]:
        return [f"{self.source}: {p}" for p in self.problems]


def list_presets() -> dict[str, str]:
    """Embedded presets by name, with the description each one gives of itself."""
    out = {}
    for entry in sorted(resources.files(PRESET_PACKAGE).iterdir(), key=lambda p: p.name):
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            out[entry.name[:-5]] = data.get("study", {}).get("description", "")
    return out


def preset_text(name: str, source: str = "preset") -> str:
    """TOML text of an embedded preset."""
    presets = list_presets()
    if name not in presets:
        raise StudyError([f"preset = {name!r}: must be one of {', '.join(map(repr, presets))}"],
                         source)
    return (resources.files(PRESET_PACKAGE) / f"{name}.toml").read_text(encoding="utf-8")


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML, turning a syntax error into a one-line :class:`StudyError`."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError([f"not valid TOML: {exc}"], source) from None


def _check_scalar(f: Field, value: Any, base: str) -> tuple[Any, str | None]:
    """Coerce and range-check one scalar against ``f`` (``base`` is its kind without 's')."""
    if base == "float":
        if isinstance(value, bool) or not isinstance(value, int | float):
            return value, f"must be a number ({f.unit}), {f.range_text()}"
        value = float(value)
        if not math.isfinite(value):
            return value, f"must be a finite number, {f.range_text()}"
    elif base in ("int", "seed"):
        if isinstance(value, bool) or not isinstance(value, int):
            return value, f"must be an integer, {f.range_text()}"
    elif base == "bool":
        if not isinstance(value, bool):
            return value, "must be true or false"
        return value, None
    elif base == "name":
        if not isinstance(value, str) or not _NAME.match(value):
            return value, "must be 1-64 letters, digits, '_', '.' or '-', starting with a " \
                          "letter or digit"
        return value, None
    elif base == "str":
        if not isinstance(value, str):
            return value, f"must be a string, {f.range_text()}"
        if f.choices and value not in f.choices:
            return value, f"must be {f.range_text()}"
        return value, None
    if f.lo is not None and (value < f.lo or (f.lo_open and value == f.lo)):
        return value, f"must be {f.range_text()}"
    if f.hi is not None and (value > f.hi or (f.hi_open and value == f.hi)):
        return value, f"must be {f.range_text()}"
    return value, None


def _check_rects(f: Field, value: Any) -> tuple[Any, str | None]:
    """A list of {y = [lo, hi], z = [lo, hi]} tables, each range increasing, as floats."""
    if not isinstance(value, list) or not value:
        return value, f"must be a {f.range_text()}"
    out = []
    for k, item in enumerate(value, start=1):
        if not isinstance(item, dict) or set(item) != {"y", "z"}:
            return value, f"opening {k} must be a table {{y = [lo, hi], z = [lo, hi]}}"
        rect = {}
        for axis in ("y", "z"):
            r = item[axis]
            if (not isinstance(r, list) or len(r) != 2
                    or any(isinstance(v, bool) or not isinstance(v, int | float)
                           or not math.isfinite(v) for v in r)):
                return value, f"opening {k}: {axis} must be [lo, hi], two numbers in metres"
            if not r[0] < r[1]:
                return value, f"opening {k}: {axis} = {r} must have lo < hi"
            rect[axis] = [float(r[0]), float(r[1])]
        out.append(rect)
    return out, None


def _check_pairs(f: Field, value: Any) -> tuple[Any, str | None]:
    """A non-empty list of [a, b] pairs of finite numbers, each >= ``f.lo``, as floats."""
    if not isinstance(value, list) or not value:
        return value, f"must be a {f.range_text()}"
    out = []
    for k, item in enumerate(value, start=1):
        if (not isinstance(item, list) or len(item) != 2
                or any(isinstance(v, bool) or not isinstance(v, int | float)
                       or not math.isfinite(v) for v in item)):
            return value, f"pair {k} must be [time, discharge], two numbers"
        if f.lo is not None and min(item) < f.lo:
            return value, f"pair {k} = {item}: numbers must be >= {f.lo:g}"
        out.append([float(item[0]), float(item[1])])
    return out, None


def check_field(f: Field, value: Any) -> tuple[Any, str | None]:
    """Type- and range-check ``value`` for field ``f``; returns (coerced value, problem)."""
    if value is None:
        return None, None if f.optional else "is required"
    if f.kind == "rects":
        return _check_rects(f, value)
    if f.kind == "pairs":
        return _check_pairs(f, value)
    if f.kind == "table":
        return check_sweep_fields(value)
    if f.kind.endswith("s"):
        if not isinstance(value, list) or not value:
            return value, f"must be a non-empty list, each {f.range_text()}"
        out = []
        for item in value:
            item, problem = _check_scalar(f, item, f.kind[:-1])
            if problem:
                return value, f"item {shown(item)} {problem}"
            out.append(item)
        if len(set(out)) != len(out):
            return value, "must not repeat a value"
        return out, None
    return _check_scalar(f, value, f.kind)


#: Scalar kinds a sweep axis may take; sections and fields that are not case parameters or that
#: the classic sweep axes already vary.
SWEEPABLE_KINDS = ("float", "int", "bool", "str", "name")
NOT_SWEEPABLE_SECTIONS = ("study", "sweep")
SWEPT_BY = {"contact.model": "sweep.model", "contact.rolling": "sweep.rolling",
            "particles.seed": "sweep.seeds or sweep.replicates"}


def _flatten(table: dict, prefix: str = "") -> dict[str, Any]:
    """``{"contact": {"friction": [..]}}`` (TOML's unquoted dotted keys) -> ``{"contact.friction":
    [..]}``, so both spellings of a key work."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and name not in BY_PATH:
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def check_sweep_fields(value: Any) -> tuple[Any, str | None]:
    """``sweep.fields``: each key a sweepable scalar field, each value a non-empty list of
    distinct values, every one of them checked as if written in its own section."""
    if not isinstance(value, dict):
        return value, 'must be a table of "section.field" = [values], e.g. ' \
                      '"contact.friction" = [0.4, 0.7]'
    out: dict[str, list] = {}
    for name, values in _flatten(value).items():
        where = f'"{name}" = {shown(values)}'
        f = BY_PATH.get(name)
        if f is None:
            return value, f"{where}: unknown field; give a scalar field by its dotted name, " \
                          f"e.g. \"contact.friction\" (docs/study-file.md lists them)"
        if f.section in NOT_SWEEPABLE_SECTIONS:
            allowed = ", ".join(s for s in SECTIONS if s not in NOT_SWEEPABLE_SECTIONS)
            return value, f"{where}: fields of [{f.section}] are not case parameters; sweep " \
                          f"a field of {allowed}"
        if name in SWEPT_BY:
            return value, f"{where}: is swept by {SWEPT_BY[name]}; use that instead"
        if f.kind not in SWEEPABLE_KINDS:
            return value, f"{where}: is not a scalar field ({f.kind}); only fields holding " \
                          f"one value can be swept"
        if not isinstance(values, list) or not values:
            return value, f"{where}: must be a non-empty list of values, each " \
                          f"{f.range_text()}"
        items = []
        for item in values:
            checked, problem = _check_scalar(f, item, f.kind)
            if problem:
                return value, f"{where}: item {shown(item)} {problem}"
            items.append(checked)
        if len(set(items)) != len(items):
            return value, f"{where}: must not repeat a value"
        out[name] = items
    return out, None


def merge_layer(study: dict, layer: dict, source: str, problems: list[str]) -> None:
    """Overlay one parsed TOML layer onto ``study`` in place, recording unknown names."""
    for section, table in layer.items():
        if section == "preset":
            continue
        if section not in SECTIONS:
            problems.append(f"[{section}]: unknown section; allowed: {', '.join(SECTIONS)}")
            continue
        if not isinstance(table, dict):
            problems.append(f"{section}: must be a table [{section}]")
            continue
        if section == "sweep" and ("slit_width" in table) != ("slit_over_r" in table):
            # Giving one outlet unit replaces the other one of the layer below.
            study["sweep"]["slit_width" if "slit_over_r" in table else "slit_over_r"] = None
        for key, value in table.items():
            path = f"{section}.{key}"
            if path not in BY_PATH:
                known = ", ".join(k.split(".", 1)[1] for k in BY_PATH if k.startswith(section))
                problems.append(f"{path}: unknown field; [{section}] has {known}")
                continue
            study[section][key] = value


def resolve(user_text: str | None = None, preset: str | None = None,
            source: str = "study") -> dict[str, dict[str, Any]]:
    """Defaults, then ``preset``, then the user's TOML text; validated. Raises StudyError."""
    study = defaults()
    problems: list[str] = []
    user = parse_toml(user_text, source) if user_text is not None else {}
    file_preset = user.get("preset")
    if file_preset is not None and not isinstance(file_preset, str):
        raise StudyError([f"preset = {shown(file_preset)}: must be a preset name"], source)
    for name in (preset, file_preset):
        if name:
            merge_layer(study, parse_toml(preset_text(name, source), f"preset {name}"),
                        f"preset {name}", problems)
    merge_layer(study, user, source, problems)
    for path, f in BY_PATH.items():
        value, problem = check_field(f, study[f.section][f.key])
        if problem and f.kind == "table":
            problems.append(f"{path}.{problem}")
        elif problem:
            problems.append(f"{path} = {shown(value)}: {problem}")
        else:
            study[f.section][f.key] = value
    if not problems:
        problems += (sweep_point_problems(study) if study["sweep"]["fields"]
                     else consistency_problems(study))
    if problems:
        raise StudyError(problems, source)
    return study


def resolve_mesh_path(study: dict, base: Path) -> None:
    """A relative ``barrier.mesh`` is relative to the study file's folder: make it absolute,
    so that the study folder's copy of the study resolves it too."""
    mesh = study["barrier"]["mesh"]
    if mesh is not None and not Path(mesh).is_absolute():
        study["barrier"]["mesh"] = str((base / mesh).resolve())


def load_study(path: str | Path | None = None, preset: str | None = None) -> dict:
    """Resolve a study from a file and/or a preset name (the public entry point).

    Parameters
    ----------
    path : path, optional
        A study file (TOML, ``docs/study-file.md``); a relative ``barrier.mesh`` in it is taken
        relative to the file's folder.
    preset : str, optional
        A preset (``slitflow prepare --list-presets``) the file's fields override.

    Returns
    -------
    dict
        The resolved study: one table per section, every field present and checked, in SI
        units (lengths in m, times in s, angles in deg).

    Raises
    ------
    StudyError
        Every problem of the file at once, one line each naming the field.

    Notes
    -----
    Layers: the schema defaults (Table 1 of the paper), then the preset, then the file, so a
    file only says what differs. Nothing is written; :func:`slitflow.prepare.prepare` writes
    the case folders of the result.

    Examples
    --------
    >>> study = load_study(preset="smoke")
    >>> study["particles"]["diameter"], study["sweep"]["slopes"]
    (0.1, [40.0])
    """
    text = None
    source = f"preset {preset}" if preset else "study"
    if path is not None:
        p = Path(path)
        source = str(p)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise StudyError([f"cannot read the study file: {exc.strerror}"], source) from None
        except UnicodeDecodeError:
            raise StudyError(["not a UTF-8 text file"], source) from None
    study = resolve(text, preset, source)
    resolve_mesh_path(study, Path(path).parent if path is not None else Path.cwd())
    return study


def copy_study(study: dict) -> dict:
    return copy.deepcopy(study)
