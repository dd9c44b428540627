"""``slitflow archive runs/NAME --out DIR``: a compact copy of a study's results; and
``slitflow archive DIR --refresh-hashes``: renew the input hashes an archive holds; and
``slitflow archive DIR --refresh-paths``: no machine's path left in its case files.

Layout and policies: docs/archive.md.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from slitflow.cli.report import FLAGS as REPORT_FLAGS
from slitflow.metrics.config import MetricsConfig

#: The report's flags that fix the geometry of the stored tables (same names and meaning).
FLAGS = {k: REPORT_FLAGS[k] for k in ("--intervals", "--window-up", "--window-down",
                                       "--gauge-upstream")}


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "archive", help="a compact, self-describing copy of a study's results",
        description="Write (or update) an archive of a study folder: per case one compressed "
                    "HDF5 file with case.json, status.json, the barrier series, the passed "
                    "grains, the per-frame arch/mass/approach table and the last frame; "
                    "`slitflow report DIR` works on it as on the study folder. Unfinished "
                    "cases are stored with their status only. Layout: docs/archive.md.")
    p.add_argument("study", type=Path, help="study folder (holds study.json), e.g. runs/demo; "
                   "with --refresh-hashes the archive folder")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="archive folder (created, or updated if it is an archive of this study)")
    p.add_argument("--refresh-hashes", action="store_true",
                   help="STUDY is an archive: render its study file in memory (as prepare, "
                        "nothing written) and give every archived case whose inputs are "
                        "those rendered now the current input hash and the deck texts; "
                        "stale cases are left as they are")
    p.add_argument("--refresh-paths", action="store_true",
                   help="STUDY is an archive: rewrite every case file that names the absolute "
                        "path of the study folder it came from (meta.source) to the folder's "
                        "name, as archives are written now; nothing else changes")
    p.add_argument("--study", dest="study_file", type=Path, default=None, metavar="FILE",
                   help="with --refresh-hashes: the study file (default: DIR/study.toml)")
    p.add_argument("--precision", choices=("compact", "single", "double"), default="compact",
                   help="noisy float columns as float32 rounded to 20 mantissa bits (compact, "
                        "default: relative error < 6e-7, < 1 MB per full-scale case), float32 "
                        "or float64")
    d = MetricsConfig()
    for flag, (name, hlp) in FLAGS.items():
        p.add_argument(flag, dest=name, type=type(getattr(d, name)), default=None, help=hlp)
    p.add_argument("--quiet", "-q", action="store_true", help="print only the summary line")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from slitflow.archive.write import archive_study
    from slitflow.errors import SlitflowError

    if args.refresh_hashes:
        return _refresh(args)
    if args.refresh_paths:
        return _refresh_paths(args)
    if args.out is None:
        raise SlitflowError("archive: give --out DIR (or --refresh-hashes to renew the "
                            "hashes of the archive STUDY)")
    kw = {name: getattr(args, name) for name, _ in FLAGS.values()
          if getattr(args, name, None) is not None}
    cfg = dataclasses.replace(MetricsConfig(), **kw)
    if cfg.n_intervals < 1:
        raise SlitflowError("--intervals must be at least 1")
    s = archive_study(args.study, args.out, cfg, precision=args.precision)
    if not args.quiet:
        for cid, action in s.actions.items():
            size = f"  {s.sizes[cid] / 1024:.1f} KiB" if cid in s.sizes else ""
            print(f"  {cid}: {action}{size}")
    n_new = sum(a == "written" or a.startswith("status only") for a in s.actions.values())
    print(f"archive {args.out}: {len(s.actions)} case(s), {n_new} written, "
          f"{sum(s.sizes.values()) / 1024:.1f} KiB in case files")
    return 0


def _refresh(args) -> int:
    from slitflow.archive.refresh import refresh_hashes
    from slitflow.errors import SlitflowError

    if args.out is not None:
        raise SlitflowError("archive --refresh-hashes works on the archive given as STUDY; "
                            "drop --out")
    s = refresh_hashes(args.study, args.study_file)
    if not args.quiet:
        for label, ids in (("refreshed", s.refreshed), ("stale (left as it is)", s.stale)):
            for cid in ids:
                print(f"  {cid}: {label}")
        for cid, why in s.other.items():
            print(f"  {cid}: not checked ({why})")
    print(f"archive {args.study} against {s.study}: {len(s.refreshed)} refreshed, "
          f"{len(s.current)} already current, {len(s.stale)} stale, "
          f"{len(s.other)} not checked")
    return 0


def _refresh_paths(args) -> int:
    from slitflow.archive.portable import refresh_paths
    from slitflow.errors import SlitflowError

    if args.out is not None:
        raise SlitflowError("archive --refresh-paths works on the archive given as STUDY; "
                            "drop --out")
    s = refresh_paths(args.study)
    if not args.quiet:
        for cid in s.rewritten:
            print(f"  {cid}: source rewritten")
    print(f"archive {args.study}: {len(s.rewritten)} case file(s) rewritten, "
          f"{len(s.portable)} already without a machine's path")
    return 0
