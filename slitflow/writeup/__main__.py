"""``python -m slitflow.writeup [--check]``: write the write-ups, or check them."""

from __future__ import annotations

import argparse
import sys

from slitflow.errors import SlitflowError
from slitflow.writeup.build import check, write_all


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m slitflow.writeup",
                                 description="docs/reproduction.md and docs/design.md from "
                                             "the committed archives")
    ap.add_argument("--check", action="store_true",
                    help="write nothing; exit 1 and show the diff when a write-up is stale")
    ap.add_argument("--reports", nargs="*", metavar="NAME", default=None,
                    help="first remake the committed report folders (all, or those named) "
                         "with their own slitflow report command (slitflow/writeup/reports.py)")
    args = ap.parse_args(argv)
    try:
        if args.reports is not None:
            from slitflow.writeup.build import repository_root
            from slitflow.writeup.reports import remake_reports

            remake_reports(repository_root(), args.reports)
        if args.check:
            diffs = check()
            sys.stdout.write("".join(diffs))
            if diffs:
                print(f"{len(diffs)} write-up(s) differ from the archives: run `make docs`",
                      file=sys.stderr)
            return 1 if diffs else 0
        for path in write_all():
            print(f"wrote {path}")
        return 0
    except SlitflowError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
