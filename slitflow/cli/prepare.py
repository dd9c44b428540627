"""``slitflow prepare``: study file or preset -> study folder of ready-to-run cases."""

from __future__ import annotations

import argparse
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.folders.derived import Derived
from slitflow.study.load import StudyError, list_presets, load_study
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


def _outlet(manifest: dict) -> str:
    """A case's outlet in words: no barrier, closed, its declared openings, or its slits'
    width."""
    b, c = Derived.of(manifest).barrier, manifest["case"]
    if c.get("free_field"):
        return "no barrier"
    if b.shut_openings or c["closed"]:
        return "closed"
    if b.openings:
        n = len(b.openings)
        return f"{n} opening{'s' if n > 1 else ''}"
    n = int(b.slit_count)
    return f"{n} x S={c['slit_width']:.4g} m" if n > 1 else f"S={c['slit_width']:.4g} m"


def case_table(manifests: list[dict], states: list[str]) -> list[str]:
    """One aligned line per case: id, slope, outlet, released grains and mass (and the fixed
    grains of a rough bed), timestep, steps and what prepare did with it."""
    rows = []
    for m, state in zip(manifests, states, strict=True):
        d = Derived.of(m)
        count = (d.grading.count if d.grading is not None
                 else m["parameters"]["particles"]["count"])
        if d.inflow is not None:
            count = f"inflow of {d.inflow['expected_count']}"
        grains = f"{count} grains" + (f" + {d.bed.count} bed" if d.bed is not None else "")
        rows.append([m["id"], f"θ={m['case']['slope']:g}", _outlet(m), grains,
                     f"{d.released_mass:.4g} kg", f"dt={d.timestep:.3g} s",
                     f"{d.steps.end} steps", state])
    if not rows:
        return []
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    right = {3, 4, 6}  # numbers right-aligned
    return ["  ".join(v.rjust(w) if k in right else v.ljust(w)
                      for k, (v, w) in enumerate(zip(r, widths, strict=True))).rstrip()
            for r in rows]


def _named(exc: SlitflowError, source: str) -> SlitflowError:
    """The error of a case's inputs (a mesh the study names, a size class that drew no grain)
    as a line that names the study file first, like the errors found while loading it."""
    if isinstance(exc, StudyError):
        return exc if exc.source != "study" else StudyError(exc.problems, source)
    return type(exc)(f"{source}: {exc}")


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
    from slitflow.prepare.user_mesh import BarrierMeshError

    out = args.out or Path("runs") / study["study"]["name"]
    try:
        result = prepare(study, out, force=args.force, dry_run=args.dry_run)
    except (StudyError, BarrierMeshError) as exc:
        raise _named(exc, str(args.study) if args.study else f"preset {args.preset}") from None
    verb = "would write" if args.dry_run else "wrote"
    print(f"study {study['study']['name']!r}: {len(result.cases)} cases in {out}")
    states = ["unchanged" if cf.case_id in result.unchanged else
              "replaced" if cf.case_id in result.replaced else verb for cf in result.cases]
    for line in case_table([cf.manifest for cf in result.cases], states):
        print("  " + line)
    if args.check and not args.dry_run:
        from slitflow.prepare.check import check_case

        failed = 0
        width = max(len(cf.case_id) for cf in result.cases)
        for cf in result.cases:
            res = check_case(out / cf.case_id, steps=args.check_steps)
            print(f"  check {cf.case_id:{width}s} {'ok' if res.ok else 'FAILED: ' + res.error}")
            failed += not res.ok
        if failed:
            print(f"{failed} deck(s) failed the LIGGGHTS check")
            return 1
    return 0
