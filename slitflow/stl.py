"""Reading a triangle mesh (ASCII or binary STL) through meshio, quietly.

Why a reader of our own around :func:`meshio.read`: meshio tells ASCII from binary STL by
reading bytes 80-84 as a binary file's triangle count ``n`` (a NumPy ``uint32``) and comparing
``84 + 50 n`` with the file size. For an ASCII file those bytes are text, ``50 n`` wraps round
in 32 bits, and NumPy warns ``RuntimeWarning: overflow encountered in scalar multiply`` on every
read. The wrap-round is harmless there (the sizes then differ and meshio reads the file as
ASCII), so that one NumPy floating-point/integer error report is switched off for the call,
and nothing else is.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["read_mesh", "read_triangles"]


def read_mesh(path: str | os.PathLike):
    """The :class:`meshio.Mesh` of ``path`` (every exception of meshio passes through)."""
    import meshio

    with np.errstate(over="ignore"):
        return meshio.read(os.fspath(path))


def read_triangles(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n x 3) [m] and triangles (m x 3) of the mesh at ``path``; ValueError when it
    holds no triangle."""
    mesh = read_mesh(path)
    tris = [c.data for c in mesh.cells if c.type == "triangle"]
    if not tris or not sum(len(t) for t in tris):
        raise ValueError(f"{os.fspath(path)}: no triangles in the mesh")
    return (np.asarray(mesh.points, float)[:, :3],
            np.concatenate(tris).astype(np.int64))
