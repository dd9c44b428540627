"""What a benchmark is, and the registry the ``slitflow verify`` command runs them from.

A benchmark builds :class:`~slitflow.verify.scenario.Scenario` objects (``full=False`` selects
the small subset run by the test suite) and turns the LIGGGHTS and kernel trajectories of each
into :class:`~slitflow.verify.compare.Row` objects. Each benchmark module registers its own
with :func:`register`, so adding one is adding a module (and its name to the package's list).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from slitflow.verify.compare import Row
from slitflow.verify.scenario import Scenario


@dataclass
class Result:
    """The checks of one benchmark, and the data its figures are drawn from."""

    rows: list[Row]
    plots: dict


@dataclass(frozen=True)
class Benchmark:
    name: str
    title: str
    build: Callable[[bool], list[Scenario]]
    evaluate: Callable[[list[Scenario], list[dict], list[dict]], Result]


#: Name -> benchmark, in registration order (the order ``slitflow verify`` runs them in).
BENCHMARKS: dict[str, Benchmark] = {}


def register(bench: Benchmark) -> Benchmark:
    """Add ``bench`` to :data:`BENCHMARKS`; a name may be registered once only."""
    if bench.name in BENCHMARKS:
        raise ValueError(f"benchmark {bench.name!r} is registered twice")
    BENCHMARKS[bench.name] = bench
    return bench
