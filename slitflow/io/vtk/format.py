"""ParaView's ``.pvd`` series (written) and LIGGGHTS' legacy VTK and STL dumps (read) as
registered formats (:mod:`slitflow.io.formats`)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from slitflow.io.formats import Format, WriteResult, register_format
from slitflow.io.frame import Frame

__all__ = ["LegacyVtk", "Pvd", "Stl"]


class _WholeFile(Format):
    """A LIGGGHTS dump style that writes one frame per file; the dump reader reads such files
    whole among the files of a glob (:meth:`Format.read_frame`)."""

    one_frame_per_file = True

    def open(self, path: str | os.PathLike) -> Iterable[Frame]:
        from slitflow.io.dump.reader import iter_frames

        return iter_frames(path)


class LegacyVtk(_WholeFile):
    """Legacy ASCII VTK, ``# vtk DataFile`` on the first line."""

    name = "vtk"
    description = "legacy VTK (dump custom/vtk, atom/vtk, mesh/vtk, mesh/gran/VTK)"
    suffixes = (".vtk",)

    def can_open_head(self, head: bytes) -> bool:
        return head.lstrip()[:64].startswith(b"# vtk DataFile")

    def read_frame(self, path: str | os.PathLike, data: bytes) -> Frame:
        from slitflow.io.vtk.legacy import read_vtk_frame

        return read_vtk_frame(path, data)


class Stl(_WholeFile):
    """ASCII STL, ``solid`` as its first word."""

    name = "stl"
    description = "ASCII STL (dump mesh/stl)"
    suffixes = (".stl",)

    def can_open_head(self, head: bytes) -> bool:
        return head.lstrip()[:64].startswith(b"solid")

    def read_frame(self, path: str | os.PathLike, data: bytes) -> Frame:
        from slitflow.io.vtk.legacy import read_stl_frame

        return read_stl_frame(path, data)


class Pvd(Format):
    """ParaView's collection file (``.pvd``) over one ``.vtp`` piece per frame: the
    particle frames with their physical time (``docs/paraview.md``). Written, not read."""

    name = "pvd"
    description = "ParaView .pvd series of .vtp files"
    suffixes = (".pvd",)

    def can_open_head(self, head: bytes) -> bool:
        text = head.lstrip()
        return text.startswith(b"<?xml") and b'<VTKFile type="Collection"' in text

    def write(self, dumps: Sequence[Path], out_dir: Path, stem: str,
              timestep: float | None, compression: str | None = None) -> WriteResult:
        from slitflow.io.dump.reader import iter_frames
        from slitflow.io.vtk.pvd import write_pvd

        reader = iter_frames(dumps, on_error="ignore")
        res = write_pvd(reader, out_dir, timestep=timestep, name=stem)
        return WriteResult(res.pvd, res.n_steps, tuple(str(e) for e in reader.errors),
                           tuple(reader.notes))


register_format(LegacyVtk())
register_format(Stl())
register_format(Pvd())
