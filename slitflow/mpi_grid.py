"""The MPI processor grid of a case: which ``processors Px Py Pz`` a run on K ranks gets.

LIGGGHTS 3.8 (PUBLIC) cuts the box into a regular grid of equal sub-domains and never moves the
cuts: it has neither the ``balance`` command nor ``fix balance`` of later LAMMPS (neither is in
the style list ``liggghts -h`` prints, nor in ``libliggghts.so.3``), and its ``processors``
manual says so (*"LIGGGHTS does not load-balance by changing the grid of 3d processors
on-the-fly"*). The grid is therefore the only lever, and it is chosen once, before the grains
move, for the whole run.

The choice follows the grains, not the box. A case's grains occupy two regions in turn
(:class:`GridModel`): the released block, and the run-out from the block's rear face to the end
of the domain (or to the sink, ``run.delete_distance`` past the gauge), both a layer no deeper
than the block on the bed. Each region is taken as uniformly filled. For a grid ``(Px, Py, 1)``
and a region ``R`` the work of rank ``r`` is the fraction of ``R``'s grains it owns plus the
fraction it holds as ghosts (within the neighbour cutoff ``c`` outside its faces):

    w_r(R) = |R ∩ S_r(c)| / |R|,   S_r(c) = sub-domain r grown by c on its cut faces,

and a step takes as long as the busiest rank (the ranks wait for each other at every
exchange), so the grid's cost is

    cost = mean over the regions R of  max_r w_r(R)   (1 on one rank),

the estimated step time relative to one rank (the ghost term counts ghost grains as owned
ones: with ``newton off`` each pair across a cut is computed on both of its ranks). The grid of
least cost wins; a tie goes to fewer cuts across the width. ``Pz`` is always 1: the grains are
a layer on the bed, and a cut in z leaves the upper ranks empty. A sub-domain thinner than the
cutoff along a cut axis is not allowed (its ghosts would come from beyond its neighbours).

For the paper's geometry (grains in x < 9.5 m of a 20 m box) a cut across the length at K = 2
puts every grain on one rank, so the width is cut there; a long flow that fills its channel is
cut along x.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from slitflow.errors import SlitflowError
from slitflow.folders import CaseFolder

if TYPE_CHECKING:
    from slitflow.study.typed import Case

#: The rank counts ``case.json: derived.processor_grid.by_ranks`` lists for the record.
RECORDED_RANKS = (2, 4, 8, 16)


class GridError(SlitflowError):
    """No processor grid fits: every grid of that many ranks has a sub-domain thinner than
    the neighbour cutoff."""


Box = tuple[float, float, float, float, float, float]  # x0, x1, y0, y1, z0, z1 [m]


@dataclass(frozen=True)
class GridModel:
    """What the choice reads: the box, the neighbour cutoff and the regions the grains fill.

    Parameters
    ----------
    box : tuple of float
        The simulation box ``(x0, x1, y0, y1, z0, z1)`` [m].
    cutoff : float
        Ghost cutoff [m]: the largest grain diameter plus the neighbour skin.
    regions : mapping of str to tuple of float
        Boxes the grains fill in turn (``release``, ``runout``) [m].
    """

    box: Box
    cutoff: float
    regions: Mapping[str, Box]

    def to_dict(self) -> dict:
        """The JSON form of ``case.json: derived.processor_grid`` (without the choices)."""
        return {"box": list(self.box), "cutoff": self.cutoff,
                "regions": {k: list(v) for k, v in self.regions.items()}}

    @classmethod
    def from_dict(cls, d: Mapping) -> GridModel:
        """The model back from :meth:`to_dict` (``case.json``)."""
        return cls(tuple(float(v) for v in d["box"]), float(d["cutoff"]),
                   {k: tuple(float(x) for x in v) for k, v in d["regions"].items()})


@dataclass(frozen=True)
class Grid:
    """A processor grid and its estimated cost (step time relative to one rank)."""

    px: int
    py: int
    pz: int
    cost: float

    @property
    def dims(self) -> tuple[int, int, int]:
        """``(Px, Py, Pz)``, as the deck's ``processors`` command takes them."""
        return (self.px, self.py, self.pz)


def model_for(length: float, width: float, height: float, block: Box, x_end: float,
              cutoff: float) -> GridModel:
    """The model of a channel ``length`` x ``width`` x ``height`` whose released ``block``
    runs out to ``x_end`` (the end of the box, or the sink)."""
    x0, _, _, _, z0, z1 = block
    runout = (x0, min(x_end, length), 0.0, width, z0, z1)
    return GridModel((0.0, length, 0.0, width, 0.0, height), cutoff,
                     {"release": tuple(block), "runout": runout})


def case_model(c: Case, gauge_x: float, skin: float, d_max: float,
               bed_lift: float = 0.0, inlet: dict | None = None) -> GridModel:
    """The model of one case: its box and released block (for an inflow release, the
    inlet's insertion volume: ``inlet`` is ``case.json: derived.inflow``), run out to the sink
    (``run.delete_distance`` past the gauge at ``gauge_x``) or the end of the box; the cutoff
    is the largest diameter ``d_max`` plus the neighbour ``skin`` [m], as LIGGGHTS' ghost
    cutoff for granular pairs."""
    g = c.geometry
    if inlet is not None:
        x1 = float(inlet["x"])
        block = (x1 - float(inlet["extrude_length"]), x1, 0.0, g.width, bed_lift,
                 bed_lift + float(inlet["depth"]))
    else:
        back = g.block_front - g.block_length
        y0 = 0.5 * (g.width - g.block_width)
        block = (back, g.block_front, y0, y0 + g.block_width, bed_lift,
                 bed_lift + g.block_height)
    x_end = gauge_x + c.run.delete_distance if c.run.delete_distance > 0 else g.length
    return model_for(g.length, g.width, g.height, block, x_end, d_max + skin)


def _overlap(a0: float, a1: float, b0: float, b1: float) -> float:
    return max(0.0, min(a1, b1) - max(a0, b0))


def _axis_shares(lo: float, hi: float, n: int, r0: float, r1: float,
                 cutoff: float) -> list[float]:
    """For ``n`` equal slabs of ``[lo, hi]``: the fraction of ``[r0, r1]`` each holds, owned
    and ghost (the slab grown by ``cutoff`` at every inner cut)."""
    step = (hi - lo) / n
    shares = []
    for k in range(n):
        a = lo + k * step - (cutoff if k > 0 else 0.0)
        b = lo + (k + 1) * step + (cutoff if k < n - 1 else 0.0)
        shares.append(_overlap(a, b, r0, r1) / (r1 - r0) if r1 > r0 else 0.0)
    return shares


def grid_cost(model: GridModel, px: int, py: int) -> float:
    """The cost of the grid ``(px, py, 1)``: the mean over the regions of the busiest rank's
    share, owned plus ghost (module docstring)."""
    x0, x1, y0, y1, _, _ = model.box
    costs = []
    for r in model.regions.values():
        sx = _axis_shares(x0, x1, px, r[0], r[1], model.cutoff)
        sy = _axis_shares(y0, y1, py, r[2], r[3], model.cutoff)
        costs.append(max(sx) * max(sy))
    return sum(costs) / len(costs)


def _factor_pairs(ranks: int) -> list[tuple[int, int]]:
    return [(p, ranks // p) for p in range(1, ranks + 1) if ranks % p == 0]


def choose(model: GridModel, ranks: int) -> Grid:
    """The grid of least cost for ``ranks`` MPI ranks.

    Parameters
    ----------
    model : GridModel
        The box, cutoff and regions of the case.
    ranks : int
        MPI ranks of the run (``--np``).

    Returns
    -------
    Grid
        ``(Px, Py, 1)`` with ``Px * Py == ranks``; a tie goes to the grid with fewer cuts
        across the width.

    Raises
    ------
    GridError
        Every grid has a sub-domain thinner than the cutoff.
    """
    if ranks < 1:
        raise GridError(f"--np must be at least 1, not {ranks}")
    x0, x1, y0, y1, _, _ = model.box
    fits = [(px, py) for px, py in _factor_pairs(ranks)
            if (px == 1 or (x1 - x0) / px >= model.cutoff)
            and (py == 1 or (y1 - y0) / py >= model.cutoff)]
    if not fits:
        raise GridError(f"--np {ranks}: every processor grid has a sub-domain thinner than the "
                        f"neighbour cutoff {model.cutoff:.4g} m; use fewer ranks")
    scored = [Grid(px, py, 1, grid_cost(model, px, py)) for px, py in fits]
    return min(scored, key=lambda g: (round(g.cost, 9), g.py))


def record(model: GridModel) -> dict:
    """``case.json: derived.processor_grid``: the policy, the model and the grid chosen for
    each of :data:`RECORDED_RANKS` that has one."""
    by_ranks = {}
    for k in RECORDED_RANKS:
        try:
            g = choose(model, k)
        except GridError:
            continue
        by_ranks[str(k)] = {"grid": list(g.dims), "cost": round(g.cost, 4)}
    return {"policy": "auto", **model.to_dict(), "by_ranks": by_ranks}


def run_variables(recorded: Mapping | None, ranks: int) -> tuple[dict[str, str], list[int]]:
    """The LIGGGHTS ``-var`` values and the grid ``[Px, Py, Pz]`` of a run on ``ranks``.

    Without a recorded grid (``run.processor_grid = "width"``, every deck before it) the deck
    reads ``processors 1 ${py} 1``, so the width is cut into ``ranks`` slabs; with one
    (``auto``) the deck reads ``processors ${px} ${py} ${pz}`` and :func:`choose` picks.
    """
    if not recorded:
        return ({"py": str(ranks)} if ranks > 1 else {}), [1, ranks, 1]
    g = choose(GridModel.from_dict(recorded), ranks)
    return {"px": str(g.px), "py": str(g.py), "pz": str(g.pz)}, list(g.dims)


def case_grid(case_dir, ranks: int) -> list[int]:
    """The processor grid ``[Px, Py, Pz]`` a run of the case folder ``case_dir`` on ``ranks``
    MPI ranks gets.

    Parameters
    ----------
    case_dir : path
        The case folder.
    ranks : int
        MPI ranks (``--np``).

    Returns
    -------
    list of int
        ``[1, ranks, 1]`` for the deck that cuts the width, else :func:`choose` of the model
        in ``case.json: derived.processor_grid``.

    Raises
    ------
    GridError
        No grid of ``ranks`` fits the case (the backends check before anything runs).
    """
    return run_variables(CaseFolder(case_dir).derived().processor_grid, ranks)[1]
