"""Cost of every stage against the number of grains: the paper's set-up scaled to N grains.

    python benchmarks/scale_study.py [--sizes 1e4 1e5 1e6] [--steps 400] [--frames 20]
                                     [--np 1 2] [--out runs/scale] [--json F]

How the set-up is scaled: the same grain (D = 0.1 m, Table 1's contacts, so the same timestep
and the same contact physics) in a larger block and channel. The released block's length and
width grow by ``s = sqrt(N / 7640)`` (its height, the channel's height and the lid stay Table
1's: a deeper block would be another flow), the channel is the block's width plus Table 1's
0.2 m, the barrier stays 3.275 m downstream of the block's front and the channel 12 m past it.
Smaller grains in the paper's channel would reach N too, but would change the timestep (it
scales with D^1.5 under Table 1's stiffness) and the contact law, so the steps/s would no
longer compare across sizes.

Each size is one open case (S/r 5, 40 deg, lattice block) run for ``--steps`` steps with
``--frames`` particle dumps, once per ``--np``. Per size, each stage is a subprocess measured
with ``os.wait4`` (wall, user + system CPU, the child's peak RSS):

``prepare`` (lattice; and a settled study, prepare only: its pouring is LIGGGHTS' settle
stage), ``run`` at each ``--np`` (steps/s from LIGGGHTS' own "Loop time" line, so the set-up
and the dumps' first write are not counted), ``convert --to h5`` and ``--to pvd`` of the dumps,
``report`` (metrics, figures and pictures), ``archive`` (and its size), ``fields`` (the last
frame onto an xz grid). The exponent of each stage's wall time in N is fitted (least squares
on log-log, with its 95 % interval from the t distribution; with three sizes that interval is
wide, and it says so). The table goes to stdout as Markdown and, with ``--json``, to a file.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAPER_GRAINS = 7640
BLOCK = (4.6, 1.9, 1.0)  # Table 1: released block length, width, height [m]


def slitflow(*args: str) -> list[str]:
    return [sys.executable, "-m", "slitflow.cli", *args]


def measured(cmd: list[str], cwd: Path | None = None) -> dict:
    """Wall [s], CPU [s] and peak RSS [GB] of one command (its process and the children it
    waited for, as the kernel accounts them)."""
    t0 = time.perf_counter()
    with open(os.devnull, "wb") as null:
        p = subprocess.Popen(cmd, cwd=cwd, stdout=null, stderr=subprocess.PIPE)
        _, status, ru = os.wait4(p.pid, 0)
        err = p.stderr.read().decode(errors="replace")
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {err.strip().splitlines()[-1:]}")
    return {"wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime, "rss_gb": ru.ru_maxrss / 2**20}


def study_text(n: int, steps: int, frames: int, packing: str = "lattice") -> tuple[str, int]:
    """The study file of the set-up scaled to about ``n`` grains, and its grain count."""
    s = math.sqrt(n / PAPER_GRAINS)
    bl, bw = round(BLOCK[0] * s, 1), round(BLOCK[1] * s, 1)
    count = int(round(PAPER_GRAINS * bl * bw / (BLOCK[0] * BLOCK[1])))
    front = 0.125 + bl
    barrier = front + 3.275
    dt = 8.16e-05  # Table 1 at 40 deg (prepare recomputes it; only the end time uses this)
    end = steps * dt
    return (f"""preset = "paper"
[study]
name = "scale{count}"
[geometry]
length = {barrier + 12.0:.3f}
width = {bw + 0.2:.2f}
block_length = {bl}
block_width = {bw}
block_front = {front:.3f}
barrier_x = {barrier:.3f}
[particles]
count = {count}
packing = "{packing}"
[sweep]
slopes = [40.0]
slit_over_r = [5.0]
closed_reference = false
[run]
end_time = {end:.6f}
halt_time = 0.0
check_interval = {end:.6f}
[output]
dump_interval = {end / frames:.6f}
series_interval = {end / frames:.6f}
restart_interval = {end:.6f}
thermo_interval = {end / frames:.6f}
""", count)


def loop_rate(log: Path) -> float:
    """Steps per second of the last LIGGGHTS run in ``log`` ("Loop time of T on P procs for
    S steps")."""
    hits = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", log.read_text())
    if not hits:
        return math.nan
    t, s = hits[-1]
    return int(s) / float(t)


def one_size(n: int, args, out: Path) -> dict:
    base = out / f"n{n}"
    shutil.rmtree(base, ignore_errors=True)
    base.mkdir(parents=True)
    text, count = study_text(n, args.steps, args.frames)
    (base / "study.toml").write_text(text)
    row: dict = {"grains": count}
    row["prepare"] = measured(slitflow("prepare", str(base / "study.toml"), "--out",
                                       str(base / "study")))
    settled, _ = study_text(n, args.steps, args.frames, packing="settled")
    (base / "settled.toml").write_text(settled)
    row["prepare_settled"] = measured(slitflow("prepare", str(base / "settled.toml"), "--out",
                                               str(base / "settled")))
    study = base / "study"
    case = next(p for p in study.iterdir() if (p / "in.slitflow").is_file())
    for ranks in args.np:
        copy = base / f"np{ranks}"
        shutil.copytree(study, copy)
        row[f"run_np{ranks}"] = measured(slitflow("run", str(copy), "--np", str(ranks),
                                                  "--jobs", "1"))
        row[f"run_np{ranks}"]["steps_per_s"] = loop_rate(copy / case.name / "log.liggghts")
    ran = base / f"np{args.np[0]}"
    dumps = str(ran / case.name / "post" / "particles_*.dump")
    row["convert_h5"] = measured(slitflow("convert", dumps, "--to", "h5", "--out",
                                          str(base / "h5")))
    row["convert_pvd"] = measured(slitflow("convert", dumps, "--to", "pvd", "--out",
                                           str(base / "pvd")))
    row["report"] = measured(slitflow("report", str(ran), "--out", str(base / "report")))
    row["archive"] = measured(slitflow("archive", str(ran), "--out", str(base / "archive")))
    row["archive"]["size_mb"] = sum(f.stat().st_size for f in (base / "archive").rglob("*")
                                    if f.is_file()) / 1e6
    row["fields"] = measured(slitflow("fields", str(ran / case.name), "--dims", "xz",
                                      "--times", "last", "--out", str(base / "fields.nc")))
    return row


def exponent(ns: list[int], costs: list[float]) -> tuple[float, float, float]:
    """Slope of log(cost) on log(N) and its 95 % interval (t distribution, n - 2 dof)."""
    from scipy import stats

    fit = stats.linregress([math.log(v) for v in ns], [math.log(c) for c in costs])
    if len(ns) < 3:
        return fit.slope, math.nan, math.nan
    half = stats.t.ppf(0.975, len(ns) - 2) * fit.stderr
    return fit.slope, fit.slope - half, fit.slope + half


def table(rows: list[dict]) -> str:
    stages = [k for k in rows[0] if isinstance(rows[0][k], dict)]
    head = "| stage | " + " | ".join(f"N = {r['grains']}" for r in rows) + \
           " | exponent (95 %) |"
    lines = [head, "|---" * (len(rows) + 2) + "|"]
    ns = [r["grains"] for r in rows]
    for st in stages:
        cells = []
        for r in rows:
            m = r[st]
            extra = f", {m['steps_per_s']:.0f} steps/s" if "steps_per_s" in m else ""
            extra += f", {m['size_mb']:.0f} MB" if "size_mb" in m else ""
            cells.append(f"{m['wall_s']:.1f} s wall, {m['cpu_s']:.1f} s CPU, "
                         f"{m['rss_gb']:.2f} GB{extra}")
        k, lo, hi = exponent(ns, [r[st]["wall_s"] for r in rows]) if len(rows) > 1 else \
            (math.nan,) * 3
        lines.append(f"| {st} | " + " | ".join(cells) + f" | {k:.2f} ({lo:.2f} to {hi:.2f}) |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e4, 1e5, 1e6])
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--np", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "scale")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    rows = []
    for n in args.sizes:
        rows.append(one_size(int(n), args, args.out))
        print(f"N = {rows[-1]['grains']}: done", file=sys.stderr)
    print(table(rows))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
