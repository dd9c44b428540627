"""Cost of every stage against the number of grains: the paper's set-up scaled to N grains.

    python benchmarks/scale_study.py [--sizes 1e4 1e5 1e6] [--steps 400] [--frames 20]
                                     [--np 1 2] [--out runs/scale] [--json F]

With ``--json F`` the rows of ``F`` are kept and each size measured replaces its row, so the
sizes can be measured in separate runs and tabled together; ``--stages report archive`` (any
of the stages after the run) measures those again on the run folders an earlier call left
under ``--out``.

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


#: The stages after the run, which read the first ``--np``'s run folder.
POST_STAGES = ("convert_h5", "convert_pvd", "report", "archive", "fields")


#: What each post-run stage writes under the size's folder (removed before it runs again).
OUTPUTS = {"convert_h5": ("h5",), "convert_pvd": ("pvd",), "report": ("report",),
           "archive": ("archive",), "fields": ("fields.nc", "fields.pvd", "fields")}


def _post_stage(stage: str, base: Path, ran: Path, case: str) -> dict:
    dumps = str(ran / case / "post" / "particles_*.dump")
    for name in OUTPUTS[stage]:
        target = base / name
        if target.is_dir():
            shutil.rmtree(target)
        elif target.exists():
            target.unlink()
    if stage == "convert_h5":
        return measured(slitflow("convert", dumps, "--to", "h5", "--out", str(base / "h5")))
    if stage == "convert_pvd":
        return measured(slitflow("convert", dumps, "--to", "pvd", "--out", str(base / "pvd")))
    if stage == "report":
        return measured(slitflow("report", str(ran), "--out", str(base / "report")))
    if stage == "archive":
        m = measured(slitflow("archive", str(ran), "--out", str(base / "archive")))
        m["size_mb"] = sum(f.stat().st_size for f in (base / "archive").rglob("*")
                           if f.is_file()) / 1e6
        return m
    return measured(slitflow("fields", str(ran / case), "--dims", "xz", "--times", "last",
                             "--out", str(base / "fields.nc")))


def one_size(n: int, args, out: Path, old: dict | None = None) -> dict:
    """Every stage of one size; with ``--stages`` only those, the rest kept from ``old`` (the
    run folders of an earlier call must then be there)."""
    base = out / f"n{n}"
    text, count = study_text(n, args.steps, args.frames)
    row: dict = dict(old or {}, grains=count)
    if args.stages is None:
        shutil.rmtree(base, ignore_errors=True)
        base.mkdir(parents=True)
        (base / "study.toml").write_text(text)
        row["prepare"] = measured(slitflow("prepare", str(base / "study.toml"), "--out",
                                           str(base / "study")))
        settled, _ = study_text(n, args.steps, args.frames, packing="settled")
        (base / "settled.toml").write_text(settled)
        row["prepare_settled"] = measured(slitflow("prepare", str(base / "settled.toml"),
                                                   "--out", str(base / "settled")))
    study = base / "study"
    case = next(p for p in study.iterdir() if (p / "in.slitflow").is_file()).name
    if args.stages is None:
        for ranks in args.np:
            copy = base / f"np{ranks}"
            shutil.copytree(study, copy)
            row[f"run_np{ranks}"] = measured(slitflow("run", str(copy), "--np", str(ranks),
                                                      "--jobs", "1"))
            row[f"run_np{ranks}"]["steps_per_s"] = loop_rate(copy / case / "log.liggghts")
    ran = base / f"np{args.np[0]}"
    for stage in args.stages or POST_STAGES:
        row[stage] = _post_stage(stage, base, ran, case)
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
    ap.add_argument("--stages", nargs="+", choices=POST_STAGES,
                    help="measure only these stages again, on the run folders of an earlier "
                         "call (kept under --out), keeping the other figures of --json")
    args = ap.parse_args()
    rows = json.loads(args.json.read_text()) if args.json and args.json.is_file() else []
    for n in args.sizes:
        count = study_text(int(n), args.steps, args.frames)[1]
        old = next((r for r in rows if r["grains"] == count), None)
        row = one_size(int(n), args, args.out, old)
        rows = sorted([r for r in rows if r["grains"] != row["grains"]] + [row],
                      key=lambda r: r["grains"])
        if args.json:  # after each size, so a later size that fails keeps the earlier ones
            args.json.write_text(json.dumps(rows, indent=1))
        print(f"N = {row['grains']}: done", file=sys.stderr)
    print(table(rows))


if __name__ == "__main__":
    main()
