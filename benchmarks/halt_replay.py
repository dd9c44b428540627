"""Replay halt criteria on finished cases' series: when would each have stopped the run?

Not a test. A case's ``post/series.txt`` holds the retained kinetic energy (``ke_ret``), the
energy of all grains (``ke``) and the passed count at every series row; the deck checks its
halt criterion every ``run.check_interval``. This replays, on the rows at those check times:

* ``instant``: ``halt_time`` worth of consecutive checks below ``halt_ke`` (the earlier deck);
* ``window``: consecutive windows of ``halt_time``; stop at the end of one in which at least
  half the checks and the last one are below ``halt_ke`` and the passed count did not change
  (the deck's criterion);

each on ``ke_ret`` and on ``ke``. The checks are replayed on the series rows nearest to the
check times (the series interval need not divide the check interval), so a replayed stop can
differ from the deck's by a check or two. Prints for each case the time it would have stopped
(``-`` = not before the end of the series), the time of the last grain across the gauge, and
the time after which the median of ``ke_ret`` over ``halt_time`` stays below ``halt_ke``
("at rest").

    .venv/bin/python benchmarks/halt_replay.py runs/paper [more study or case folders]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from slitflow.io.series import read_series  # noqa: E402


def instant(t, e, passed, halt_ke, halt_time):
    quiet = 0
    step = t[1] - t[0] if len(t) > 1 else halt_time
    for ti, ei in zip(t, e, strict=True):
        quiet = quiet + 1 if ei < halt_ke else 0
        if quiet * step >= halt_time - 1e-9:
            return ti
    return np.nan


def window(t, e, passed, halt_ke, halt_time):
    start, quiet, n, p0 = t[0], 0, 0, passed[0]
    for ti, ei, pi in zip(t, e, passed, strict=True):
        n += 1
        quiet += ei < halt_ke
        if ti - start >= halt_time - 1e-9:
            if 2 * quiet >= n and ei < halt_ke and pi == p0:
                return ti
            start, quiet, n, p0 = ti, 0, 0, pi
    return np.nan


def replay(case: Path) -> dict:
    cj = json.loads((case / "case.json").read_text())
    run = cj["parameters"]["run"]
    s = read_series(case / "post" / "series.txt", on_error="ignore")
    t_all = s["time"].to_numpy(float)
    every = max(1, int(round(run["check_interval"] / (t_all[1] - t_all[0]))))
    chk = s.iloc[every - 1::every]
    t = chk["time"].to_numpy(float)
    pc = chk["passed_count"].to_numpy(float)
    row = {"case": f"{case.parent.name}/{case.name}", "t_end": t_all[-1]}
    for name, fn in (("instant", instant), ("window", window)):
        for col in ("ke_ret", "ke"):
            if col in chk:
                row[f"{name}_{col}"] = fn(t, chk[col].to_numpy(float), pc, run["halt_ke"],
                                          run["halt_time"])
    inc = np.nonzero(np.diff(s["passed_count"].to_numpy(float)) > 0)[0]
    row["last_pass"] = t_all[inc[-1] + 1] if len(inc) else np.nan
    rows = max(1, int(round(run["halt_time"] / (t_all[1] - t_all[0]))))
    med = s["ke_ret"].rolling(rows, min_periods=rows).median().to_numpy()
    moving = np.nonzero(~(med < run["halt_ke"]))[0]
    row["at_rest"] = t_all[moving[-1]] if len(moving) and moving[-1] < len(t_all) - 1 else np.nan
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folders", type=Path, nargs="+")
    args = p.parse_args(argv)
    cases = []
    for f in args.folders:
        cases += [f] if (f / "case.json").exists() else sorted(
            c for c in f.rglob("case.json") if (c.parent / "post" / "series.txt").exists())
    cases = [c.parent if c.name == "case.json" else c for c in cases]
    df = pd.DataFrame([replay(c) for c in cases])
    print(df.to_string(index=False, float_format=lambda v: f"{v:.2f}", na_rep="-"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
