"""Run selected benchmarks on LIGGGHTS and the kernel, and collect their rows.

LIGGGHTS runs are subprocesses, so they go to a small thread pool while the kernel runs in
the main thread; on 2 cores the two codes then overlap.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.verify.liggghts_runner import run_liggghts
from slitflow.verify.scenario import run_kernel
from slitflow.verify.suite import BENCHMARKS, Benchmark, Result


def _slug(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in text)


def run_benchmark(bench: Benchmark, full: bool, workdir: Path, workers: int = 2) -> Result:
    scns = bench.build(full)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_liggghts, s, Path(workdir) / bench.name / _slug(s.name))
                   for s in scns]
        kers = [run_kernel(s) for s in scns]
        ligs = [f.result() for f in futures]
    return bench.evaluate(scns, ligs, kers)


def select(only: list[str] | None) -> list[Benchmark]:
    if not only:
        return list(BENCHMARKS.values())
    unknown = [n for n in only if n not in BENCHMARKS]
    if unknown:
        raise SlitflowError(f"verify --only: unknown benchmark(s) {', '.join(unknown)}; "
                            f"known: {', '.join(sorted(BENCHMARKS))}")
    return [BENCHMARKS[n] for n in only]


def run_all(only: list[str] | None, full: bool, workdir: Path, log=print):
    rows, plots, timings = [], {}, {}
    for bench in select(only):
        t0 = time.perf_counter()
        res = run_benchmark(bench, full, workdir)
        timings[bench.name] = time.perf_counter() - t0
        log(f"{bench.name}: {len(res.rows)} checks, "
            f"{sum(not r.passed for r in res.rows)} failed ({timings[bench.name]:.1f} s)")
        rows += res.rows
        for k, v in res.plots.items():
            plots.setdefault(k, []).extend(v)
    return rows, plots, timings
