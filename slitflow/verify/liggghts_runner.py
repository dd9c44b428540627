"""Render a :class:`~slitflow.verify.scenario.Scenario` into a LIGGGHTS deck and run it.

The deck (``templates/verify/benchmark.j2``) starts with the header every slitflow deck shares
(``templates/partials/header.j2``) and includes ``templates/partials/contact.j2``, the partial
every study deck uses, with :func:`slitflow.prepare.contact.contact_settings` output, so the law
verified is the law the studies run. LIGGGHTS is started by :func:`slitflow.liggghts.run`, like
every other run. The trajectory comes back from a full-precision ``dump custom`` (``%.17g``),
read with :func:`slitflow.io.read_frames`; with a floor, a second dump carries the floor's force
on each sphere (``store_force yes``, the per-atom property ``force_floor``) as ``fwall``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from slitflow import liggghts
from slitflow.atomic import atomic_write_text
from slitflow.io import read_frames
from slitflow.liggghts import LiggghtsError
from slitflow.prepare.deck import render, trusted
from slitflow.verify.scenario import Scenario

DECK = "in.deck"
DUMP = "traj.dump"
WALLDUMP = "wall.dump"
#: Columns of the trajectory dump after ``id``, in the deck's order, by the key they come back as.
TRAJECTORY = {"x": ("x", "y", "z"), "v": ("vx", "vy", "vz"), "f": ("fx", "fy", "fz"),
              "omega": ("omegax", "omegay", "omegaz"), "torque": ("tqx", "tqy", "tqz")}
FLOOR_FORCE = ("f_force_floor[1]", "f_force_floor[2]", "f_force_floor[3]")
TIMEOUT = 600.0  # seconds one scenario may take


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


def _dump_table(path: Path, natoms: int, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Timesteps and a (frames, natoms, len(names)) array of a ``dump custom``, rows by id."""
    frames = read_frames(path, threads=1)
    if not frames:
        raise LiggghtsError(f"{path}: no frames")
    if any(fr.natoms != natoms for fr in frames):
        raise LiggghtsError(f"{path}: a frame does not hold all {natoms} spheres")
    steps = np.array([fr.timestep for fr in frames], dtype=np.int64)
    data = np.stack([fr.stack(*names)[np.argsort(fr["id"], kind="stable")] for fr in frames])
    return steps, data.reshape(len(frames), natoms, len(names))


def read_dump(path: Path, natoms: int) -> dict[str, np.ndarray]:
    """The trajectory dump: ``step`` and, per key of :data:`TRAJECTORY`, (frames, natoms, 3)."""
    names = tuple(n for cols in TRAJECTORY.values() for n in cols)
    steps, data = _dump_table(path, natoms, names)
    out = {"step": steps}
    for k, key in enumerate(TRAJECTORY):
        out[key] = data[:, :, 3 * k:3 * k + 3]
    return out


def run_liggghts(scn: Scenario, workdir: Path) -> dict[str, np.ndarray]:
    """Run ``scn`` with the LIGGGHTS binary in ``workdir``; return its frames."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(workdir / DECK, deck_text(scn))
    dump, walldump = workdir / DUMP, workdir / WALLDUMP
    for old in (dump, walldump):
        if old.exists():
            old.unlink()
    try:
        liggghts.run(DECK, workdir, timeout=TIMEOUT)
    except LiggghtsError as exc:
        raise LiggghtsError(f"{scn.name}: {exc}") from None
    if not dump.exists():
        raise LiggghtsError(f"{scn.name}: LIGGGHTS wrote no {DUMP} in {workdir}")
    res = read_dump(dump, len(scn.atoms))
    res["t"] = res["step"] * scn.dt
    if scn.floor:
        steps, fw = _dump_table(walldump, len(scn.atoms), FLOOR_FORCE)
        if steps.tolist() != res["step"].tolist():
            raise LiggghtsError(f"{scn.name}: wall dump frames differ from the trajectory's")
        res["fwall"] = fw
    return res
