"""Full-scale speed: Table-1 cases per flow phase, old against candidate settings, in one run.

Not a test. Two reference cases of the ``paper`` preset at 40 deg (S/r 6, still discharging for
seconds, and S/r 3, which jams) are run once with restart files every ``--restart-every``
seconds. From them four windows of ``--window`` simulated seconds represent the phases of a
case:

* ``flow``: from the restart nearest half-way to t0, the mass running down the channel;
* ``impact``: from the first restart at or after the first barrier contact t0;
* ``draining``: S/r 6 from ``--drain-at`` s after t0, grains streaming through the slit;
* ``rest``: S/r 3 from its last restart, the deposit at rest behind the barrier.

``f35_pair`` runs two copies of each window at once (one per core) and reports half the wall
time: the cost per case of ``--jobs 2``, to set against ``f35_np2`` (one case on two ranks).

Every setting runs every window from the same restart file (LIGGGHTS re-reads the state; the
deck of the setting supplies timestep, contact table, neighbour and output settings), the
settings taking turns window by window so that a drift of the machine's speed hits all of
them alike. Reported per phase: wall seconds per simulated second, particle-steps per second,
LIGGGHTS' own breakdown (Pair / Neigh / Comm / Output / Other), and each setting's ratio to the
old defaults. Then the per-phase rates are multiplied out to a study (``--project``, by default
the reproduction archive's ``metrics.csv``): its finished cases, and all of them with the
unfinished ones charged as draining to 100 s.

    .venv/bin/python benchmarks/bench_fullscale.py [--out runs/bench/fullscale] [--window 0.25]
        [--repeat 1] [--only old,f20] [--project METRICS_CSV]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from slitflow import liggghts  # noqa: E402
from slitflow.folders import CaseFolder  # noqa: E402

SLITFLOW = [sys.executable, "-m", "slitflow.cli"]

#: name -> (study-file [run]/[output] lines, deck substitutions, MPI ranks)
SETTINGS: dict[str, tuple[str, list[tuple[str, str]], int]] = {
    "old": ("timestep_factor = 50\nrestitution_correction = false\n", [], 1),
    "f50": ("timestep_factor = 50\n", [], 1),
    "f35": ("timestep_factor = 35\n", [], 1),
    "f20": ("timestep_factor = 20\n", [], 1),
    "f35_skin0.1": ("timestep_factor = 35\nneighbor_skin = 0.1\n", [], 1),
    "f35_skin0.4": ("timestep_factor = 35\nneighbor_skin = 0.4\n", [], 1),
    "f35_sort": ("timestep_factor = 35\n",
                 [(r"atom_modify\s+map array sort 0 0", "atom_modify   map array sort 1000 0")],
                 1),
    "f35_series20ms": ("timestep_factor = 35\n[output]\nseries_interval = 0.02\n", [], 1),
    "f35_np2": ("timestep_factor = 35\n", [], 2),
    # two single-rank copies of the window at once, one per core: the throughput of --jobs 2
    "f35_pair": ("timestep_factor = 35\n", [], -2),
}
DEFAULT_ONLY = ("old,f50,f35,f20,f35_skin0.1,f35_skin0.4,f35_sort,f35_series20ms,f35_np2,"
                "f35_pair")
_LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                   re.M)
_PART = re.compile(r"^(Pair|Neigh|Comm|Outpt|Other)\s+time \(%\) = ([0-9.eE+-]+)", re.M)


def study_toml(name: str, sr: float, run_lines: str, end_time: float, restart_every: float,
               ) -> str:
    run, _, output = run_lines.partition("[output]\n")
    return (f'preset = "paper"\n[study]\nname = "{name}"\n[sweep]\nslopes = [40.0]\n'
            f"slit_over_r = [{sr}]\nclosed_reference = false\n"
            f"[run]\nend_time = {end_time}\nhalt_time = 0\n{run}"
            f"[output]\nrestart_interval = {restart_every}\n{output}")


def prepare(out: Path, name: str, sr: float, run_lines: str, end_time: float,
            restart_every: float) -> Path:
    folder = out / name
    if not (folder / "study.json").exists():
        toml = out / f"{name}.toml"
        toml.write_text(study_toml(name, sr, run_lines, end_time, restart_every))
        subprocess.run(SLITFLOW + ["prepare", str(toml), "--out", str(folder)], check=True,
                       stdout=subprocess.DEVNULL)
    return next(p for p in folder.iterdir() if (p / "case.json").exists())


def reference_runs(out: Path, args) -> dict[str, Path]:
    """The two reference cases, run once (old settings) with frequent restart files."""
    refs = {"sr6": prepare(out, "ref_sr6", 6.0, SETTINGS["old"][0], args.ref_end,
                           args.restart_every),
            "sr3": prepare(out, "ref_sr3", 3.0, SETTINGS["old"][0], args.ref_end,
                           args.restart_every)}
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda c: subprocess.run(
            SLITFLOW + ["run", str(c.parent), "--jobs", "1", "--quiet"], check=True,
            stdin=subprocess.DEVNULL), refs.values()))
    return refs


def restart_at(case: Path, t: float) -> tuple[Path, int]:
    """The first restart file of ``case`` at or after simulated time ``t``, and its step."""
    dt = CaseFolder(case).derived().timestep
    files = sorted((int(m.group(1)), p) for p in (case / "restart").glob("restart_*.bin")
                    if (m := re.search(r"restart_(\d+)\.bin$", p.name)))
    for step, p in files:
        if step * dt >= t - 1e-9:
            return p, step
    return files[-1][1], files[-1][0]


def first_contact(case: Path) -> float:
    s = pd.read_csv(case / "post" / "series.txt", sep=r"\s+")
    hit = s[(s["fx"].abs() + s["fy"].abs() + s["fz"].abs()) > 0]
    return float(hit["time"].iloc[0])


def window_deck(case: Path, fresh: bool, start_step: int, window: float,
                subs: list[tuple[str, str]]) -> str:
    """The setting's deck run for ``window`` simulated seconds from ``start_step`` of the
    reference, halt off; written as ``in.window`` into the setting's case folder."""
    deck = (case / ("in.slitflow" if fresh else "in.resume")).read_text()
    dt = CaseFolder(case).derived().timestep
    end = start_step + int(round(window / dt))
    deck = re.sub(r"^variable end_step\s+equal \S+", f"variable end_step     equal {end}",
                  deck, flags=re.M)
    deck = re.sub(r"^variable halt_steps\s+equal \S+", "variable halt_steps   equal 0", deck,
                  flags=re.M)
    for pattern, repl in subs:
        deck, n = re.subn(pattern, repl, deck, flags=re.M)
        if n == 0:
            raise SystemExit(f"substitution {pattern!r} matched nothing in {case}")
    (case / "in.window").write_text(deck)
    return "in.window"


def run_pair(case: Path, restart: Path | None) -> dict:
    """The window twice at once in two copies of the case folder (``--jobs 2`` on 2 cores);
    the wall time is the slower copy's, the breakdown the first copy's."""
    twin = case.parent / (case.name + "_twin")
    if twin.exists():
        shutil.rmtree(twin)
    shutil.copytree(case, twin, ignore=shutil.ignore_patterns("post", "restart", "log.*"))
    with ThreadPoolExecutor(2) as pool:
        a, b = pool.map(lambda c: run_window(c, restart, 1), (case, twin))
    a["wall_s"] = max(a["wall_s"], b["wall_s"])
    return a


def run_window(case: Path, restart: Path | None, ranks: int) -> dict:
    if ranks < 0:
        return run_pair(case, restart)
    for d in ("post", "restart"):
        shutil.rmtree(case / d, ignore_errors=True)
        (case / d).mkdir()
    variables = {"passed_mass0": 0, "passed_count0": 0, "quiet0": 0}
    if restart is not None:
        variables["restart_file"] = str(restart.resolve())
    if ranks > 1:
        variables["py"] = ranks
    t = time.perf_counter()
    try:
        liggghts.run("in.window", case, log="log.window", variables=variables, ranks=ranks,
                     output="out.window")
    except liggghts.LiggghtsError as exc:
        raise SystemExit(str(exc)) from None
    wall = time.perf_counter() - t
    log = (case / "log.window").read_text()
    loops = [(float(a), int(b), int(c), int(d)) for a, b, c, d in _LOOP.findall(log)]
    parts: dict[str, float] = {}
    for name, val in _PART.findall(log):
        parts[name] = parts.get(name, 0.0) + float(val)
    loop = sum(x[0] for x in loops)
    steps = sum(x[2] for x in loops)
    atom_steps = sum(x[2] * x[3] for x in loops)
    row = {"wall_s": wall, "loop_s": loop, "steps": steps,
           "particle_steps_per_s": atom_steps / loop if loop else float("nan")}
    row.update({f"{k.lower()}_pct": 100.0 * v / loop for k, v in parts.items()})
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("runs/bench/fullscale"))
    p.add_argument("--window", type=float, default=0.25, help="simulated seconds per window")
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--only", default=DEFAULT_ONLY, help="comma-separated settings")
    p.add_argument("--ref-end", type=float, default=5.0)
    p.add_argument("--restart-every", type=float, default=0.5)
    p.add_argument("--drain-at", type=float, default=1.5)
    p.add_argument("--project", type=Path,
                   default=ROOT / "docs" / "reproduction" / "paper" / "metrics.csv",
                   help="metrics.csv of the study to project the cost of (default: the "
                        "reproduction archive's, when there is one)")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    names = args.only.split(",")
    unknown = [n for n in names if n not in SETTINGS]
    if unknown:
        raise SystemExit(f"unknown setting(s) {unknown}; known: {', '.join(SETTINGS)}")
    refs = reference_runs(args.out, args)
    t0 = first_contact(refs["sr6"])
    impact, impact_step = restart_at(refs["sr6"], t0)
    flow, flow_step = restart_at(refs["sr6"], 0.5 * t0)
    drain, drain_step = restart_at(refs["sr6"], t0 + args.drain_at)
    rest, rest_step = restart_at(refs["sr3"], args.ref_end)
    phases = {"flow": (flow, flow_step, refs["sr6"]), "impact": (impact, impact_step, refs["sr6"]),
              "draining": (drain, drain_step, refs["sr6"]), "rest": (rest, rest_step,
                                                                     refs["sr3"])}
    cases = {(n, ref): prepare(args.out, f"{n}_{ref}", sr, SETTINGS[n][0], args.ref_end,
                               args.restart_every)
             for n in names for ref, sr in (("sr6", 6.0), ("sr3", 3.0))}
    rows = []
    for rep in range(args.repeat):
        for phase, (restart, step, ref) in phases.items():
            key = "sr6" if ref == refs["sr6"] else "sr3"
            ref_dt = CaseFolder(ref).derived().timestep
            for n in names:
                case = cases[(n, key)]
                # LIGGGHTS keeps the restart file's step count (reset_timestep is refused
                # after read_restart), so the window counts its steps from there
                start = step
                window_deck(case, restart is None, start, args.window, SETTINGS[n][1])
                r = run_window(case, restart, SETTINGS[n][2])
                r.update(setting=n, phase=phase, repeat=rep, t_start=step * ref_dt,
                         wall_per_sim_s=r["wall_s"] / args.window, np=SETTINGS[n][2])
                if SETTINGS[n][2] < 0:  # two cases per wall time: cost per case halves
                    r["wall_per_sim_s"] /= 2.0
                rows.append(r)
                print(f"{phase:9s} {n:16s} {r['wall_per_sim_s']:7.2f} s/s "
                      f"{r['particle_steps_per_s'] / 1e6:6.2f} M particle-steps/s", flush=True)
    df = pd.DataFrame(rows)
    med = df.groupby(["phase", "setting"]).median(numeric_only=True).reset_index()
    base = med[med.setting == "old"].set_index("phase")["wall_per_sim_s"]
    med["ratio_to_old"] = med.apply(lambda r: r.wall_per_sim_s / base.get(r.phase, float("nan")),
                                    axis=1)
    df.to_csv(args.out / "windows.csv", index=False)
    med.to_csv(args.out / "phases.csv", index=False)
    table = med.pivot(index="setting", columns="phase", values="wall_per_sim_s")
    ratio = med.pivot(index="setting", columns="phase", values="ratio_to_old")
    print("\nwall seconds per simulated second (median over repeats)")
    print(table.reindex(names).round(2).to_string())
    print("\nratio to the old defaults")
    print(ratio.reindex(names).round(3).to_string())
    if args.project and args.project.is_file():
        from projection import project  # noqa: PLC0415 (benchmarks/ sibling module)
        print()
        metrics = pd.read_csv(args.project)
        print(project(med, metrics[metrics["state"] == "done"], old_end_time=100.0))
        print(project(med, metrics, old_end_time=100.0, pending_end_time=100.0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
