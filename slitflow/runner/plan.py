"""Which cases of a study a run takes on: selection by id and parameter, then the plan.

Both backends plan alike, so that ``slitflow run`` and ``slitflow run --backend slurm`` skip,
retry and refuse the same cases: done cases are skipped, ``failed`` ones only run again with
``--retry-failed``, and a case that may hold finished output without a readable status is never
overwritten unless ``--force``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import NamedTuple

from slitflow.errors import SlitflowError
from slitflow.folders import StudyFolder, rerun_refusal
from slitflow.runner.status import read_status

# --filter keys -> study.json case fields
ALIASES = {"theta": "slope", "sr": "slit_over_r", "s_r": "slit_over_r", "s": "slit_width",
           "rep": "replicate"}


class Plan(NamedTuple):
    """The cases to run (in study order) and the skipped ones with the reason."""

    todo: list[dict]
    skipped: list[tuple[dict, str]]


def _match(case: dict, key: str, want: str, fields: dict[str, str] | None = None) -> bool:
    """Whether ``case`` has ``want`` at ``key``: a case field (or its alias), a sweep axis by
    name (``friction``) or by dotted field (``contact.friction``, mapped by ``fields``)."""
    field = ALIASES.get(key.lower(), key)
    axes = case.get("axes") or {}
    field = (fields or {}).get(field, field)
    if field not in case or field == "axes":
        if field not in axes:
            names = sorted((set(case) - {"dir", "input_hash", "axes"}) | set(axes))
            raise SlitflowError(f"--filter {key}: unknown key; use one of "
                                f"{', '.join(names)} or theta, Sr")
        have = axes[field]
    else:
        have = case[field]
    if isinstance(have, bool):
        return str(have).lower() == want.lower() or want == str(int(have))
    if isinstance(have, int | float):
        try:
            return abs(float(have) - float(want)) <= 1e-9 * max(1.0, abs(float(have)))
        except ValueError:
            raise SlitflowError(f"--filter {key}={want}: not a number") from None
    return str(have) == want


def select_cases(study: dict, ids: list[str] | None, filters: list[str] | None) -> list[dict]:
    """The study's cases named by ``--case`` and matching every ``--filter``, in study order."""
    cases = study.get("cases", [])
    if ids:
        known = {c["id"] for c in cases}
        unknown = [i for i in ids if i not in known]
        if unknown:
            raise SlitflowError(f"--case {', '.join(unknown)}: no such case "
                                f"(known: {', '.join(sorted(known))})")
        cases = [c for c in cases if c["id"] in ids]
    fields = {a["field"]: a["name"] for a in study.get("axes", []) if isinstance(a, dict)}
    for f in filters or []:
        if "=" not in f:
            raise SlitflowError(f"--filter {f}: expected KEY=VALUE, e.g. theta=30")
        key, want = f.split("=", 1)
        cases = [c for c in cases if _match(c, key.strip(), want.strip(), fields)]
    return cases


def archived_cases(archive_dir: Path | None) -> dict[str, str]:
    """{case id: input hash} of the cases an archive (``slitflow archive``) holds as done."""
    if archive_dir is None:
        return {}
    from slitflow.archive.read import archived_done
    return archived_done(archive_dir)


def plan(study_dir: Path, cases: list[dict], retry_failed: bool, force: bool,
         archived: dict[str, str] | None = None) -> Plan:
    """Split ``cases`` into (to run, skipped with the reason). A case in ``archived`` (done in
    an archive, with the same input hash as here) is skipped as ``archived``, even with
    ``force``: its results exist; run it here without ``--archive`` to redo it. A case whose
    status is unreadable while its folder holds output is refused (skipped as ``unknown``)
    unless ``force``: it may be finished, and running it would overwrite that output."""
    todo, skipped = [], []
    archived = archived or {}
    for c in cases:
        if c["id"] in archived and archived[c["id"]] == (c.get("input_hash") or ""):
            skipped.append((c, "archived"))
            continue
        case_dir = StudyFolder(study_dir).folder(c).path
        why = rerun_refusal(case_dir, force)
        if why:
            print(f"refused: {why}", file=sys.stderr)
            skipped.append((c, "unknown"))
            continue
        st = read_status(case_dir)
        state = st["state"] if st else "pending"
        if force or state in ("pending", "running") or (state == "failed" and retry_failed):
            todo.append(c)
        else:
            skipped.append((c, state))
    return Plan(todo, skipped)
