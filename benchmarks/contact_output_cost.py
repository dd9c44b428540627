"""What ``output.contacts = true`` costs: LIGGGHTS CPU time and disk per frame.

Run (holding the simulation lock on a shared machine)::

    flock /tmp/slitflow-sim.lock .venv/bin/python benchmarks/contact_output_cost.py \\
        [--end-time 1.0] [--dump-interval 0.1]

Prepares the paper preset's 40 deg closed case (Table 1, 7640 grains) twice in a temporary
folder, with and without the contact output, shortened to ``--end-time`` with a dump every
``--dump-interval``, runs each with LIGGGHTS (one rank) and prints the CPU seconds of each run
(``resource.getrusage(RUSAGE_CHILDREN)``), the extra CPU per dump frame, the bytes the contact
files take per frame, and what that makes at the paper's own dump interval. Also checks that
the particle dumps of both runs are identical (the contact output changes no trajectory).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from slitflow import liggghts

STUDY = """preset = "paper"
[study]
name = "{name}"
[sweep]
slopes = [40.0]
slit_over_r = [5.0]
[run]
end_time = {end}
halt_time = 0.0
[output]
dump_interval = {dump}
restart_interval = {end}
contacts = {contacts}
"""


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(base: Path, name: str, end: float, dump: float, contacts: bool) -> tuple[float, Path]:
    toml = base / f"{name}.toml"
    toml.write_text(STUDY.format(name=name, end=end, dump=dump,
                                 contacts="true" if contacts else "false"))
    subprocess.run([sys.executable, "-m", "slitflow.cli", "prepare", str(toml), "--out",
                    str(base / name)], check=True, capture_output=True)
    case = base / name / "theta40_closed"
    t0 = _cpu()
    liggghts.run("in.slitflow", case, output="out.txt")
    return _cpu() - t0, case


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--end-time", type=float, default=1.0)
    ap.add_argument("--dump-interval", type=float, default=0.1)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        plain, p_case = _run(base, "plain", args.end_time, args.dump_interval, False)
        with_c, c_case = _run(base, "contacts", args.end_time, args.dump_interval, True)
        frames = sorted((c_case / "post").glob("contacts_*.dump"))
        extra = sum(f.stat().st_size for pat in ("contacts_*", "wall_contacts_*",
                                                 "wall_forces_*")
                    for f in (c_case / "post").glob(pat + ".dump"))
        same = all((p_case / "post" / f.name).read_bytes() == f.read_bytes()
                   for f in (c_case / "post").glob("particles_*.dump"))
    n = len(frames)
    print(f"Table-1 40 deg closed, {args.end_time:g} s, a dump every {args.dump_interval:g} s "
          f"({n} frames)")
    print(f"  LIGGGHTS CPU without contact output: {plain:.1f} s, with: {with_c:.1f} s "
          f"({100 * (with_c / plain - 1):+.1f} %)")
    print(f"  extra CPU per frame: {(with_c - plain) / n:.2f} s; contact files "
          f"{extra / n / 1e6:.2f} MB per frame")
    print(f"  particle dumps identical: {same}")


if __name__ == "__main__":
    main()
