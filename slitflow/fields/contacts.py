"""Contact stress: each contact force spread along its branch vector (Weinhart et al. 2012).

``sigma^c(r) = sum_c f_c (x) l_c  int_0^1 psi(r - a_c - s l_c) ds`` [Pa], with ``f_c`` the force
on the grain at the branch's end ``b_c`` and ``l_c = b_c - a_c``: for a pair, the force on
grain 1 from grain 2 and ``l = r_1 - r_2`` (each pair once); for a wall (the barrier mesh, a
plane wall, a fixed bed grain), the force of the wall on the grain and ``l = r_i - c`` from the
contact point ``c`` to the centre (Weinhart, Thornton, Luding & Bokhove 2012, Granular Matter
14:289, eq. 14 and their boundary term). The line integral is taken with the midpoint rule
at points no further apart than half the width of a Gaussian or a quarter of the cutoff of
Lucy's and the Heaviside kernel, each point's kernel normalised like a grain's, so the grid
integral of ``sigma^c`` is ``sum_c f_c (x) l_c`` exactly and a branch that ends on a wall
keeps its stress in the flow. The symmetric part is kept (six components,
:data:`~slitflow.fields.sums.TENSOR` order): the antisymmetric part belongs to the grains'
spin balance, not to the stress a continuum model uses.

The contacts come from the files of ``output.contacts`` (``docs/case-folder.md``), read with
slitflow's dump reader.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slitflow.fields.boundary import Domain
from slitflow.fields.errors import FieldsError
from slitflow.fields.grid import Grid
from slitflow.fields.kernels import Kernel
from slitflow.fields.spread import spread
from slitflow.io import DumpFormatError, read_frames

__all__ = ["Contacts", "contact_stress", "read_contacts"]

KINDS = ("pair", "barrier", "plane", "bed")


@dataclass
class Contacts:
    """Branch segments ``start -> end`` with the force on the grain at ``end``; ``kind`` indexes
    :data:`KINDS`."""

    start: np.ndarray
    end: np.ndarray
    force: np.ndarray
    kind: np.ndarray

    def __len__(self) -> int:
        return len(self.force)

    def total_force(self, kind: str) -> np.ndarray:
        """Sum of the forces on the grains of one kind of contact [N]."""
        return self.force[self.kind == KINDS.index(kind)].sum(axis=0)


def _one_frame(path: Path):
    try:
        frames = read_frames(path)
    except (DumpFormatError, FileNotFoundError) as exc:
        raise FieldsError(f"{path}: contact output unreadable ({exc})") from None
    if len(frames) != 1:
        raise FieldsError(f"{path}: {len(frames)} frames, expected 1")
    return frames[0]


def _table(path: Path, names: list[str]) -> np.ndarray:
    """``(n, len(names))`` rows of a ``dump local`` file, columns by position."""
    fr = _one_frame(path)
    if len(fr.names) != len(names):
        raise FieldsError(f"{path}: {len(fr.names)} columns, expected {len(names)} "
                          f"({' '.join(names)})")
    return fr.stack(*fr.names) if fr.natoms else np.zeros((0, len(names)))


def _pairs(table: np.ndarray, cols: list[str], index: dict) -> tuple:
    c = {n: table[:, k] for k, n in enumerate(cols)}
    r1 = np.column_stack([c["x1"], c["y1"], c["z1"]])
    r2 = np.column_stack([c["x2"], c["y2"], c["z2"]])
    f = np.column_stack([c["fx"], c["fy"], c["fz"]])
    ids = index["ids"]
    in1 = np.isin(c["id1"].astype(np.int64), ids)
    in2 = np.isin(c["id2"].astype(np.int64), ids)
    both = in1 & in2
    # a partner outside the frame (a fixed bed grain) is a wall: branch to the contact point
    swap = in2 & ~in1
    end = np.where(swap[:, None], r2, r1)
    other = np.where(swap[:, None], r1, r2)
    force = np.where(swap[:, None], -f, f)
    own_id = np.where(swap, c["id2"], c["id1"]).astype(np.int64)
    radius = index["radius"][np.searchsorted(ids, own_id).clip(0, len(ids) - 1)]
    n = other - end
    dist = np.linalg.norm(n, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        point = end + n * (radius / np.where(dist > 0, dist, 1.0))[:, None]
    start = np.where(both[:, None], other, point)
    keep = in1 | in2
    kind = np.where(both, KINDS.index("pair"), KINDS.index("bed"))
    return start[keep], end[keep], force[keep], kind[keep]


def _planes(path: Path, planes: dict, frame_ids: np.ndarray, pos: np.ndarray) -> tuple:
    fr = _one_frame(path)
    ids = np.asarray(fr["id"], dtype=np.int64)
    at = np.searchsorted(frame_ids, ids).clip(0, max(len(frame_ids) - 1, 0))
    ok = (frame_ids[at] == ids) if len(frame_ids) else np.zeros(len(ids), bool)
    starts, ends, forces = [], [], []
    for wall, (axis, value) in planes.items():
        names = [f"f_force_{wall}[{k}]" for k in (1, 2, 3)]
        if not all(n in fr for n in names):
            raise FieldsError(f"{path}: no column {names[0]} (the wall {wall})")
        f = fr.stack(*names)
        hit = ok & np.any(f != 0.0, axis=1)
        centre = pos[at[hit]]
        point = centre.copy()
        point[:, "xyz".index(axis)] = float(value)
        starts.append(point)
        ends.append(centre)
        forces.append(f[hit])
    if not forces:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))
    return np.concatenate(starts), np.concatenate(ends), np.concatenate(forces)


def read_contacts(case_dir: Path, step: int, record: dict, ids: np.ndarray, pos: np.ndarray,
                  radius: np.ndarray) -> Contacts:
    """The contacts of the frame at ``step`` of a case folder.

    ``record`` is ``case.json: derived.contacts``; ``ids`` (sorted), ``pos`` and ``radius`` are
    the grains of the particle frame at that step, which place the plane walls' contact points
    and tell a fixed bed grain (not in the frame) from a flowing one.
    """
    order = np.argsort(ids)
    ids, pos, radius = ids[order], pos[order], radius[order]
    name = lambda key: case_dir / record[key].replace("*", str(step))  # noqa: E731
    pair = _table(name("pairs"), record["pair_columns"])
    s1, e1, f1, k1 = _pairs(pair, record["pair_columns"], {"ids": ids, "radius": radius})
    wall = (_table(name("walls"), record["wall_columns"]) if record.get("walls")
            else np.empty((0, len(record["wall_columns"]))))  # a case without a barrier
    wc = {n: wall[:, k] for k, n in enumerate(record["wall_columns"])}
    s2 = np.column_stack([wc["cx"], wc["cy"], wc["cz"]])
    e2 = np.column_stack([wc["x"], wc["y"], wc["z"]])
    f2 = np.column_stack([wc["fx"], wc["fy"], wc["fz"]])
    s3, e3, f3 = _planes(name("wall_forces"), record["planes"], ids, pos)
    kinds = [k1, np.full(len(f2), KINDS.index("barrier")), np.full(len(f3), KINDS.index("plane"))]
    return Contacts(np.concatenate([s1, s2, s3]), np.concatenate([e1, e2, e3]),
                    np.concatenate([f1, f2, f3]), np.concatenate(kinds).astype(np.int64))


def _samples(c: Contacts, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Midpoint-rule points along each branch and the share of ``f (x) l`` each carries."""
    branch = c.end - c.start
    f = c.force
    value = np.column_stack([f[:, 0] * branch[:, 0], f[:, 1] * branch[:, 1],
                             f[:, 2] * branch[:, 2],
                             0.5 * (f[:, 0] * branch[:, 1] + f[:, 1] * branch[:, 0]),
                             0.5 * (f[:, 0] * branch[:, 2] + f[:, 2] * branch[:, 0]),
                             0.5 * (f[:, 1] * branch[:, 2] + f[:, 2] * branch[:, 1])])
    length = np.linalg.norm(branch, axis=1)
    nq = np.maximum(1, np.ceil(length / spacing)).astype(np.int64)
    owner = np.repeat(np.arange(len(c)), nq)
    first = np.repeat(np.cumsum(nq) - nq, nq)
    s = (np.arange(len(owner)) - first + 0.5) / nq[owner]
    points = c.start[owner] + s[:, None] * branch[owner]
    return points, value[owner] / nq[owner][:, None]


def contact_stress(c: Contacts, grid: Grid, kernel: Kernel, w: float, domain: Domain,
                   *, batch: int = 250_000) -> np.ndarray:
    """``(6, nx, ny, nz)`` contact stress [Pa] of the contacts ``c``, ``batch`` contacts at a
    time (their sample points, several per contact, are the bulk of the memory)."""
    out = np.zeros((6, *grid.shape))
    spacing = contact_sample_spacing(kernel, w)
    for start in range(0, len(c), batch):
        part = slice(start, start + batch)
        sub = Contacts(c.start[part], c.end[part], c.force[part], c.kind[part])
        points, values = _samples(sub, spacing)
        out += spread(points, values, grid, kernel, w, domain)
    return out


def contact_sample_spacing(kernel: Kernel, w: float) -> float:
    """Largest distance between two points of the line integral [m]: half the width of a
    Gaussian (its standard deviation), a quarter of the cutoff of the compact kernels."""
    return 0.5 * w if kernel.name == "gauss" else 0.25 * kernel.cutoff(w)
