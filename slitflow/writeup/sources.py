"""The committed archives and report folders as the write-ups read them.

Every number a write-up quotes from a run comes through here, so a template names its source
in the expression itself: ``paper.metrics["theta20_Sr8"].pct_not_retained`` is column
``pct_not_retained`` of ``docs/reproduction/paper/metrics.csv``, row ``theta20_Sr8``;
``design.design.where(level="slope", model="covariate")`` the slope rows of
``docs/reproduction/design/design.csv``. A table is read once per render; a row or column
asked for that the file does not hold is an error naming the file, never a blank.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from slitflow.errors import SlitflowError

#: the CSV files of an archive or report folder, by the attribute a template names them with
TABLE_FILES = {"metrics": "metrics.csv", "replicates": "replicates.csv",
               "design": "design.csv", "classes": "classes.csv",
               "comparison": "comparison.csv"}


class SourceError(SlitflowError):
    """A template asked a source for a file, row or column it does not hold."""


class Column:
    """The values of one column over the rows of a :class:`Table` (NaN dropped by the
    statistics, kept in ``values``)."""

    def __init__(self, values: np.ndarray, name: str, source: str):
        self.values = values
        self.name = name
        self.source = source

    def _finite(self) -> np.ndarray:
        v = np.asarray(self.values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            raise SourceError(f"{self.source}: column {self.name!r} has no finite value "
                              "in the rows asked for")
        return v

    @property
    def min(self) -> float:
        return float(self._finite().min())

    @property
    def max(self) -> float:
        return float(self._finite().max())

    @property
    def mean(self) -> float:
        return float(self._finite().mean())

    @property
    def std(self) -> float:
        """Sample standard deviation (ddof = 1), as the report's replicate tables give it."""
        return float(self._finite().std(ddof=1))

    @property
    def sum(self) -> float:
        return float(self._finite().sum())

    def __len__(self) -> int:
        return len(self.values)

    def __iter__(self) -> Iterator:
        return iter(self.values.tolist())

    def __truediv__(self, other) -> Column:
        o = other.values if isinstance(other, Column) else other
        return Column(np.asarray(self.values, float) / np.asarray(o, float),
                      f"{self.name}/{getattr(other, 'name', other)}", self.source)

    def __mul__(self, other) -> Column:
        o = other.values if isinstance(other, Column) else other
        return Column(np.asarray(self.values, float) * np.asarray(o, float),
                      f"{self.name}*{getattr(other, 'name', other)}", self.source)


def _matches(series: pd.Series, want) -> pd.Series:
    """Rows where ``series`` equals ``want``; a tuple is a closed range, a list a set; booleans
    match the CSV's ``True``/``False`` text as well."""
    if isinstance(want, tuple):
        lo, hi = want
        return (series.astype(float) >= lo - 1e-9) & (series.astype(float) <= hi + 1e-9)
    if isinstance(want, list):
        mask = pd.Series(False, index=series.index)
        for w in want:
            mask |= _matches(series, w)
        return mask
    if isinstance(want, bool):
        return series.astype(str).str.lower().eq(str(want).lower())
    if isinstance(want, float | int):
        return np.isclose(pd.to_numeric(series, errors="coerce").astype(float), want,
                          rtol=0, atol=1e-6)
    return series.astype(str).eq(str(want))


class Table:
    """The rows of one CSV file, indexed by case id where the file has a ``case`` column."""

    def __init__(self, frame: pd.DataFrame, source: str):
        self.frame = frame
        self.source = source

    def __getitem__(self, case: str) -> pd.Series:
        if "case" not in self.frame.columns:
            raise SourceError(f"{self.source} has no case column")
        rows = self.frame[self.frame["case"].astype(str) == case]
        if len(rows) != 1:
            raise SourceError(f"{self.source}: {len(rows)} rows for case {case!r}, "
                              "one expected")
        return rows.iloc[0]

    def where(self, **conds) -> Table:
        """The rows matching every ``column=value`` (tuple: closed range, list: any of)."""
        mask = pd.Series(True, index=self.frame.index)
        for col, want in conds.items():
            if col not in self.frame.columns:
                raise SourceError(f"{self.source} has no column {col!r}")
            mask &= _matches(self.frame[col], want)
        out = Table(self.frame[mask], self.source)
        if not len(out):
            raise SourceError(f"{self.source}: no row with {conds}")
        return out

    def exclude(self, **conds) -> Table:
        """The rows not matching all of ``column=value``."""
        mask = pd.Series(True, index=self.frame.index)
        for col, want in conds.items():
            mask &= _matches(self.frame[col], want)
        return Table(self.frame[~mask], self.source)

    def col(self, name: str) -> Column:
        if name not in self.frame.columns:
            raise SourceError(f"{self.source} has no column {name!r}")
        return Column(self.frame[name].to_numpy(), name, self.source)

    def __getattr__(self, name: str) -> Column:
        if name.startswith("_") or name in ("frame", "source"):
            raise AttributeError(name)
        return self.col(name)

    def count(self, **conds) -> int:
        """How many rows match (0 allowed, unlike :meth:`where`)."""
        mask = pd.Series(True, index=self.frame.index)
        for col, want in conds.items():
            mask &= _matches(self.frame[col], want)
        return int(mask.sum())

    def sorted(self, *by: str) -> Table:
        return Table(self.frame.sort_values(list(by)), self.source)

    @property
    def rows(self) -> list[pd.Series]:
        return [r for _, r in self.frame.iterrows()]

    def __len__(self) -> int:
        return len(self.frame)

    def __iter__(self) -> Iterator[pd.Series]:
        return iter(self.rows)


class Folder:
    """An archive or report folder under ``docs/reproduction``: its CSV tables by name, and
    the case files' series."""

    def __init__(self, path: Path, label: str):
        self.path = path
        self.label = label
        self._tables: dict[str, Table] = {}

    def table(self, file: str) -> Table:
        if file not in self._tables:
            path = self.path / file
            if not path.is_file():
                raise SourceError(f"{path}: no such file (asked by a write-up template)")
            self._tables[file] = Table(pd.read_csv(path), f"{self.label}/{file}")
        return self._tables[file]

    def __getattr__(self, name: str) -> Table:
        if name in TABLE_FILES:
            return self.table(TABLE_FILES[name])
        raise AttributeError(name)

    def series(self, case: str, name: str) -> np.ndarray:
        """One column of a case file's ``series`` group (``docs/archive.md``), decoded to its
        physical values (the archive stores columns delta- and quantum-coded)."""
        import h5py

        from slitflow.archive.layout import decode_column

        path = self.path / "cases" / f"{case}.h5"
        if not path.is_file():
            raise SourceError(f"{path}: no such case file")
        with h5py.File(path, "r") as f:
            group = f.get("series")
            if group is None or name not in group:
                raise SourceError(f"{path}: no series {name!r}")
            return np.asarray(decode_column(group[name]))

    def attr(self, case: str, name: str):
        """An attribute of a case file (``input_hash``, ``state``, ...)."""
        import h5py

        path = self.path / "cases" / f"{case}.h5"
        with h5py.File(path, "r") as f:
            value = f.attrs[name]
        return value.decode() if isinstance(value, bytes) else value


class Archives:
    """The folders of ``docs/reproduction`` by name: ``A.paper``, ``A.design_retained50``;
    ``A.file("paper_halt_v1.csv")`` a table beside them."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self._folders: dict[str, Folder] = {}

    def __getattr__(self, name: str) -> Folder:
        if name.startswith("_") or name == "root":
            raise AttributeError(name)
        return self.folder(name)

    def folder(self, name: str) -> Folder:
        if name not in self._folders:
            path = self.root / name
            if not path.is_dir():
                raise SourceError(f"{path}: no such archive or report folder")
            self._folders[name] = Folder(path, f"docs/reproduction/{name}")
        return self._folders[name]

    def file(self, name: str) -> Table:
        path = self.root / name
        if not path.is_file():
            raise SourceError(f"{path}: no such file")
        return Table(pd.read_csv(path), f"docs/reproduction/{name}")

    @cached_property
    def names(self) -> list[str]:
        return sorted(p.name for p in self.root.iterdir() if p.is_dir())


def finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False
