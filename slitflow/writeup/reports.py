"""The committed report folders under ``docs/reproduction``, each with the one
``slitflow report`` command that makes it, so that they are remade the same way every time.

``python -m slitflow.writeup --reports`` (``make reports``) runs them in this order (the design
reports pool the replicate archives, the baselines read the paper archive) and then the
write-ups are rendered from what they wrote.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from slitflow.errors import SlitflowError

R = "docs/reproduction"
_POOL = [arg for name in ("replicates", "design_reps_a", "design_reps_b", "design_reps_c")
         for arg in ("--pool", f"{R}/{name}")]

#: report folder -> the arguments of ``slitflow report`` that make it
REPORTS: dict[str, list[str]] = {
    "paper": [f"{R}/paper"],
    "replicates": [f"{R}/replicates", "--pool", f"{R}/paper"],
    "packing_settled": [f"{R}/packing_settled", "--baseline", f"{R}/paper"],
    "packing_settled20": [f"{R}/packing_settled20", "--baseline", f"{R}/paper"],
    "packing_seed2": [f"{R}/packing_seed2", "--baseline", f"{R}/paper"],
    "multislit_sp05": [f"{R}/multislit_sp05", "--baseline", f"{R}/paper"],
    "multislit_sp10": [f"{R}/multislit_sp10", "--baseline", f"{R}/paper"],
    "graded40": [f"{R}/graded40"],
    "fields40": [f"{R}/fields40"],
    "fields_graded40": [f"{R}/fields_graded40"],
    "design_flow": [f"{R}/design_flow"],
    "design_volume": [f"{R}/design_volume"],
    "design_stiff": [f"{R}/design_stiff"],
    "design_flow_reps": [f"{R}/design_flow_reps"],
    "design_flow_reps5": [f"{R}/design_flow_reps5"],
    "mono40_settled": [f"{R}/mono40_settled"],
    "design": [f"{R}/paper", *_POOL, "--out", f"{R}/design", "--no-pictures",
               "--covariate-slopes", "30", "40"],
    "design_retained50": [f"{R}/paper", *_POOL, "--out", f"{R}/design_retained50",
                          "--no-pictures", "--clog-min-retained", "0.5",
                          "--covariate-slopes", "30", "40"],
}


def remake_reports(root: Path, only: list[str] | None = None) -> list[str]:
    """Run the command of each committed report folder (``only``: those named) in ``root``;
    returns the folders remade. A folder whose archive is missing is an error naming it."""
    names = list(REPORTS) if not only else only
    unknown = [n for n in names if n not in REPORTS]
    if unknown:
        raise SlitflowError(f"--reports: unknown report folder {unknown[0]!r}; known: "
                            + ", ".join(REPORTS))
    for name in names:
        args = REPORTS[name]
        if not (root / args[0] / "archive.json").is_file():
            raise SlitflowError(f"{root / args[0]}: no archive to report for {name}")
        res = subprocess.run([sys.executable, "-m", "slitflow.cli", "report", *args],
                             cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True)
        if res.returncode != 0:
            last = (res.stderr.strip().splitlines() or ["(no message)"])[-1]
            raise SlitflowError(f"slitflow report for {name} failed: {last}")
        print(f"remade {R}/{name}")
    return names
