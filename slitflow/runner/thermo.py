"""LIGGGHTS' thermo lines as the progress of a running case.

The deck prints ``thermo_style custom step time atoms ...`` every ``output.thermo_interval``;
the runner feeds each line LIGGGHTS prints to :class:`Thermo`, which keeps the step reached,
the atoms, the grains' kinetic energy and the rate, for ``status.json`` and the live display.
"""

from __future__ import annotations

import time

__all__ = ["Thermo"]


class Thermo:
    """Parses LIGGGHTS thermo lines (``thermo_style custom step time atoms ...``) into progress:
    step reached, atoms, kinetic energy, steps per second over this attempt."""

    def __init__(self, start_step: int, target: int, dt: float):
        self.cols: list[str] | None = None
        self.start_step, self.target, self.dt = start_step, target, dt
        self.t0 = time.monotonic()
        self.step, self.atoms, self.ke = start_step, None, None
        self.rate = 0.0

    def feed(self, line: str) -> bool:
        parts = line.split()
        if not parts:
            return False
        if parts[0] == "Step":
            self.cols = [p.lower() for p in parts]
            return False
        if self.cols is None or len(parts) != len(self.cols):
            if not parts[0].isdigit():
                self.cols = None if parts[0] in ("Loop", "ERROR") else self.cols
            return False
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            self.cols = None
            return False
        row = dict(zip(self.cols, vals, strict=True))
        self.step = int(row.get("step", self.step))
        self.atoms = int(row["atoms"]) if "atoms" in row else self.atoms
        for key in ("ke_grain", "c_ke_grains"):
            if key in row:
                self.ke = row[key]
        elapsed = time.monotonic() - self.t0
        if elapsed > 0 and self.step > self.start_step:
            self.rate = (self.step - self.start_step) / elapsed
        return True

    def snapshot(self) -> dict:
        left = max(0, self.target - self.step)
        return {"step": self.step, "target_step": self.target, "sim_time": self.step * self.dt,
                "target_time": self.target * self.dt, "atoms": self.atoms, "ke": self.ke,
                "steps_per_s": self.rate, "eta_s": (left / self.rate) if self.rate else None}
