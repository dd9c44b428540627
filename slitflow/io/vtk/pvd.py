"""ParaView output: particle frames as ``.vtp`` pieces of a ``.pvd`` series, barrier ``.vtp``.

What ParaView gets (``docs/paraview.md``)::

    <out>/case.pvd                  open this: the flow (block 0) and the barrier (block 1)
    <out>/particles.pvd             the particles alone
    <out>/particles/particles_<step>.vtp
    <out>/barrier.vtp               the barrier mesh (from meshes/barrier.stl), static
    <out>/barrier_load.pvd          with output.barrier_pressure: the per-triangle load

Why these choices:

* ``.pvd`` with ``.vtp`` pieces, because a ``.pvd`` cannot point at legacy ``.vtk`` files and it
  carries the *physical* time of each frame (``timestep="..."``), so ParaView's time axis is in
  seconds, not in steps.
* The barrier is its own ``.vtp`` referenced by every time step of ``case.pvd`` as ``part="1"``:
  one file on disk, but opening ``case.pvd`` alone shows flow and barrier together.
* The XML files are written here directly (binary, appended raw data, one vertex cell per
  particle so the "Surface" representation shows them) -- no VTK import, ~1 GB/s, and the output
  is checked by the tests with ParaView itself and with pyvista.
* Point data: ``velocity``, ``speed``, ``kinetic_energy`` (``0.5 m |v|^2``, needs ``mass``),
  ``angular_velocity``, ``radius``, ``id``, ``type`` and every other dump column by its name.
* Written into a staging folder and moved into place, the ``.pvd`` files last, so a reader never
  sees a series that points at missing pieces.
"""

from __future__ import annotations

import math
import os
import shutil
import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from slitflow.atomic import atomic_write_bytes, move_staged
from slitflow.folders import CASE_FILES
from slitflow.io.frame import Frame

__all__ = ["PvdSummary", "write_vtp", "write_pvd", "stl_to_vtp", "write_case_pvd"]

_VTK_TYPES = {
    np.dtype(np.float64): "Float64", np.dtype(np.float32): "Float32",
    np.dtype(np.int64): "Int64", np.dtype(np.int32): "Int32", np.dtype(np.uint8): "UInt8",
}
_VECTORS = {"velocity": ("vx", "vy", "vz"), "angular_velocity": ("omegax", "omegay", "omegaz"),
            "force": ("fx", "fy", "fz"), "torque": ("tqx", "tqy", "tqz")}


@dataclass
class PvdSummary:
    """What :func:`write_pvd` wrote."""

    pvd: Path
    n_steps: int = 0
    times: list[float] = field(default_factory=list)
    points: list[int] = field(default_factory=list)
    barrier: Path | None = None


def _xml_polydata(points: np.ndarray, point_data: dict[str, np.ndarray],
                  polys: np.ndarray | None = None,
                  cell_data: dict[str, np.ndarray] | None = None) -> bytes:
    """Serialise one PolyData as VTK XML with raw appended binary (UInt64 headers)."""
    n = len(points)
    blobs: list[bytes] = []
    offset = 0

    def array(name: str, a: np.ndarray, ncomp: int | None = None) -> str:
        nonlocal offset
        a = np.ascontiguousarray(a)
        if a.dtype not in _VTK_TYPES:
            a = a.astype(np.float64)
        raw = a.astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
        blobs.append(struct.pack("<Q", len(raw)) + raw)
        comps = ncomp if ncomp is not None else (a.shape[1] if a.ndim == 2 else 1)
        tag = (f'<DataArray type="{_VTK_TYPES[a.dtype]}" Name={quoteattr(name)} '
               f'NumberOfComponents="{comps}" format="appended" offset="{offset}"/>')
        offset += 8 + len(raw)
        return tag

    pd_tags = "".join(array(k, v) for k, v in point_data.items())
    cd_tags = "".join(array(k, v) for k, v in (cell_data or {}).items())
    pts_tag = array("Points", np.asarray(points, dtype=np.float64).reshape(n, 3), 3)
    if polys is None:
        verts = (array("connectivity", np.arange(n, dtype=np.int64), 1)
                 + array("offsets", np.arange(1, n + 1, dtype=np.int64), 1))
        cells = f"<Verts>{verts}</Verts>"
        nverts, npolys = n, 0
    else:
        valid = polys >= 0  # mesh cells of mixed size are padded with -1
        conn = array("connectivity", polys[valid].astype(np.int64), 1)
        offs = array("offsets", np.cumsum(valid.sum(axis=1), dtype=np.int64), 1)
        cells = f"<Polys>{conn}{offs}</Polys>"
        nverts, npolys = 0, len(polys)
    scal = next((k for k, v in point_data.items() if np.ndim(v) == 1), None)
    vec = next((k for k, v in point_data.items() if np.ndim(v) == 2), None)
    attrs = (f' Scalars="{scal}"' if scal else "") + (f' Vectors="{vec}"' if vec else "")
    head = (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64">\n<PolyData>\n'
        f'<Piece NumberOfPoints="{n}" NumberOfVerts="{nverts}" NumberOfLines="0" '
        f'NumberOfStrips="0" NumberOfPolys="{npolys}">\n'
        f"<PointData{attrs}>{pd_tags}</PointData>\n"
        + (f"<CellData>{cd_tags}</CellData>\n" if cd_tags else "") +
        f"<Points>{pts_tag}</Points>\n{cells}\n</Piece>\n</PolyData>\n"
        '<AppendedData encoding="raw">\n_'
    ).encode()
    return head + b"".join(blobs) + b"\n</AppendedData>\n</VTKFile>\n"


def frame_point_data(frame: Frame) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Points and ParaView point data of one frame (see module docstring for the names)."""
    n = frame.natoms
    cols = frame.columns
    pts = (frame.stack("x", "y", "z") if all(c in cols for c in "xyz") else np.zeros((n, 3)))
    data: dict[str, np.ndarray] = {}
    used = {"x", "y", "z"}
    for name, trip in _VECTORS.items():
        if all(c in cols for c in trip):
            data[name] = frame.stack(*trip)
            used.update(trip)
    if "velocity" in data:
        v2 = np.einsum("ij,ij->i", data["velocity"], data["velocity"])
        data["speed"] = np.sqrt(v2)
        if "mass" in cols:
            data["kinetic_energy"] = 0.5 * np.asarray(cols["mass"], dtype=float) * v2
    for c, a in cols.items():
        if c not in used:
            data[c] = a
    return pts, data


def vtp_bytes(frame: Frame) -> bytes:
    """One frame as the bytes of a ``.vtp`` file.

    A mesh frame (``dump mesh/stl``, ``mesh/vtk``) becomes its surface with the per-cell
    arrays as cell data; a particle frame one vertex per atom with point data.
    """
    if frame.mesh_cells is not None and frame.mesh_points is not None:
        _, data = frame_point_data(frame)
        for c in ("x", "y", "z"):
            data.pop(c, None)
        return _xml_polydata(frame.mesh_points, {}, polys=frame.mesh_cells, cell_data=data)
    pts, data = frame_point_data(frame)
    return _xml_polydata(pts, data)


def write_vtp(path: str | os.PathLike, frame: Frame) -> Path:
    """Write one frame as a ``.vtp`` file (atomically, :func:`vtp_bytes`); returns its path."""
    path = Path(path)
    atomic_write_bytes(path, vtp_bytes(frame))
    return path


def stl_vtp_bytes(stl: str | os.PathLike) -> bytes:
    """A (barrier) STL mesh as the bytes of a ``.vtp`` triangle surface with shared
    vertices."""
    from slitflow.stl import read_mesh

    mesh = read_mesh(stl)
    tris = [c.data for c in mesh.cells if c.type == "triangle"]
    if not tris:
        raise ValueError(f"{stl}: no triangles in the mesh")
    tri = np.concatenate(tris)
    # STL repeats vertices per facet; merge them so the surface is connected in ParaView
    uniq, inv = np.unique(np.round(mesh.points, 12), axis=0, return_inverse=True)
    return _xml_polydata(uniq, {}, polys=inv.reshape(-1)[tri])


def stl_to_vtp(stl: str | os.PathLike, out: str | os.PathLike) -> Path:
    """Convert a (barrier) STL mesh into a ``.vtp`` file (atomically, :func:`stl_vtp_bytes`)."""
    out = Path(out)
    atomic_write_bytes(out, stl_vtp_bytes(stl))
    return out


def _pvd(entries: Sequence[tuple[float, int, str]]) -> str:
    rows = "\n".join(f'    <DataSet timestep="{t!r}" group="" part="{part}" file={quoteattr(f)}/>'
                     for t, part, f in entries)
    return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
            f'byte_order="LittleEndian">\n  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n')


def write_pvd(frames: Iterable[Frame], out_dir: str | os.PathLike, *,
              timestep: float | None = None, barrier_stl: str | os.PathLike | None = None,
              name: str = "particles") -> PvdSummary:
    """Write frames as a ParaView time series in ``out_dir``.

    The time value of a frame is ``frame.time`` if set (from ``case.h5`` or ``ITEM: TIME``),
    else ``step * timestep``; if neither is known the step number itself is used. With
    ``barrier_stl`` the barrier is written as ``barrier.vtp`` and ``case.pvd`` shows both.
    """
    out = Path(out_dir)
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    stage = out / f".staging-{os.getpid()}"
    shutil.rmtree(stage, ignore_errors=True)
    (stage / name).mkdir(parents=True)
    summary = PvdSummary(pvd=out / (f"{name}.pvd" if barrier_stl is None else "case.pvd"))
    entries: list[tuple[float, int, str]] = []
    try:
        for fr in frames:
            t = fr.time if fr.time is not None and not math.isnan(fr.time) else (
                fr.timestep * timestep if timestep else float(fr.timestep))
            rel = f"{name}/{name}_{fr.timestep}.vtp"
            (stage / rel).write_bytes(vtp_bytes(fr))  # the stage is private: no atomic writes
            entries.append((t, 0, rel))
            summary.times.append(t)
            summary.points.append(fr.natoms)
        times = [e[0] for e in entries]
        if len(set(times)) != len(times):
            raise ValueError("two frames have the same time; give the timestep or dedupe steps")
        (stage / f"{name}.pvd").write_text(_pvd(entries))
        if barrier_stl is not None:
            (stage / "barrier.vtp").write_bytes(stl_vtp_bytes(barrier_stl))
            both = [e for t, p, f in entries for e in ((t, p, f), (t, 1, "barrier.vtp"))]
            (stage / "case.pvd").write_text(_pvd(both))
            summary.barrier = out / "barrier.vtp"
        # move into place: pieces first, series files last
        (out / name).mkdir(exist_ok=True)
        index = [x for x in ("barrier.vtp", f"{name}.pvd", "case.pvd") if (stage / x).exists()]
        move_staged(stage, out, [rel for _, _, rel in entries] + index)
        keep = {Path(rel).name for _, _, rel in entries}
        for old in (out / name).glob(f"{name}_*.vtp"):  # pieces of an earlier, longer series
            if old.name not in keep:
                old.unlink()
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        if created:
            shutil.rmtree(out, ignore_errors=True)
        raise
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    summary.n_steps = len(entries)
    return summary


def write_case_pvd(case_dir: str | os.PathLike, out: str | os.PathLike | None = None
                   ) -> PvdSummary:
    """The ParaView series of one case: its frames (from ``case.h5``, written if missing or
    out of date) and the barrier.

    Parameters
    ----------
    case_dir : path
        The case folder.
    out : path, optional
        The output folder (default ``<case>/paraview/``); the files are in the module
        docstring and ``docs/paraview.md``.

    Returns
    -------
    PvdSummary
        The ``.pvd`` written, the number of steps, their times [s] and points per step.

    Examples
    --------
    >>> import shutil, tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     case = shutil.copytree("tests/data/liggghts_case", Path(tmp) / "case")
    ...     s = write_case_pvd(case)
    ...     s.pvd.name, s.n_steps, s.times[1]
    ('case.pvd', 8, 0.05)
    """
    from slitflow.io.h5 import iter_h5_frames, write_case_h5

    case = Path(case_dir)
    res = write_case_h5(case)
    stl = case / CASE_FILES["barrier"]
    dest = Path(out) if out else case / CASE_FILES["paraview"]
    summary = write_pvd(iter_h5_frames(res.path), dest,
                        barrier_stl=stl if stl.exists() else None)
    _barrier_load(case, dest)
    return summary


def _barrier_load(case: Path, dest: Path) -> None:
    """``barrier_load.pvd`` beside the series when the case dumped its barrier's
    per-triangle load (``output.barrier_pressure``; :mod:`slitflow.io.vtk.load`)."""
    from slitflow.folders import Derived, read_json_object
    from slitflow.io.vtk.load import write_load_pvd

    cj = case / CASE_FILES["case_json"]
    if not cj.exists():
        return
    d = Derived.of(read_json_object(cj))
    if d.barrier_pressure and d.timestep:
        write_load_pvd(case, dest, d.barrier_pressure["mesh"], float(d.timestep))
