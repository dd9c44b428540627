"""``slitflow verify``: run the contact-law benchmarks on LIGGGHTS and the reference kernel.

Writes ``verify.csv``, ``verify.md`` and figures into ``--out`` (default ``runs/verify``); the
exit code is 1 when any check fails, 2 when LIGGGHTS is missing or fails (a
:class:`~slitflow.liggghts.LiggghtsError`, printed by :mod:`slitflow.cli`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from slitflow import liggghts
from slitflow.liggghts import LiggghtsError
from slitflow.verify import compare, figures
from slitflow.verify.runner import run_all
from slitflow.verify.suite import BENCHMARKS


def _names(values: list[str] | None) -> list[str] | None:
    if not values:
        return None
    out = []
    for v in values:
        out += [n.strip() for n in v.split(",") if n.strip()]
    return out


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "verify", help="check LIGGGHTS' contact laws against the kernel and theory",
        description=__doc__)
    p.add_argument("--only", action="append", metavar="NAME",
                   help=f"benchmark(s) to run, repeatable or comma separated: "
                        f"{', '.join(BENCHMARKS)}")
    p.add_argument("--out", type=Path, default=Path("runs/verify"), help="output folder")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--full", dest="full", action="store_true", default=True,
                   help="all cases of every benchmark (default)")
    g.add_argument("--fast", dest="full", action="store_false",
                   help="the small subset the test suite runs")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    """Run ``verify``; returns 0 (every check passed) or 1, or raises a
    :class:`~slitflow.liggghts.LiggghtsError` (exit 2)."""
    if not liggghts.available():
        raise LiggghtsError("verify: the LIGGGHTS binary was not found (install the Debian "
                            "package 'liggghts' or set SLITFLOW_LIGGGHTS)")
    out = Path(args.out)
    rows, plots, _ = run_all(_names(args.only), args.full, out / "work")
    csv_path, md_path = compare.write(rows, out)
    made = figures.write_all(plots, out)
    print(compare.to_markdown(rows))
    print(f"wrote {csv_path}, {md_path}" + "".join(f", {p}" for p in made))
    return 0 if all(r.passed for r in rows) else 1
