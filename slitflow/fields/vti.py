"""The fields as ParaView files: one VTK ImageData (``.vti``) per frame, fields on the cells,
and a ``.pvd`` collection with each frame's time in seconds.

An averaged axis is one cell spanning its averaging range, so an ``xz`` grid shows as a slab
of the channel's width. Cell arrays: every scalar field by its NetCDF name, ``velocity``
(3 components) and ``kinetic_stress``, ``contact_stress``, ``stress`` (6 components in VTK's
symmetric-tensor order xx yy zz xy yz xz, which ParaView shows as a tensor). Written by hand as
XML with raw appended binary, like :mod:`slitflow.io.vtk` writes its ``.vtp``: no VTK import,
and the series is staged and moved into place, the ``.pvd`` last
(:func:`slitflow.atomic.move_staged`).
"""

from __future__ import annotations

import os
import shutil
import struct
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from slitflow.atomic import move_staged
from slitflow.fields.compute import FieldSet

__all__ = ["write_pvd", "vti_bytes"]

_VTK_ORDER = ("xx", "yy", "zz", "xy", "yz", "xz")
_TENSORS = ("kinetic_stress", "contact_stress", "stress")


def _cell_arrays(fs: FieldSet, k: int) -> dict[str, np.ndarray]:
    """Frame ``k``'s arrays, flattened in VTK's cell order (x fastest)."""
    flat = lambda a: np.ascontiguousarray(np.transpose(a, (2, 1, 0))).reshape(-1)  # noqa: E731
    out: dict[str, np.ndarray] = {}
    done = set()
    for t in _TENSORS:
        names = [f"{t}_{c}" for c in _VTK_ORDER]
        if all(n in fs.variables for n in names):
            out[t] = np.column_stack([flat(fs.variables[n][k]) for n in names])
            done.update(names)
    vel = [f"velocity_{c}" for c in "xyz"]
    out["velocity"] = np.column_stack([flat(fs.variables[n][k]) for n in vel])
    done.update(vel)
    for name, arr in fs.variables.items():
        if name not in done:
            out[name] = flat(arr[k])
    return out


def vti_bytes(fs: FieldSet, k: int) -> bytes:
    """One frame as VTK XML ImageData with raw appended data."""
    g = fs.plan.grid
    n = g.n
    extent = f"0 {n[0]} 0 {n[1]} 0 {n[2]}"
    spacing = " ".join(repr(float(c)) for c in g.cell)
    origin = " ".join(repr(float(v)) for v in g.lo)
    blobs: list[bytes] = []
    tags: list[str] = []
    offset = 0
    for name, a in _cell_arrays(fs, k).items():
        a = np.ascontiguousarray(a, dtype="<f8")
        raw = a.tobytes()
        comps = a.shape[1] if a.ndim == 2 else 1
        tags.append(f'        <DataArray type="Float64" Name={quoteattr(name)} '
                    f'NumberOfComponents="{comps}" format="appended" offset="{offset}"/>')
        blobs.append(struct.pack("<Q", len(raw)) + raw)
        offset += 8 + len(raw)
    head = ('<?xml version="1.0"?>\n'
            '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n'
            f'  <ImageData WholeExtent="{extent}" Origin="{origin}" Spacing="{spacing}">\n'
            f'    <Piece Extent="{extent}">\n      <CellData Scalars="density">\n'
            + "\n".join(tags) + "\n      </CellData>\n    </Piece>\n  </ImageData>\n"
            '  <AppendedData encoding="raw">\n   _')
    tail = "\n  </AppendedData>\n</VTKFile>\n"
    return head.encode() + b"".join(blobs) + tail.encode()


def _pvd(entries: list[tuple[float, str]]) -> str:
    rows = "\n".join(f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>'
                     for t, f in entries)
    return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
            f'byte_order="LittleEndian">\n  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n')


def write_pvd(fs: FieldSet, pvd: str | Path) -> Path:
    """Write ``pvd`` and its pieces ``<stem>/<stem>_<step>.vti`` beside it; returns ``pvd``."""
    pvd = Path(pvd)
    out, stem = pvd.parent, pvd.stem
    out.mkdir(parents=True, exist_ok=True)
    stage = out / f".staging-{stem}-{os.getpid()}"
    shutil.rmtree(stage, ignore_errors=True)
    (stage / stem).mkdir(parents=True)
    try:
        entries = []
        for k, (t, step) in enumerate(zip(fs.times, fs.steps, strict=True)):
            rel = f"{stem}/{stem}_{int(step)}.vti"
            (stage / rel).write_bytes(vti_bytes(fs, k))
            entries.append((float(t), rel))
        (stage / pvd.name).write_text(_pvd(entries))
        move_staged(stage, out, [rel for _, rel in entries] + [pvd.name])
        keep = {Path(rel).name for _, rel in entries}
        for old in (out / stem).glob(f"{stem}_*.vti"):
            if old.name not in keep:
                old.unlink()
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return pvd
