"""Graded debris: the restitution of every pair of size classes, measured in LIGGGHTS.

A graded study's decks carry one damping per type pair (``prepare.contact``, solved by
``prepare.damping`` for the pair's effective mass at the case's timestep). Here real LIGGGHTS
runs head-on impacts of the smallest-smallest, smallest-largest, largest-wall and
smallest-wall pairs at the default timestep (t_c,min / 35), one impact per onset phase; the
phase-mean restitution must be the input within 1 %, and each impact must be what the
reference kernel integrates on its own (``kernel.restitution``, which imports nothing from
``prepare``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from slitflow import liggghts
from slitflow.kernel.laws import law_from_settings
from slitflow.kernel.restitution import impact_restitution
from slitflow.prepare import deck
from slitflow.prepare.barrier import Barrier
from slitflow.prepare.context import render_context
from slitflow.study.derive import timestep
from slitflow.study.load import resolve
from slitflow.study.sweep import expand

ROOT = Path(__file__).resolve().parent.parent
DECKS = Path(__file__).parent / "decks"
PHASES = 16
SPEED = 0.5

GRADED = """
[particles]
packing = "settled"
distribution = "lognormal"
d50 = 0.1
spread = 0.4
d_min = 0.0577
d_max = 0.1732
[sweep]
slopes = [40.0]
slit_width = [0.5]
"""


def _graded_case(text: str = GRADED) -> dict:
    return expand(resolve(text))[1]


def liggghts_impacts(tmp_path: Path, case: dict, t1: int, t2: int | None) -> np.ndarray:
    """Restitution per onset phase of head-on impacts of class ``t1`` on class ``t2`` (1-based
    atom types; None: on a plane) in LIGGGHTS, with the case's contact tables and timestep."""
    dt, _ = timestep(case)
    ctx = render_context(case, dt, Barrier(x=1.0, width=1.0, height=1.0), False)
    settings = ctx["settings"]
    sizes = [p["diameters"][0] for p in settings.derived["pairs"] if p["types"][0] ==
             p["types"][1]]
    d1 = sizes[t1 - 1]
    d2 = None if t2 is None else sizes[t2 - 1]
    phi = (np.arange(PHASES) + 0.5) / PHASES
    steps_before = 5
    if d2 is None:
        closing = SPEED
        gap = (steps_before + 1.0 - phi) * closing * dt
        y = np.arange(PHASES) * 10.0 * d1
        first = np.column_stack([np.zeros(PHASES), y, 0.5 * d1 + gap])
        second = np.zeros((0, 3))
        v1, v2 = (0.0, 0.0, -SPEED), (0.0, 0.0, 0.0)
        span = y[-1] + d1
    else:
        closing = 2.0 * SPEED
        gap = (steps_before + 1.0 - phi) * closing * dt
        y = np.arange(PHASES) * 10.0 * (d1 + d2)
        first = np.column_stack([np.zeros(PHASES), y, np.full(PHASES, 1.0)])
        second = first + np.array([0.5 * (d1 + d2), 0.0, 0.0]) + gap[:, None] * [1, 0, 0]
        v1, v2 = (SPEED, 0.0, 0.0), (-SPEED, 0.0, 0.0)
        span = y[-1] + d1 + d2
    tc = max(p["contact_time"] for p in settings.derived["pairs"])
    steps = steps_before + 3 * int(tc / dt)
    text = deck.render("impacts.j2", {
        "contact": ctx["contact"], "wall_type": ctx["wall_type"], "dt": dt, "skin": 0.05,
        "box": [-1.0, 1.0, -1.0, float(span) + 1.0, -0.5, 2.0],
        "first": first.tolist(), "second": second.tolist(), "type1": t1, "type2": t2 or 1,
        "d1": d1, "d2": d2 or d1, "density": case["particles"]["density"],
        "v1": list(v1), "v2": list(v2), "wall": d2 is None, "steps": steps,
        "spectator": [0.5, float(span) + 0.5, 1.5],
    }, extra=(DECKS,))
    (tmp_path / "in.impacts").write_text(text)
    liggghts.run("in.impacts", tmp_path, log="log.impacts", output="out.impacts", timeout=120)
    rows = (tmp_path / "final.dump").read_text().splitlines()
    last = max(i for i, line in enumerate(rows) if line.startswith("ITEM: TIMESTEP"))
    data = np.loadtxt(rows[last + 9:], ndmin=2)[:-1]  # id type vx vy vz radius mass
    assert set(data[:PHASES, 1].astype(int)) == {t1}
    if d2 is None:
        return -data[:, 4] / -SPEED
    return (data[PHASES:, 2] - data[:PHASES, 2]) / (2.0 * SPEED)


def _kernel(case: dict, t1: int, t2: int | None) -> np.ndarray:
    dt, _ = timestep(case)
    ctx = render_context(case, dt, Barrier(x=1.0, width=1.0, height=1.0), False)
    s = ctx["settings"]
    k = ctx["wall_type"] - 1
    sizes = [p["diameters"][0] for p in s.derived["pairs"] if p["types"][0] == p["types"][1]]
    law = law_from_settings(s, (t1, k + 1 if t2 is None else t2))
    return impact_restitution(law, sizes[t1 - 1], None if t2 is None else sizes[t2 - 1],
                              case["particles"]["density"], dt, phases=PHASES, speed=SPEED)


def _pairs(k: int) -> dict[str, tuple[int, int | None]]:
    return {"smallest-smallest": (1, 1), "smallest-largest": (1, k),
            "largest-wall": (k, None), "smallest-wall": (1, None)}


@pytest.mark.liggghts
@pytest.mark.parametrize("pair", list(_pairs(8)))
def test_every_size_pair_has_the_input_restitution_at_the_default_timestep(
        tmp_path, has_liggghts, pair):
    case = _graded_case()
    t1, t2 = _pairs(case["particles"]["size_classes"])[pair]
    e_in = case["contact"]["restitution_wall" if t2 is None else "restitution"]
    e = liggghts_impacts(tmp_path, case, t1, t2)
    kernel = _kernel(case, t1, t2)
    print(f"{pair}: LIGGGHTS mean {e.mean():.5f} ({e.mean() / e_in - 1:+.3%}), phases "
          f"{e.min():.4f}..{e.max():.4f}; kernel mean {kernel.mean():.5f}")
    assert e.mean() == pytest.approx(e_in, rel=0.01)
    np.testing.assert_allclose(e, kernel, rtol=1e-5, atol=1e-8)


@pytest.mark.liggghts
def test_without_the_correction_the_smallest_pair_misses_the_input(tmp_path, has_liggghts):
    """The check above can fail: with the closed-form damping (no discrete correction) the
    smallest-smallest pair's restitution is off by more than 1 % at t_c / 35."""
    case = _graded_case(GRADED + "[run]\nrestitution_correction = false\n")
    e = liggghts_impacts(tmp_path, case, 1, 1)
    assert abs(e.mean() / case["contact"]["restitution"] - 1.0) > 0.01


def _imports(package: str) -> set[str]:
    """Every slitflow module the modules of ``package`` import (absolute imports)."""
    out = set()
    for path in (ROOT / "slitflow" / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                out.add(node.module)
                out.update(f"{node.module}.{a.name}" for a in node.names)
            elif isinstance(node, ast.Import):
                out.update(a.name for a in node.names)
    return {m for m in out if m.startswith("slitflow")}


def test_the_kernel_and_prepare_do_not_import_each_other():
    """The reference kernel checks what prepare renders, so neither may use the other's code:
    a bug shared by both would pass ``slitflow verify``."""
    kernel, prepare = _imports("kernel"), _imports("prepare")
    assert not {m for m in kernel if m.startswith("slitflow.prepare")}, kernel
    assert not {m for m in prepare if m.startswith("slitflow.kernel")}, prepare
    # nor through a module they share: what the kernel imports outside itself imports neither
    for mod in {m for m in kernel if not m.startswith("slitflow.kernel")}:
        path = ROOT / (mod.replace(".", "/") + ".py")
        if path.exists():
            text = path.read_text()
            assert "slitflow.prepare" not in text and "slitflow.kernel" not in text, mod
