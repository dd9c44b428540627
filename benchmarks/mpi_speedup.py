"""Steps per second of one case at ``--np 1`` and ``--np 2``, for each processor-grid policy.

Run on idle cores (holding the simulation lock on a shared machine)::

    flock /tmp/slitflow-sim.lock .venv/bin/python benchmarks/mpi_speedup.py \\
        [--grains 100000] [--steps 2000] [--np 1 2] [--policy width auto] [--json out.json]

    .venv/bin/python benchmarks/mpi_speedup.py --tiny     # seconds: checks the script runs

Prepares the paper's geometry (Table 1: 20 m x 2.1 m channel, the 4.6 m x 1.9 m x 1.0 m block)
at 40 deg, closed barrier, with ``--grains`` lattice grains (the diameter shrunk so that the
block holds them: D = 0.97 (V_block / N)^(1/3)), once per ``run.processor_grid`` policy
(``width``: ``processors 1 K 1``; ``auto``: :mod:`slitflow.mpi_grid`), cuts each deck to
``--steps`` steps from the release, and runs it with LIGGGHTS on each rank count. The rate is
LIGGGHTS' own: the steps over the summed ``Loop time`` lines of its log (set-up and file
reading excluded). ``--grid PX PY PZ`` adds a run of the ``auto`` deck on a grid of one's own
choosing (the even cut along the channel, ``2 1 1``, say). It prints one line per run (policy,
ranks, grid, steps/s, speed-up over the same policy's 1-rank run) and writes them as JSON with
``--json``.

The first steps after the release have every grain in the block, which is the worst moment for
any even grid along x; a later moment needs a restart file of a run that far (not measured
here). ``--tiny`` is the smoke preset's channel with 150 grains and 200 steps.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from slitflow import liggghts, mpi_grid
from slitflow.folders import CaseFolder
from slitflow.prepare.check import shortened_deck

_LOOP = re.compile(r"^Loop time of ([-+0-9.eE]+) on (\d+) procs for (\d+) steps", re.M)

PAPER = """preset = "paper"
[study]
name = "{name}"
[particles]
count = {grains}
diameter = {diameter!r}
[sweep]
slopes = [40.0]
slit_over_r = [4.0]
[run]
processor_grid = "{policy}"
halt_time = 0.0
"""
TINY = """preset = "smoke"
[study]
name = "{name}"
[sweep]
slit_over_r = [4.0]
[run]
processor_grid = "{policy}"
halt_time = 0.0
"""
#: Table 1's released block [m]: length, width, height.
BLOCK = (4.60, 1.90, 1.00)


def lattice_diameter(grains: int) -> float:
    """A diameter whose cubic lattice in the Table-1 block holds ``grains`` spheres [m]."""
    volume = BLOCK[0] * BLOCK[1] * BLOCK[2]
    return round(0.97 * (volume / grains) ** (1.0 / 3.0), 5)


def prepare(base: Path, policy: str, grains: int, tiny: bool) -> Path:
    """The closed 40-deg case of a study prepared with ``policy``; its folder."""
    name = f"bench_{policy}"
    text = (TINY.format(name=name, policy=policy) if tiny else
            PAPER.format(name=name, policy=policy, grains=grains,
                         diameter=lattice_diameter(grains)))
    (base / f"{name}.toml").write_text(text)
    res = subprocess.run([sys.executable, "-m", "slitflow.cli", "prepare",
                          str(base / f"{name}.toml"), "--out", str(base / name)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"prepare failed: {res.stderr.strip()}")
    return base / name / "theta40_closed"


def loop_rate(log_text: str) -> tuple[float, int]:
    """(steps/s, steps) over every ``Loop time`` line LIGGGHTS wrote."""
    loops = [(float(t), int(n)) for t, _, n in _LOOP.findall(log_text)]
    seconds = sum(t for t, _ in loops)
    steps = sum(n for _, n in loops)
    if not loops or seconds <= 0:
        raise RuntimeError("no Loop time line in the LIGGGHTS log")
    return steps / seconds, steps


def measure(case: Path, ranks: int, steps: int, forced: list[int] | None = None) -> dict:
    """One run of ``steps`` steps of ``case`` on ``ranks`` ranks, in a copy of its deck, on
    the grid its policy chooses or on ``forced`` (an ``auto`` deck only: it reads the grid
    from ``-var px/py/pz``)."""
    deck = case / "in.bench"
    deck.write_text(shortened_deck((case / "in.slitflow").read_text(), steps))
    variables, grid = mpi_grid.run_variables(CaseFolder(case).derived().processor_grid, ranks)
    if forced is not None:
        variables, grid = dict(zip(("px", "py", "pz"), map(str, forced), strict=True)), forced
    liggghts.run(deck.name, case, log="log.bench", variables=variables, ranks=ranks,
                 output="out.bench")
    rate, done = loop_rate((case / "log.bench").read_text())
    return {"ranks": ranks, "grid": grid, "steps": done, "steps_per_s": round(rate, 2)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grains", type=int, default=100_000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--np", type=int, nargs="+", default=[1, 2], dest="ranks")
    ap.add_argument("--policy", nargs="+", default=["width", "auto"],
                    choices=["width", "auto"])
    ap.add_argument("--grid", nargs=3, type=int, action="append", default=[],
                    metavar=("PX", "PY", "PZ"), help="also run the auto deck on this grid "
                    "(e.g. --grid 2 1 1: the even cut along the channel)")
    ap.add_argument("--tiny", action="store_true", help="smoke channel, 150 grains, 200 steps")
    ap.add_argument("--json", type=Path, help="write the rows here")
    args = ap.parse_args(argv)
    steps = 200 if args.tiny else args.steps
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
          f"(a speed-up is only meaningful on idle cores)")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "forced").mkdir()
        for policy in args.policy:
            case = prepare(Path(tmp), policy, args.grains, args.tiny)
            base = None
            for k in args.ranks:
                row = dict(measure(case, k, steps), policy=policy)
                base = base or (row["steps_per_s"] if k == 1 else None)
                row["speedup"] = round(row["steps_per_s"] / base, 3) if base else None
                rows.append(row)
                grid = " ".join(map(str, row["grid"]))
                print(f"{policy:6s} np={k:<3d} grid {grid:8s} {row['steps_per_s']:10.1f} steps/s"
                      + (f"  x{row['speedup']:.2f}" if row["speedup"] else ""))
        if args.grid:
            case = prepare(Path(tmp) / "forced", "auto", args.grains, args.tiny)
            for g in args.grid:
                k = g[0] * g[1] * g[2]
                row = dict(measure(case, k, steps, forced=g), policy="forced", speedup=None)
                rows.append(row)
                print(f"forced np={k:<3d} grid {' '.join(map(str, g)):8s} "
                      f"{row['steps_per_s']:10.1f} steps/s")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
