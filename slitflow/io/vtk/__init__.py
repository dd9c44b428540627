"""VTK files: ParaView's ``.pvd`` series of ``.vtp`` pieces (written, ``docs/paraview.md``) and
LIGGGHTS' legacy VTK and STL dumps (read).

``pvd`` (:func:`write_pvd`, :func:`write_case_pvd`, :func:`write_vtp`, :func:`stl_to_vtp`),
``legacy`` (one frame from a legacy VTK or ASCII STL file), ``format`` (the registered formats
``pvd``, ``vtk`` and ``stl``).
"""

from slitflow.io.vtk.pvd import PvdSummary, stl_to_vtp, write_case_pvd, write_pvd, write_vtp

__all__ = ["PvdSummary", "stl_to_vtp", "write_case_pvd", "write_pvd", "write_vtp"]
