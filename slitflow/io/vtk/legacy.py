"""Frames from the other files LIGGGHTS' dump styles write: legacy VTK and ASCII STL.

* ``dump custom/vtk`` and ``dump atom/vtk``: ``# vtk DataFile`` POLYDATA, one vertex per atom,
  point arrays in a ``FIELD`` (``id``, ``type``, ``v`` (3), ``f`` (3), ``omega`` (3), ``radius``,
  ``f_Temp[0]``, ...). The 3-component arrays become the dump's column names (``vx vy vz``,
  ``fx fy fz``, ``omegax ...``, ``ix iy iz``; others ``name[1] name[2] name[3]``), so a VTK
  frame and a ``dump custom`` frame of the same atoms have the same columns.
* ``dump mesh/vtk`` and ``dump mesh/gran/VTK``: POLYDATA with POLYGONS and per-cell arrays
  (``stress``, ``v``, ``wear``, ...); ``dump mesh/stl``: ASCII STL. These become mesh frames:
  one row per cell (``x y z`` its centroid) plus :attr:`Frame.mesh_points`/``mesh_cells``.

One file is one frame; its step is the number in the file name (the ``*`` of the dump line),
and its box comes from the ``*boundingBox*`` file ``custom/vtk`` writes next to it, if present.
Both the VTK 5.1 cell layout (``OFFSETS``/``CONNECTIVITY``) and the older one are read; binary
legacy VTK is refused with a one-line reason.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from slitflow.io.dump.paths import step_from_name
from slitflow.io.errors import DumpFormatError
from slitflow.io.frame import Frame

__all__ = ["read_vtk_frame", "read_stl_frame", "VECTOR_NAMES"]

#: Names of 3-component VTK arrays as the dump columns they came from.
VECTOR_NAMES = {"v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"),
                "omega": ("omegax", "omegay", "omegaz"), "i": ("ix", "iy", "iz"),
                "tq": ("tqx", "tqy", "tqz"), "x": ("x", "y", "z")}
_INT_TYPES = {"int", "long", "short", "char", "unsigned_int", "unsigned_long", "vtktypeint64",
              "vtkidtype", "unsigned_char", "unsigned_short"}
_KEYWORDS = {"POINTS", "VERTICES", "POLYGONS", "LINES", "TRIANGLE_STRIPS", "CELLS", "CELL_TYPES",
             "POINT_DATA", "CELL_DATA", "FIELD", "SCALARS", "VECTORS", "NORMALS", "METADATA"}


class _Tokens:
    """Whitespace tokens of a VTK file with the line of any one of them (for messages)."""

    def __init__(self, path: Path, text: bytes) -> None:
        self.path, self.text = str(path), text
        self.toks = text.split()
        self.i = 0

    def line_of(self, i: int) -> int:
        """1-based line of token ``i`` (only computed for an error message)."""
        pos = 0
        for m, _ in zip(re.finditer(rb"\S+", self.text), range(i + 1), strict=False):
            pos = m.start()
        return self.text.count(b"\n", 0, pos) + 1

    def fail(self, reason: str, i: int | None = None) -> DumpFormatError:
        return DumpFormatError(self.path, self.line_of(self.i if i is None else i), reason)

    def word(self) -> str:
        if self.i >= len(self.toks):
            raise self.fail("file ends early (truncated?)", len(self.toks) - 1)
        t = self.toks[self.i].decode("ascii", "replace")
        self.i += 1
        return t

    def int(self, what: str) -> int:
        w = self.word()
        try:
            return int(w)
        except ValueError:
            raise self.fail(f"expected {what}, found {w!r}", self.i - 1) from None

    def numbers(self, n: int, as_int: bool, what: str) -> np.ndarray:
        if self.i + n > len(self.toks):
            raise self.fail(f"file ends inside {what}: {n} values declared, "
                            f"{len(self.toks) - self.i} present (truncated?)",
                            len(self.toks) - 1)
        chunk = self.toks[self.i:self.i + n]
        try:
            a = np.array(chunk, dtype=np.float64)
        except ValueError:
            raise self.fail(f"not a number in {what}") from None
        self.i += n
        return a.astype(np.int64) if as_int else a


def _cells(tk: _Tokens, version: float, a: int, b: int, what: str) -> list[np.ndarray]:
    """Cells of a VERTICES/POLYGONS/CELLS section as arrays of point indices."""
    if version >= 5.0:
        tk.word()  # OFFSETS
        tk.word()  # type
        off = tk.numbers(a, True, f"{what} offsets")
        tk.word()  # CONNECTIVITY
        tk.word()
        conn = tk.numbers(b, True, f"{what} connectivity")
        return [conn[off[k]:off[k + 1]] for k in range(a - 1)]
    flat = tk.numbers(b, True, what)
    out, k = [], 0
    for _ in range(a):
        n = int(flat[k])
        out.append(flat[k + 1:k + 1 + n])
        k += 1 + n
    return out


def _add_array(cols: dict[str, np.ndarray], name: str, data: np.ndarray, ncomp: int) -> None:
    if ncomp == 1:
        cols[name] = data
        return
    data = data.reshape(-1, ncomp)
    names = VECTOR_NAMES.get(name) if ncomp == 3 else None
    for k in range(ncomp):
        cols[names[k] if names else f"{name}[{k + 1}]"] = np.ascontiguousarray(data[:, k])


def _data_section(tk: _Tokens, n: int, cols: dict[str, np.ndarray]) -> None:
    """The arrays after POINT_DATA/CELL_DATA, up to the next section keyword."""
    while tk.i < len(tk.toks):
        key = tk.toks[tk.i].decode("ascii", "replace")
        if key == "FIELD":
            tk.word()
            tk.word()
            for _ in range(tk.int("the number of arrays")):
                name = tk.word()
                ncomp, ntup = tk.int("components"), tk.int("tuples")
                typ = tk.word().lower()
                _add_array(cols, name, tk.numbers(ncomp * ntup, typ in _INT_TYPES, name), ncomp)
        elif key in ("SCALARS", "VECTORS", "NORMALS"):
            tk.word()
            name, typ = tk.word(), tk.word().lower()
            ncomp = 3 if key != "SCALARS" else 1
            if key == "SCALARS" and tk.i < len(tk.toks) and tk.toks[tk.i].isdigit():
                ncomp = tk.int("components")
            if key == "SCALARS" and tk.i < len(tk.toks) and tk.toks[tk.i] == b"LOOKUP_TABLE":
                tk.i += 2
            _add_array(cols, name, tk.numbers(ncomp * n, typ in _INT_TYPES, name), ncomp)
        else:
            return


def _bounding_box(path: Path) -> np.ndarray:
    """Box of a ``custom/vtk`` frame from its ``*boundingBox*`` file (NaN if there is none)."""
    box = np.full((3, 2), np.nan)
    bb = path.with_name(re.sub(r"(\d+)(\D*)$", r"boundingBox_\1\2", path.name, count=1))
    try:
        toks = bb.read_bytes().split()
        for ax, key in enumerate((b"X_COORDINATES", b"Y_COORDINATES", b"Z_COORDINATES")):
            k = toks.index(key)
            n = int(toks[k + 1])
            vals = [float(t) for t in toks[k + 3:k + 3 + n]]
            box[ax] = (min(vals), max(vals))
    except (OSError, ValueError, IndexError):
        return np.full((3, 2), np.nan)
    return box


def read_vtk_frame(path: str | os.PathLike, text: bytes) -> Frame:
    """One legacy-VTK file as a particle frame (vertices) or a mesh frame (polygons/cells).

    Parameters
    ----------
    path : path
        The file (for messages, and the step in its name).
    text : bytes
        Its content (decompressed).

    Returns
    -------
    Frame
        Points with their point arrays as columns, or a mesh frame (one row per cell).
    """
    path = Path(path)
    version, tk = _vtk_header(path, text)
    points, cells, pdata, cdata = _vtk_sections(tk, version)
    step = step_from_name(path)
    if cells is not None and len(cells):
        return _mesh_frame(path, step, points, cells, cdata)
    cols = {"x": points[:, 0].copy(), "y": points[:, 1].copy(), "z": points[:, 2].copy()}
    for name, a in pdata.items():
        if len(a) != len(points):
            raise DumpFormatError(path, None, f"point array {name!r} has {len(a)} values for "
                                  f"{len(points)} points")
        cols[name] = a
    order = [c for c in ("id", "type") if c in cols] + [c for c in cols if c not in ("id",
                                                                                       "type")]
    return Frame(timestep=step, natoms=len(points), box=_bounding_box(path),
                 columns={c: cols[c] for c in order}, source=str(path), line=1)


def _vtk_header(path: Path, text: bytes) -> tuple[float, _Tokens]:
    """The file version, and the tokens positioned after the four header lines (ASCII
    POLYDATA or UNSTRUCTURED_GRID only)."""
    lines = text.split(b"\n", 4)
    if len(lines) < 4:
        raise DumpFormatError(path, 1, "file ends inside the VTK header")
    m = re.search(rb"Version\s+(\d+(\.\d+)?)", lines[0])
    version = float(m.group(1)) if m else 3.0
    if lines[2].strip().upper() != b"ASCII":
        raise DumpFormatError(path, 3, f"{lines[2].strip()[:20].decode('ascii', 'replace')!r} "
                              "legacy VTK is not read (only ASCII, as LIGGGHTS writes it)")
    dataset = lines[3].split()[1:2]
    if dataset not in ([b"POLYDATA"], [b"UNSTRUCTURED_GRID"]):
        raise DumpFormatError(path, 4, f"VTK dataset {lines[3].strip()[:40]!r} holds no atoms "
                              "or mesh (only POLYDATA and UNSTRUCTURED_GRID)")
    tk = _Tokens(path, text)
    tk.i = len(b"\n".join(lines[:4]).split())
    return version, tk


def _vtk_sections(tk: _Tokens, version: float):
    """(points, polygon cells or None, point arrays, cell arrays) of the sections after the
    header."""
    points = np.empty((0, 3))
    cells: list[np.ndarray] | None = None
    pdata: dict[str, np.ndarray] = {}
    cdata: dict[str, np.ndarray] = {}
    while tk.i < len(tk.toks):
        key = tk.word()
        if key == "POINTS":
            n = tk.int("the number of points")
            tk.word()
            points = tk.numbers(3 * n, False, "POINTS").reshape(n, 3)
        elif key in ("POLYGONS", "CELLS", "TRIANGLE_STRIPS", "LINES"):
            a, b = tk.int("a cell count"), tk.int("a cell size")
            cells = _cells(tk, version, a, b, key)
        elif key == "VERTICES":
            a, b = tk.int("a cell count"), tk.int("a cell size")
            _cells(tk, version, a, b, key)
        elif key == "CELL_TYPES":
            tk.numbers(tk.int("a cell count"), True, key)
        elif key == "POINT_DATA":
            _data_section(tk, tk.int("a point count"), pdata)
        elif key == "CELL_DATA":
            _data_section(tk, tk.int("a cell count"), cdata)
        elif key == "METADATA":
            while tk.i < len(tk.toks) and tk.toks[tk.i].decode("ascii", "replace") not in \
                    _KEYWORDS - {"METADATA"}:
                tk.i += 1
        else:
            raise tk.fail(f"unknown VTK section {key!r}", tk.i - 1)
    return points, cells, pdata, cdata


def _mesh_frame(path: Path, step: int, points: np.ndarray, cells: list[np.ndarray],
                cdata: dict[str, np.ndarray]) -> Frame:
    """A mesh frame: one row per cell, the cells padded with -1 to the widest."""
    width = max(len(c) for c in cells)
    conn = np.full((len(cells), width), -1, dtype=np.int64)
    for j, c in enumerate(cells):
        conn[j, :len(c)] = c
    return Frame(timestep=step, natoms=len(conn), box=_extent(points),
                 columns=_mesh_columns(points, conn, cdata), source=str(path), line=1,
                 mesh_points=points, mesh_cells=conn)


def _extent(points: np.ndarray) -> np.ndarray:
    if not len(points):
        return np.full((3, 2), np.nan)
    return np.column_stack([points.min(axis=0), points.max(axis=0)])


def _mesh_columns(points: np.ndarray, conn: np.ndarray, cdata: dict[str, np.ndarray]
                  ) -> dict[str, np.ndarray]:
    valid = conn >= 0
    pts = points[np.where(valid, conn, 0)]
    cen = (pts * valid[..., None]).sum(axis=1) / np.maximum(valid.sum(axis=1), 1)[:, None]
    cols = {"x": cen[:, 0].copy(), "y": cen[:, 1].copy(), "z": cen[:, 2].copy()}
    for name, a in cdata.items():
        cols[name] = a
    return cols


_VERTEX = re.compile(rb"^\s*vertex\s+(\S+)\s+(\S+)\s+(\S+)\s*$", re.MULTILINE)
_NORMAL = re.compile(rb"^\s*facet\s+normal\s+(\S+)\s+(\S+)\s+(\S+)\s*$", re.MULTILINE)


def read_stl_frame(path: str | os.PathLike, text: bytes) -> Frame:
    """One ASCII STL (``dump mesh/stl``) as a mesh frame: one row per triangle with its normal."""
    path = Path(path)
    if not re.search(rb"endsolid", text[-4096:]):
        raise DumpFormatError(path, text.count(b"\n") + 1,
                              "STL ends without 'endsolid' (truncated?)")
    try:
        v = np.array(_VERTEX.findall(text), dtype=float).reshape(-1, 3)
        nrm = np.array(_NORMAL.findall(text), dtype=float).reshape(-1, 3)
    except ValueError:
        raise DumpFormatError(path, None, "not a number in a vertex or normal line") from None
    if len(v) != 3 * len(nrm):
        raise DumpFormatError(path, None, f"{len(nrm)} facets but {len(v)} vertices "
                              "(3 per facet expected)")
    conn = np.arange(len(v), dtype=np.int64).reshape(-1, 3)
    cols = _mesh_columns(v, conn, {})
    cols.update(nx=nrm[:, 0].copy(), ny=nrm[:, 1].copy(), nz=nrm[:, 2].copy())
    return Frame(timestep=step_from_name(path), natoms=len(conn), box=_extent(v), columns=cols,
                 source=str(path), line=1, mesh_points=v, mesh_cells=conn)
