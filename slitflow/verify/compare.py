"""Verification rows, their pass/fail logic, and the ``verify.csv`` / ``verify.md`` writers.

Each :class:`Row` is one quantity of one benchmark with the analytical value, LIGGGHTS' value
and the kernel's. Two checks:

* *code vs code*: ``|kernel - liggghts| <= CROSS_TOLERANCE * scale`` (0.5 %, both implement the
  same law at the same time step);
* *code vs theory*: ``|code - theory| <= tolerance * scale`` for both codes, when the row has a
  finite ``tolerance`` (``nan`` marks a theory value shown for reference only; ``note`` says
  why it cannot be met).

``scale`` is ``|theory|`` unless the row gives one (for quantities whose theory is zero).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, fields
from pathlib import Path

from slitflow.atomic import atomic_write_text

CROSS_TOLERANCE = 0.005
THEORY_TOLERANCE = 0.01

COLUMNS = ("benchmark", "quantity", "unit", "theory", "liggghts", "kernel", "tolerance",
           "passed", "err_liggghts", "err_kernel", "err_kernel_liggghts", "tolerance_cross",
           "timestep", "note")


@dataclass
class Row:
    benchmark: str
    quantity: str
    unit: str
    theory: float
    liggghts: float
    kernel: float
    tolerance: float = THEORY_TOLERANCE
    timestep: float = math.nan
    note: str = ""
    scale: float | None = None
    tolerance_cross: float = CROSS_TOLERANCE

    def _scale(self) -> float:
        if self.scale is not None:
            return abs(self.scale)
        if self.theory and math.isfinite(self.theory):
            return abs(self.theory)
        return max(abs(self.liggghts), abs(self.kernel), 1e-300)

    def err(self, value: float, reference: float) -> float:
        return abs(value - reference) / self._scale()

    @property
    def err_liggghts(self) -> float:
        return self.err(self.liggghts, self.theory)

    @property
    def err_kernel(self) -> float:
        return self.err(self.kernel, self.theory)

    @property
    def err_kernel_liggghts(self) -> float:
        return self.err(self.kernel, self.liggghts)

    @property
    def passed(self) -> bool:
        values = (self.liggghts, self.kernel)
        if not all(math.isfinite(v) for v in values):
            return False
        ok = self.err_kernel_liggghts <= self.tolerance_cross
        if math.isfinite(self.tolerance):
            ok = ok and self.err_liggghts <= self.tolerance and self.err_kernel <= self.tolerance
        return ok

    def record(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "scale"}
        d.update(passed=self.passed, err_liggghts=self.err_liggghts, err_kernel=self.err_kernel,
                 err_kernel_liggghts=self.err_kernel_liggghts)
        return {k: d[k] for k in COLUMNS}


def to_csv(rows: list[Row]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        rec = r.record()
        for k, v in rec.items():
            if isinstance(v, float):
                rec[k] = repr(v)
        w.writerow(rec)
    return buf.getvalue()


def _g(x: float, digits: int = 6) -> str:
    if isinstance(x, float) and not math.isfinite(x):
        return "-"
    return f"{x:.{digits}g}"


def _pct(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{100 * x:.3f}%"


def to_markdown(rows: list[Row]) -> str:
    head = ("| benchmark | quantity | unit | theory | LIGGGHTS | kernel | err LIGGGHTS "
            "| err kernel "
            "| kernel vs LIGGGHTS | tolerance | dt [s] | pass | note |")
    lines = [head, "|" + "---|" * 13]
    for r in rows:
        tol = "ref. only" if not math.isfinite(r.tolerance) else _pct(r.tolerance)
        lines.append(
            f"| {r.benchmark} | {r.quantity} | {r.unit} | {_g(r.theory)} | {_g(r.liggghts)} "
            f"| {_g(r.kernel)} | {_pct(r.err_liggghts)} | {_pct(r.err_kernel)} "
            f"| {_pct(r.err_kernel_liggghts)} | {tol} / {_pct(r.tolerance_cross)} "
            f"| {_g(r.timestep, 3)} | {'yes' if r.passed else '**NO**'} | {r.note} |")
    n_fail = sum(not r.passed for r in rows)
    lines.append("")
    lines.append(f"{len(rows)} checks, {n_fail} failed. Tolerances: theory / kernel-vs-LIGGGHTS, "
                 "relative to |theory| (or to the stated scale when the theory is zero).")
    return "\n".join(lines) + "\n"


def write(rows: list[Row], out: Path) -> tuple[Path, Path]:
    out = Path(out)
    csv_path, md_path = out / "verify.csv", out / "verify.md"
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(csv_path, to_csv(rows))
    atomic_write_text(md_path, "# slitflow verify\n\n" + to_markdown(rows))
    return csv_path, md_path
