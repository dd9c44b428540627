"""Benchmark: slitflow's dump parser vs ``pandas.read_csv`` vs OVITO on one LIGGGHTS dump.

Run::

    .venv/bin/python benchmarks/bench_dump_parser.py [--size-mb 200] [--dir DIR] [--repeat 2]

What it does:

1. Makes (once; reused from ``--dir``, default ``~/.cache/slitflow-bench``) a LIGGGHTS-written
   text dump of at least ``--size-mb`` MB: 8000 grains settling in a box, ``dump custom`` every
   4 steps into one file with the contract columns
   ``id type x y z vx vy vz omegax omegay omegaz radius mass`` (LIGGGHTS' own ``%g`` text, with
   its trailing spaces).
2. Reads the whole file once untimed so that every reader starts from the page cache.
3. Times, best of ``--repeat``:

   * ``slitflow.io.iter_frames`` (default threads = up to 2) and with ``threads=1``: every frame
     split into named numpy columns, ``id``/``type`` as int64, errors checked; then again with
     the pandas backend it falls back to when the compiled kernel was not built at install
     (``slitflow.io.dump.numkernel``).
   * ``pandas.read_csv`` with every advantage: C engine, ``dtype=float64``,
     ``na_filter=False``, ``usecols`` to drop the empty column the trailing space makes, and
     ``skiprows`` = the set of header line numbers, *computed outside the timed region* from the
     known frame layout. It returns one table for all frames (no per-frame split), so this is an
     upper bound for pandas.
   * ``ovito.io.import_file(path, multiple_frames=True)`` then ``pipeline.compute(i)`` for every
     frame (scan + parse; OVITO maps the columns to its particle properties itself). Skipped,
     with the reason printed, if ``ovito`` cannot be imported (``pip install ovito``).

4. Prints MB/s and rows/s per reader and the ratios to slitflow, plus the load average (other
   jobs on the machine skew every figure alike).

Goal: slitflow faster than both. No timed assertions: this is a benchmark, not a test.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

COLUMNS = "id type x y z vx vy vz omegax omegay omegaz radius mass"

#: After the header every deck shares (templates/partials/header.j2, no atom sorting).
BODY = """\
read_data particles.data
neighbor 0.02 bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 2 1e6 1e6 1e6 1e6
fix m2 all property/global kt peratomtypepair 2 2.857e5 2.857e5 2.857e5 2.857e5
fix m3 all property/global gamman peratomtypepair 2 1000 700 700 700
fix m4 all property/global gammat peratomtypepair 2 1000 700 700 700
fix m5 all property/global coefficientFriction peratomtypepair 2 0.577 0.577 0.577 0.577
pair_style gran model hooke/stiffness tangential history
pair_coeff * *
timestep 5e-5
fix grav all gravity 9.81 vector 0.5 0 -0.866
fix wz0 all wall/gran model hooke/stiffness tangential history primitive type 2 zplane 0.0
fix wz1 all wall/gran model hooke/stiffness tangential history primitive type 2 zplane 2.2
fix wy0 all wall/gran model hooke/stiffness tangential history primitive type 2 yplane 0.0
fix wy1 all wall/gran model hooke/stiffness tangential history primitive type 2 yplane 2.2
fix wx0 all wall/gran model hooke/stiffness tangential history primitive type 2 xplane 0.0
fix wx1 all wall/gran model hooke/stiffness tangential history primitive type 2 xplane 3.0
fix integr all nve/sphere
variable rx atom random(-1.0,1.0,15485863)
variable ry atom random(-1.0,1.0,32452843)
variable rz atom random(-1.0,1.0,49979687)
velocity all set v_rx v_ry v_rz units box
thermo 500
dump d all custom {every} bench.dump {columns}
run {steps}
"""


def make_dump(folder: Path, size_mb: float) -> Path:
    """Run LIGGGHTS until it has written a dump of at least ``size_mb`` MB (reused if present)."""
    out = folder / "bench.dump"
    if out.exists() and out.stat().st_size >= size_mb * 1e6:
        return out
    from slitflow import liggghts
    from slitflow.prepare import deck

    if not liggghts.available():
        sys.exit("liggghts not found: cannot make a LIGGGHTS-written dump")
    folder.mkdir(parents=True, exist_ok=True)
    atoms = []
    for i in range(20):
        for j in range(20):
            for k in range(20):
                atoms.append(f"{len(atoms) + 1} 1 0.08 2500 {0.1 + 0.12 * i:.3f} "
                             f"{0.1 + 0.1 * j:.3f} {0.1 + 0.1 * k:.3f}")
    (folder / "particles.data").write_text(
        "LIGGGHTS data\n\n"
        f"{len(atoms)} atoms\n2 atom types\n\n"
        "0 3.0 xlo xhi\n0 2.2 ylo yhi\n0 2.2 zlo zhi\n\nAtoms\n\n" + "\n".join(atoms) + "\n")
    rows_needed = size_mb * 1e6 / 90 * 1.1  # ~94 bytes per atom line in this run
    every = 4
    steps = every * int(np.ceil(rows_needed / len(atoms)))
    header = deck.render("partials/header.j2", {"atom_sort": "off"})
    (folder / "in.bench").write_text(header + BODY.format(every=every, steps=steps,
                                                          columns=COLUMNS))
    print(f"running LIGGGHTS: {len(atoms)} grains, {steps} steps, dump every {every} ...",
          flush=True)
    t0 = time.perf_counter()
    try:
        liggghts.run("in.bench", folder, log="log.bench", output="out.bench")
    except liggghts.LiggghtsError as exc:
        sys.exit(str(exc))
    print(f"  done in {time.perf_counter() - t0:.0f} s: {out.stat().st_size / 1e6:.0f} MB")
    if out.stat().st_size < size_mb * 1e6:
        sys.exit("dump smaller than requested; raise the step count")
    return out


def header_lines(path: Path) -> tuple[set[int], int]:
    """0-based numbers of the 9 header lines of every frame (for pandas' skiprows), row count."""
    skip: set[int] = set()
    line = rows = 0
    with open(path, "rb") as f:
        while True:
            head = [f.readline() for _ in range(9)]
            if not head[0]:
                break
            n = int(head[3])
            skip.update(range(line, line + 9))
            for _ in range(n):
                f.readline()
            line += 9 + n
            rows += n
    return skip, rows


def best(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size-mb", type=float, default=200)
    ap.add_argument("--dir", type=Path, default=Path.home() / ".cache/slitflow-bench")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args(argv)

    path = make_dump(args.dir, args.size_mb)
    size = path.stat().st_size
    with open(path, "rb") as f:  # warm the page cache for everybody
        while f.read(64 << 20):
            pass
    skip, nrows = header_lines(path)
    print(f"file: {path} ({size / 1e6:.1f} MB, {nrows:,} atom rows, "
          f"{len(skip) // 9} frames); CPUs: {os.cpu_count()}; "
          f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")

    results: dict[str, tuple[float, int]] = {}

    from slitflow.io import iter_frames

    def slitflow_run(threads=None):
        rows = 0
        for fr in iter_frames(path, threads=threads):
            rows += len(fr["x"])
        return rows

    from slitflow.io import dump
    from slitflow.io.dump import numkernel

    kernel = numkernel.available()
    print(f"slitflow backend: {'compiled kernel' if kernel else 'pandas (kernel not built)'}")
    runs = [("slitflow (iter_frames)", None, True), ("slitflow, threads=1", 1, True),
            ("slitflow, pandas backend", None, False)]
    for label, th, use_c in runs:
        if use_c and not kernel:
            continue
        dump.reader.USE_C_KERNEL = use_c
        t, rows = best(lambda th=th: slitflow_run(th), args.repeat)
        assert rows == nrows, (rows, nrows)
        results[label] = (t, rows)
    dump.reader.USE_C_KERNEL = True

    import pandas as pd

    def pandas_run():
        df = pd.read_csv(path, sep=" ", header=None, skiprows=skip, usecols=range(13),
                         dtype=np.float64, na_filter=False, engine="c")
        return len(df)

    t, rows = best(pandas_run, args.repeat)
    assert rows == nrows, (rows, nrows)
    results["pandas.read_csv (C engine)"] = (t, rows)

    try:
        from ovito.io import import_file
    except Exception as exc:  # noqa: BLE001 - any import failure is reported, not fatal
        print(f"OVITO skipped: cannot import ovito ({type(exc).__name__}: {exc}); "
              "pip install ovito")
    else:
        def ovito_run():
            pipe = import_file(str(path), multiple_frames=True)
            rows = 0
            for i in range(pipe.source.num_frames):
                rows += pipe.compute(i).particles.count
            return rows

        t, rows = best(ovito_run, max(1, args.repeat - 1))
        assert rows == nrows, (rows, nrows)
        results["ovito.io.import_file"] = (t, rows)

    ref = next(iter(results.values()))[0]
    print(f"\n{'reader':30s} {'seconds':>8s} {'MB/s':>8s} {'M rows/s':>9s} {'slitflow x':>11s}")
    for label, (t, rows) in results.items():
        print(f"{label:30s} {t:8.2f} {size / t / 1e6:8.1f} {rows / t / 1e6:9.2f} "
              f"{t / ref:10.2f}x")
    print("(last column: how many times slitflow's time the reader took; > 1 = slitflow faster)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
