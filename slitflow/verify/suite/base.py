"""What a benchmark is, and the registry the ``slitflow verify`` command runs them from.

A benchmark builds :class:`~slitflow.verify.scenario.Scenario` objects (``full=False`` selects
the small subset run by the test suite) and turns the LIGGGHTS and kernel trajectories of each
into :class:`~slitflow.verify.compare.Row` objects. Each benchmark module registers its own
with :func:`register` in :data:`BENCHMARKS` (a :class:`~slitflow.registry.Registry`, as formats
and run backends are), so adding one is adding a module and its name to :data:`MODULES`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from slitflow.registry import Registry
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


#: The benchmark modules, in the order their benchmarks run and are reported.
MODULES = ("elastic", "restitution", "oblique", "paper_linear", "sliding", "rolling", "spin",
           "column")

#: Name -> benchmark, in registration order (the order ``slitflow verify`` runs them in); the
#: modules of :data:`MODULES` are imported the first time a benchmark is asked for.
BENCHMARKS: Registry[Benchmark] = Registry(
    "benchmark", modules=tuple(f"slitflow.verify.suite.{m}" for m in MODULES))


def register(bench: Benchmark) -> Benchmark:
    """Add ``bench`` to :data:`BENCHMARKS`; a name may be registered once only
    (:class:`~slitflow.registry.DuplicateNameError`, a ``ValueError``)."""
    return BENCHMARKS.register(bench.name, bench)
