"""``slitflow prepare``: study file or preset -> study folder of ready-to-run cases."""

from __future__ import annotations

import argparse
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.folders.derived import Derived
from slitflow.study.load import list_presets, load_study
from slitflow.study.toml_out import study_to_toml


def add_parser(sub) -> None:
    p = sub.add_parser(
        "prepare", help="write one LIGGGHTS case folder per case of a study",
        description="Resolve a study (defaults < preset < study file), expand its sweep and "
                    "write one case folder per case: deck, barrier mesh, packing, case.json.")
    p.add_argument("study", nargs="?", type=Path, help="study file (TOML)")
    p.add_argument("--preset", help="embedded preset to use, or to use as the base of STUDY")
    p.add_argument("--out", type=Path, help="study folder (default: runs/<study.name>)")
    p.add_argument("--dry-run", action="store_true", help="list the cases, write nothing")
    p.add_argument("--force", action="store_true",
                   help="replace cases whose inputs changed (discarding their results)")
    p.add_argument("--show", action="store_true",
                   help="print the fully resolved study as TOML and write nothing")
    p.add_argument("--list-presets", action="store_true", help="list the embedded presets")
    p.add_argument("--check", action="store_true",
                   help="after writing, run every deck for a few steps with LIGGGHTS")
    p.add_argument("--check-steps", type=int, default=50, metavar="N",
                   help="steps per deck for --check (default 50)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.list_presets:
        for name, desc in list_presets().items():
            print(f"{name:8s} {desc}")
        return 0
    if args.study is None and not args.preset:
        raise SlitflowError("prepare: give a study file or --preset NAME "
                            "(see --list-presets)")
    study = load_study(args.study, args.preset)
    if args.show:
        print(study_to_toml(study), end="")
        return 0
    from slitflow.prepare import prepare  # heavy imports only when needed

    out = args.out or Path("runs") / study["study"]["name"]
    result = prepare(study, out, force=args.force, dry_run=args.dry_run)
    verb = "would write" if args.dry_run else "wrote"
    print(f"study {study['study']['name']!r}: {len(result.cases)} cases in {out}")
    for cf in result.cases:
        c = cf.manifest["case"]
        state = ("unchanged" if cf.case_id in result.unchanged else
                 "replaced" if cf.case_id in result.replaced else verb)
        d = Derived.of(cf.manifest)
        print(f"  {cf.case_id:24s} theta={c['slope']:<5g} S={c['slit_width']:<7.4g}m "
              f"dt={d.timestep:.3g}s steps={d.steps.end:<8d} {state}")
    if args.check and not args.dry_run:
        from slitflow.prepare.check import check_case

        failed = 0
        for cf in result.cases:
            res = check_case(out / cf.case_id, steps=args.check_steps)
            print(f"  check {cf.case_id:24s} {'ok' if res.ok else 'FAILED: ' + res.error}")
            failed += not res.ok
        if failed:
            print(f"{failed} deck(s) failed the LIGGGHTS check")
            return 1
    return 0
