"""A few steps of a case's deck in a scratch copy: does LIGGGHTS accept it as rendered?

Used by ``prepare --check`` and by the tests. The copy's deck differs from the case's only in
the value of ``end_step`` (and ``chunk``), so what is checked is the real deck.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from slitflow import liggghts
from slitflow.folders import CASE_FILES, OUTPUT_DIRS

_END = re.compile(r"^variable end_step\s+equal\s+\S+", re.MULTILINE)
_CHUNK = re.compile(r"^variable chunk\s+equal\s+\S+", re.MULTILINE)
_SETTLE = re.compile(r"^variable settle_(min|max)\s+equal\s+\S+", re.MULTILINE)
_SETTLE_LID = re.compile(r"^variable settle_lid\s+equal\s+\S+", re.MULTILINE)


@dataclass
class CheckResult:
    ok: bool
    error: str
    output: str
    workdir: Path | None = None


def shortened_deck(text: str, steps: int) -> str:
    """The deck with its end step set to ``steps``. A settle stage, if the deck has one, is cut
    to ``steps`` too, and its settled-height check is off (the grains have not settled yet):
    the check is whether LIGGGHTS accepts the deck, not the packing."""
    text = _END.sub(f"variable end_step     equal {steps}", text, count=1)
    text = _SETTLE.sub(lambda m: f"variable settle_{m.group(1)}   equal {steps}", text)
    text = _SETTLE_LID.sub("variable settle_lid   equal 1.0e30", text)
    return _CHUNK.sub(f"variable chunk        equal {max(1, steps // 2)}", text, count=1)


def check_case(case_dir: Path, steps: int = 50, keep: Path | None = None,
               timeout: float = 300.0) -> CheckResult:
    """Run ``steps`` steps of ``case_dir``'s deck in a scratch copy (or in ``keep``)."""
    work = Path(keep) if keep else Path(tempfile.mkdtemp(prefix="slitflow-check-"))
    try:
        if work.exists():
            shutil.rmtree(work)
        shutil.copytree(case_dir, work, ignore=shutil.ignore_patterns(*OUTPUT_DIRS))
        for sub in OUTPUT_DIRS:
            (work / sub).mkdir()
        deck = work / CASE_FILES["deck"]
        deck.write_text(shortened_deck(deck.read_text(), steps))
        try:
            out = liggghts.run(CASE_FILES["deck"], work, log=CASE_FILES["liggghts_log"],
                               timeout=timeout, output=CASE_FILES["out"])
        except liggghts.LiggghtsError as exc:
            out = liggghts.read_text(work / CASE_FILES["out"])
            return CheckResult(False, liggghts.first_error(out) or str(exc), out, work)
        if liggghts.halt_line(out) is None:
            return CheckResult(False, "the deck ended without its SLITFLOW_HALT line", out, work)
        return CheckResult(True, "", out, work)
    finally:
        if keep is None:
            shutil.rmtree(work, ignore_errors=True)
