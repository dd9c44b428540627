"""The statics checks of ``docs/fields.md`` on a case LIGGGHTS ran with contact output.

    python benchmarks/fields_checks.py CASE [CASE ...] [--kernel lucy] [--width-d 0.5]
                                       [--time last] [--json F]

For each case folder (run with ``output.contacts = true``), in the frame at ``--time``
(default the last, the deposit at rest), on an xz grid of ``w / 4`` cells (the barrier's face
on a cell edge):

* mass and momentum: the grid integrals over the grains' totals;
* the bed: the bed-normal stress over ``g cos(theta) int rho dz`` (``normal_weight``), mean
  over the columns whose depth exceeds 2 D50 (the deposit);
* the bed as a whole: the bed-normal stress summed over the bed, over the floor's own force on
  the grains (the ``store_force`` vectors of ``post/wall_forces_<step>.dump``), and that force
  over the weight's bed-normal part ``M g cos(theta)`` (a barrier's face friction moves load
  onto or off the bed, so a deposit against a barrier need not be 1 there);
* the barrier: ``sigma_xx`` summed over the column of cells touching the barrier's upstream
  face times the cell area, over LIGGGHTS' own barrier force ``fx`` (``fix
  mesh/surface/stress``, the series row nearest the frame's step: the same step when the dump
  interval is a multiple of the series', else at most half a series interval away).

Prints a Markdown table (one row per case); ``--json`` writes the numbers. Full-scale cases
take tens of seconds each (their contact files are tens of MB a frame).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from slitflow.fields import Options, compute, open_source, plan  # noqa: E402
from slitflow.io.series import read_series  # noqa: E402


def check(case: Path, kernel: str, width_d: float, time: str) -> dict:
    src = open_source(case)
    w = width_d * src.d50
    p = plan(src, Options(dims="xz", kernel=kernel, width=w, cell=(w / 4,),
                          times=(time,), contact_stress="yes"))
    fs = compute(p)
    g = p.grid
    dv = g.cell_volume
    rho = fs.variables["density"][0]
    mass = rho.sum() * dv / fs.totals["mass"][0]
    mom = np.array([np.nansum(rho * fs.variables[f"velocity_{c}"][0]) * dv for c in "xyz"])
    want = fs.totals["momentum"][0]
    mom_err = float(np.abs(mom - want).max() / max(np.abs(want).max(), 1e-30))
    depth = fs.columns["depth"][0][:, 0]
    deep = np.isfinite(depth) & (depth > 2 * src.d50)
    bed = fs.columns["bed_normal_stress"][0][:, 0][deep]
    weight = fs.columns["normal_weight"][0][:, 0][deep]
    bx = float(src.params.geometry.barrier_x)
    face = int(np.searchsorted(g.edges(0), bx)) - 1
    if not np.isclose(g.edges(0)[face + 1], bx):
        raise SystemExit(f"{case}: the grid puts no cell edge on the barrier's face at {bx} m")
    force = float(fs.variables["stress_xx"][0][face].sum() * g.cell[1] * g.cell[2])
    fx = float("nan")
    if (case / "post" / "series.txt").is_file():
        series = read_series(case / "post" / "series.txt")
        k = int(np.argmin(np.abs(series["step"].to_numpy() - fs.steps[0])))
        fx = float(series["fx"].iloc[k])  # the series row nearest the frame (a deposit at rest)
    # the bed's whole load, against the floor's own force on the grains (store_force) and
    # the bed-normal weight: a barrier's face friction moves load onto or off the bed
    width = float(src.params.geometry.width)
    bed_total = float(np.nansum(fs.columns["bed_normal_stress"][0][:, 0]) * g.cell[0] * width)
    weight_total = float(np.nansum(fs.columns["normal_weight"][0][:, 0]) * g.cell[0] * width)
    floor = float("nan")
    wf = case / "post" / f"wall_forces_{fs.steps[0]}.dump"
    if wf.is_file():
        from slitflow.io import read_frames

        cols = read_frames(wf)[0].columns
        floor = float(np.sum(cols["f_force_wall_floor[3]"]))
    return {"case": src.case_id, "time_s": float(fs.times[0]), "kernel": kernel, "width_m": w,
            "grid_mass_ratio": float(mass), "momentum_rel_err": mom_err,
            "deposit_columns": int(deep.sum()),
            "bed_over_weight": float(bed.mean() / weight.mean()) if deep.any() else float("nan"),
            "barrier_sigma_xx_N": force, "barrier_fx_N": fx,
            "barrier_ratio": force / fx if fx else float("nan"),
            "bed_total_N": bed_total, "floor_force_N": floor, "weight_normal_N": weight_total,
            "bed_over_floor": bed_total / floor if floor else float("nan"),
            "floor_over_weight": floor / weight_total if weight_total else float("nan")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("cases", nargs="+", type=Path)
    ap.add_argument("--kernel", default="lucy")
    ap.add_argument("--width-d", type=float, default=0.5, help="kernel width over D50")
    ap.add_argument("--time", default="last")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    rows = [check(c, args.kernel, args.width_d, args.time) for c in args.cases]
    print("| case | t [s] | kernel, w [m] | grid mass / grains' | momentum error | "
          "bed-normal stress / weight (columns) | bed's load / floor force | floor force / "
          "weight's normal part | barrier: int sigma_xx / fx |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['case']} | {r['time_s']:.2f} | {r['kernel']}, {r['width_m']:g} | "
              f"{r['grid_mass_ratio']:.4f} | {r['momentum_rel_err']:.1e} | "
              f"{r['bed_over_weight']:.3f} ({r['deposit_columns']}) | "
              f"{r['bed_over_floor']:.3f} | {r['floor_over_weight']:.3f} | "
              f"{r['barrier_sigma_xx_N']:.0f} / {r['barrier_fx_N']:.0f} N = "
              f"{r['barrier_ratio']:.3f} |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
