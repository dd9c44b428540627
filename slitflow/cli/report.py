"""``slitflow report runs/NAME``: metrics (paper Sec. 3), figures and report.md/html of a study.

Every metric choice the paper leaves open is a flag here (defaults in
:class:`slitflow.metrics.config.MetricsConfig`, documented in docs/metrics.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.folders import load_manifest
from slitflow.metrics.config import MetricsConfig

#: CLI flag -> (config field, help). Types come from the dataclass defaults.
FLAGS = {
    "--ke-threshold": ("ke_threshold", "interval halted below this summed KE [J] (1e-5)"),
    "--intervals": ("n_intervals", "height intervals over the barrier height (10)"),
    "--window-up": ("window_up_D", "slit window upstream of the barrier face [D] (2)"),
    "--window-down": ("window_down_D", "slit window downstream of the barrier [D] (0.5)"),
    "--force-threshold": ("force_threshold", "first arrival: |F| above this [N] (0)"),
    "--ma-window": ("ma_window", "moving-average window of the force peak [s] (0.05)"),
    "--static-window": ("static_window", "final window of the static force F_st [s] (0.2)"),
    "--clog-window": ("clog_window", "final window of the clogging test [s] (0.2)"),
    "--clog-tolerance": ("clog_tolerance_grains",
                         "jammed: passed mass grows < this many grains over the window (0.5)"),
    "--clog-min-retained": ("clog_min_retained",
                            "jammed: at least this fraction of the released mass stays "
                            "upstream (0: any jam)"),
    "--gauge-upstream": ("gauge_upstream_D", "approach gauge upstream of the barrier [D] (10)"),
    "--confidence": ("confidence", "confidence level of the Wilson interval (0.95)"),
}


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "report", help="metrics, figures and report.md/html of a run study",
        description="Compute the paper's metrics (docs/metrics.md) for every finished case of "
                    "a study and write metrics.csv, replicates.csv, metrics.h5, figures/ and "
                    "report.md/html at the study root.")
    p.add_argument("study", help="study folder or archive (holds study.json), e.g. runs/demo")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write the report files here (default: into the study folder)")
    d = MetricsConfig()
    for flag, (name, hlp) in FLAGS.items():
        p.add_argument(flag, dest=name, type=type(getattr(d, name)), default=None, help=hlp)
    p.add_argument("--ke-rotational", action="store_true",
                   help="add rotational kinetic energy to the interval sums")
    p.add_argument("--arch-highest", action="store_true",
                   help="arch height = highest halted interval (default: contiguous from bed)")
    p.add_argument("--no-clog-arch", action="store_true",
                   help="jammed does not require a standing arch at the end")
    p.add_argument("--covariate-slopes", nargs=2, type=float, metavar=("LOW", "HIGH"),
                   default=None,
                   help="fit the clogging model with slope as a covariate over the cases with "
                        "slopes in [LOW, HIGH] deg only (default: every slope)")
    p.add_argument("--pool", action="append", default=[], metavar="DIR",
                   help="another study or archive whose finished cases with other packing "
                        "seeds count as replicates of this study's (replicates.csv; repeat)")
    p.add_argument("--baseline", metavar="DIR", default=None,
                   help="a study or archive to compare with: each case beside its case of the "
                        "same slope, seed and open width (comparison.csv), and F0 from its "
                        "closed barriers where this study has none")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--no-pictures", action="store_true",
                   help="skip the rendered 3-D pictures (pictures/, docs/pictures.md)")
    p.add_argument("--no-vtk", action="store_true", help="skip the ParaView files")
    p.add_argument("--no-h5", action="store_true", help="skip each case's case.h5")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.set_defaults(func=run)
    return p


def config_from_args(args) -> MetricsConfig:
    kw = {name: getattr(args, name) for _, (name, _) in FLAGS.items()
          if getattr(args, name, None) is not None}
    if getattr(args, "ke_rotational", False):
        kw["ke_rotational"] = True
    if getattr(args, "arch_highest", False):
        kw["arch_contiguous"] = False
    if getattr(args, "no_clog_arch", False):
        kw["clog_requires_arch"] = False
    if getattr(args, "covariate_slopes", None) is not None:
        low, high = args.covariate_slopes
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise SlitflowError("--covariate-slopes needs LOW < HIGH, slopes in degrees")
        kw["covariate_slopes"] = (low, high)
    cfg = dataclasses.replace(MetricsConfig(), **kw)
    if cfg.n_intervals < 1:
        raise SlitflowError("--intervals must be at least 1")
    if not 0 <= cfg.clog_min_retained < 1:
        raise SlitflowError("--clog-min-retained must be a fraction in [0, 1)")
    if not 0 < cfg.confidence < 1:
        raise SlitflowError("--confidence must be between 0 and 1")
    return cfg


def run(args) -> int:
    from slitflow.report.build import build_report

    root = Path(args.study)
    load_manifest(root)  # one-line error (exit 2) when this is not a prepared study
    cfg = config_from_args(args)
    for other in args.pool + ([args.baseline] if args.baseline else []):
        load_manifest(other)
    rep = build_report(root, cfg, figures=not args.no_figures, h5=not args.no_h5,
                       vtk=not args.no_vtk, out=args.out, pool=args.pool,
                       baseline=args.baseline, pictures=not args.no_pictures)
    df, dest = rep.metrics, rep.out
    if args.json:
        print(df.to_json(orient="records", indent=1))
    done = int((df["state"] == "done").sum())
    print(f"report: {done}/{len(df)} cases done -> {dest / 'report.md'}, "
          f"{dest / 'metrics.csv'}")
    if rep.comparison is not None:
        print(f"  against {args.baseline}: {len(rep.comparison)} case(s) paired -> "
              f"{dest / 'comparison.csv'}")
    if rep.archive:
        print("  from an archive: no case.h5 or ParaView files (the dumps are not archived)")
    if rep.pictures is not None and rep.pictures.skipped:
        print(f"  pictures skipped: {rep.pictures.skipped}")
    for _, r in df[df["state"] != "done"].iterrows():
        why = f" ({r['flags']})" if isinstance(r["flags"], str) and r["flags"] else ""
        print(f"  skipped {r['case']}: {r['state']}{why}")
    for cid, res in rep.results.items():
        if res.row.get("state") == "done" and res.problems:
            print(f"  flagged {cid}: {'; '.join(res.problems)}")
    return 0
