"""Benchmark of `slitflow run` (not a test; run it by hand).

1. Runner overhead: one demo case, the same deck run by bare ``liggghts -in in.slitflow``
   (:func:`slitflow.liggghts.run`: the runner's command line, output to a file) and by
   ``slitflow run STUDY --case ID`` on a one-case copy of the study, alternated ``--repeat``
   times; the ratio of the fastest wall times. Goal: < 1.02.
2. Halt saving: the demo study run with its halt criterion (as prepared) and a copy with
   ``halt_time = 0`` (fixed duration to ``end_time``), each with ``slitflow run --jobs J``.

    .venv/bin/python benchmarks/bench_runner.py [--repeat 3] [--jobs 2] [--skip-halt]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from slitflow import liggghts  # noqa: E402
from slitflow.folders import StudyFolder  # noqa: E402

SLITFLOW = [sys.executable, "-m", "slitflow.cli"]


def sh(cmd, **kw) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdin=subprocess.DEVNULL, **kw)
    return time.perf_counter() - t0


def fresh_copy(src: Path, dst: Path) -> Path:
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("post", "restart", "status.json",
                                                            "log.*", "run.log"))
    (dst / "post").mkdir()
    (dst / "restart").mkdir()
    return dst


def overhead(study: Path, case: str, repeat: int, work: Path) -> dict:
    bare, runner = [], []
    for _ in range(repeat):
        a = fresh_copy(study / case, work / "bare")
        t0 = time.perf_counter()
        liggghts.run("in.slitflow", a, output="stdout.txt")
        bare.append(time.perf_counter() - t0)
        # the whole `slitflow run` (study lock, pool, progress, per-case runner) on a
        # one-case copy of the study
        sdir = work / "runner"
        if sdir.exists():
            shutil.rmtree(sdir)
        sdir.mkdir()
        for name in ("study.json", "study.toml"):
            shutil.copy2(study / name, sdir / name)
        b = fresh_copy(study / case, sdir / case)
        runner.append(sh([*SLITFLOW, "run", str(sdir), "--case", case, "--quiet"],
                         stdout=subprocess.DEVNULL))
        st = json.loads((b / "status.json").read_text())
        assert st["state"] == "done", st
    return {"case": case, "bare_s": bare, "runner_s": runner, "steps": st["step"],
            "ratio_min": min(runner) / min(bare),
            "ratio_mean": (sum(runner) / len(runner)) / (sum(bare) / len(bare))}


def study_wall(study: Path, jobs: int) -> tuple[float, list[dict]]:
    t = sh([*SLITFLOW, "run", str(study), "--jobs", str(jobs), "--quiet", "--force"],
           stdout=subprocess.DEVNULL)
    sts = [json.loads(f.status_path.read_text()) for f in StudyFolder(study).cases()]
    return t, sts


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--case", default="theta40_Sr6", help="demo case for the overhead")
    ap.add_argument("--skip-halt", action="store_true")
    ap.add_argument("--keep", type=Path, help="work folder to keep (default: a temp folder)")
    args = ap.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="bench-runner-"))
    work.mkdir(parents=True, exist_ok=True)
    demo = work / "demo"
    subprocess.run([*SLITFLOW, "prepare", "--preset", "demo", "--out", str(demo), "--force"],
                   check=True, stdout=subprocess.DEVNULL)
    ov = overhead(demo, args.case, args.repeat, work)
    print(f"overhead, {ov['case']} ({ov['steps']} steps), {args.repeat} alternated runs:")
    print(f"  bare liggghts   {' '.join(f'{t:.2f}' for t in ov['bare_s'])} s")
    print(f"  slitflow run    {' '.join(f'{t:.2f}' for t in ov['runner_s'])} s")
    print(f"  ratio (fastest) {ov['ratio_min']:.3f}   ratio (mean) {ov['ratio_mean']:.3f}")
    if args.skip_halt:
        return 0
    fixed = work / "demo_fixed"
    toml = work / "demo_fixed.toml"
    toml.write_text('preset = "demo"\n[study]\nname = "demo_fixed"\n[run]\nhalt_time = 0.0\n')
    subprocess.run([*SLITFLOW, "prepare", str(toml), "--out", str(fixed), "--force"],
                   check=True, stdout=subprocess.DEVNULL)
    t_halt, st_halt = study_wall(demo, args.jobs)
    t_fixed, st_fixed = study_wall(fixed, args.jobs)
    print(f"halt saving, demo study ({len(st_halt)} cases, --jobs {args.jobs}):")
    for a, b in zip(st_halt, st_fixed, strict=True):
        print(f"  {a['id']:18s} halt: {a['reason']:9s} t={a['sim_time']:.2f} s "
              f"wall {a['wall_time_s']:.1f} s | fixed: t={b['sim_time']:.2f} s "
              f"wall {b['wall_time_s']:.1f} s")
    print(f"  study wall: with halt {t_halt:.1f} s, fixed duration {t_fixed:.1f} s, "
          f"ratio {t_halt / t_fixed:.2f} (saving {100 * (1 - t_halt / t_fixed):.0f}%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
