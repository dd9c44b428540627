"""Timestep convergence of a full-scale Table-1 case against its seed-to-seed spread.

Not a test: full-scale cases take minutes each. The same case (default: 40 deg, S/r 3, the
paper preset's settings, a fixed end time) is prepared at several ``run.timestep_factor``
values (dt = t_c / factor) and with several packing seeds at some of them, run two at a time
(one LIGGGHTS process per core), reported, and its metrics tabulated side by side: a
difference between timesteps counts only where it exceeds the spread between seeds.

    .venv/bin/python benchmarks/timestep_convergence.py [--out runs/bench/timestep]
        [--factors 10 20 35 50 100] [--seed-factors 20 50] [--seeds 12345 12346 12347]
        [--slope 40] [--sr 3] [--end-time 10] [--jobs 2]

Writes ``<out>/convergence.csv`` and ``<out>/convergence.md``; rerunning skips finished cases.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pandas as pd

SLITFLOW = [sys.executable, "-m", "slitflow.cli"]
METRICS = ["t0", "F_max_N", "F_max_N_ma", "F_max_N_avg", "F_st_N", "pct_not_retained",
           "arch_height_over_Hbar", "mass_balance_error", "t_end", "reason"]


def study_text(name: str, factor: float, seed: int, slope: float, sr: float,
               end_time: float, correction: bool) -> str:
    return f"""preset = "paper"
[study]
name = "{name}"
description = "timestep convergence: dt = t_c/{factor:g}, seed {seed}"
[particles]
seed = {seed}
[sweep]
slopes = [{slope}]
slit_over_r = [{sr}]
closed_reference = false
[run]
end_time = {end_time}
timestep_factor = {factor}
restitution_correction = {str(correction).lower()}
"""


def variants(args) -> list[tuple[float, int]]:
    out = [(f, args.seeds[0]) for f in args.factors]
    out += [(f, s) for f in args.seed_factors for s in args.seeds[1:]]
    # the costliest (finest timestep) first, so the pool ends level
    return sorted(set(out), key=lambda v: -v[0])


def run_variant(out: Path, factor: float, seed: int, args) -> dict:
    name = f"f{factor:g}_s{seed}"
    folder = out / name
    toml = out / f"{name}.toml"
    toml.write_text(study_text(name, factor, seed, args.slope, args.sr, args.end_time,
                               not args.no_correction))
    if not (folder / "study.json").exists():
        subprocess.run(SLITFLOW + ["prepare", str(toml), "--out", str(folder)], check=True,
                       stdout=subprocess.DEVNULL)
    t = time.perf_counter()
    subprocess.run(SLITFLOW + ["run", str(folder), "--jobs", "1", "--quiet"], check=True,
                   stdin=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    subprocess.run(SLITFLOW + ["report", str(folder), "--no-figures", "--no-vtk", "--no-h5"],
                   check=True, stdout=subprocess.DEVNULL)
    row = pd.read_csv(folder / "metrics.csv").iloc[0].to_dict()
    row.update(factor=factor, seed=seed, wall_this_call_s=wall)
    return row


def markdown(df: pd.DataFrame) -> str:
    """A GitHub table of ``df`` with 4 significant digits (no extra dependency)."""
    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("runs/bench/timestep"))
    p.add_argument("--factors", type=float, nargs="+", default=[10, 20, 35, 50, 100])
    p.add_argument("--seed-factors", type=float, nargs="+", default=[20, 50])
    p.add_argument("--seeds", type=int, nargs="+", default=[12345, 12346, 12347])
    p.add_argument("--slope", type=float, default=40.0)
    p.add_argument("--sr", type=float, default=3.0)
    p.add_argument("--end-time", type=float, default=10.0)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--no-correction", action="store_true",
                   help="keep the closed-form damping (no discrete restitution correction)")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(lambda v: run_variant(args.out, v[0], v[1], args), variants(args)))
    df = pd.DataFrame(rows).sort_values(["factor", "seed"])
    status_wall = []
    for r in df.itertuples():
        st = pd.read_json(args.out / f"f{r.factor:g}_s{r.seed}" / r.case / "status.json",
                          typ="series")
        status_wall.append(float(st["wall_time_s"]))
    df["case_wall_s"] = status_wall
    df["wall_per_sim_s"] = df["case_wall_s"] / df["t_end"]
    cols = ["factor", "seed"] + [c for c in METRICS if c in df] + ["case_wall_s",
                                                                   "wall_per_sim_s"]
    df[cols].to_csv(args.out / "convergence.csv", index=False)
    (args.out / "convergence.md").write_text(markdown(df[cols]))
    print(df[cols].to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
