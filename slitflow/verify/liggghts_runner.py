"""Render a :class:`~slitflow.verify.scenario.Scenario` into a LIGGGHTS deck and run it.

The deck (``templates/verify/benchmark.j2``) includes ``templates/partials/contact.j2``, the
partial every study deck uses, with :func:`slitflow.prepare.contact.contact_settings` output, so the
law verified is the law the studies run. The trajectory comes back from a full-precision
``dump custom`` (``%.17g``); with a floor, a second dump carries the floor's force on each sphere
(``store_force yes``, the per-atom property ``force_floor``) as ``fwall``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from slitflow.errors import SlitflowError
from slitflow.prepare.deck import render, trusted
from slitflow.verify.scenario import Scenario

LIGGGHTS = os.environ.get("SLITFLOW_LIGGGHTS", "liggghts")
DUMP = "traj.dump"
WALLDUMP = "wall.dump"


class LiggghtsError(SlitflowError, RuntimeError):
    """LIGGGHTS failed; the message carries the tail of its output."""


def liggghts_available() -> bool:
    return shutil.which(LIGGGHTS) is not None


def deck_text(scn: Scenario) -> str:
    s = scn.settings
    context = {
        "name": "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in scn.name),
        "box": list(scn.box),
        "skin": scn.neighbor_skin,
        "contact": {"models": trusted(s.models), "keywords": trusted(s.keywords),
                    "properties": s.properties},
        "dt": scn.dt,
        "floor": scn.floor,
        "atoms": [{"x": list(a.x), "v": list(a.v), "omega": list(a.omega),
                   "diameter": a.diameter, "density": a.density} for a in scn.atoms],
        "gravity": float(scn.gravity),
        "every": scn.every,
        "dumpfile": DUMP,
        "walldump": WALLDUMP,
        "steps": scn.steps,
    }
    return render("verify/benchmark.j2", context)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _dump_table(path: Path, natoms: int, ncols: int) -> tuple[list[int], np.ndarray]:
    """Timesteps and a (frames, natoms, ncols) array of a ``dump custom`` sorted by id."""
    steps, rows = [], []
    with open(path) as fh:
        lines = fh.read().split("\n")
    k = 0
    n = len(lines)
    while k < n:
        if lines[k].startswith("ITEM: TIMESTEP"):
            steps.append(int(lines[k + 1]))
            k += 2
        elif lines[k].startswith("ITEM: ATOMS"):
            rows.extend(lines[k + 1:k + 1 + natoms])
            k += 1 + natoms
        else:
            k += 1
    return steps, np.array(" ".join(rows).split(), float).reshape(len(steps), natoms, ncols)


def read_dump(path: Path, natoms: int) -> dict[str, np.ndarray]:
    """Parse a ``dump custom`` of id x y z vx vy vz fx fy fz omegax.. tqx.. (sorted by id)."""
    steps, data = _dump_table(path, natoms, 16)
    return {
        "step": np.asarray(steps),
        "x": data[:, :, 1:4],
        "v": data[:, :, 4:7],
        "f": data[:, :, 7:10],
        "omega": data[:, :, 10:13],
        "torque": data[:, :, 13:16],
    }


def run_liggghts(scn: Scenario, workdir: Path) -> dict[str, np.ndarray]:
    """Run ``scn`` with the LIGGGHTS binary in ``workdir``; return its frames."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    deck = workdir / "in.deck"
    _write_atomic(deck, deck_text(scn))
    dump, walldump = workdir / DUMP, workdir / WALLDUMP
    for old in (dump, walldump):
        if old.exists():
            old.unlink()
    # stdbuf -o0: LIGGGHTS' error messages can otherwise be lost in its stdout buffer
    cmd = ["stdbuf", "-o0", LIGGGHTS, "-in", deck.name, "-log", "log.liggghts"]
    if shutil.which("stdbuf") is None:
        cmd = cmd[2:]
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=600)
    out = proc.stdout + proc.stderr
    if proc.returncode != 0 or "ERROR" in out or not dump.exists():
        tail = "\n".join(out.strip().splitlines()[-15:])
        raise LiggghtsError(f"LIGGGHTS failed on {scn.name} (rc={proc.returncode}):\n{tail}")
    res = read_dump(dump, len(scn.atoms))
    res["t"] = res["step"] * scn.dt
    if scn.floor:
        steps, fw = _dump_table(walldump, len(scn.atoms), 4)
        if list(steps) != res["step"].tolist():
            raise LiggghtsError(f"{scn.name}: wall dump frames differ from the trajectory's")
        res["fwall"] = fw[:, :, 1:4]
    return res
