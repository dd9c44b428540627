"""``slitflow archive runs/NAME --out DIR``: write or update an archive from a study folder.

Incremental: each case file records a fingerprint of its sources (size and mtime of case.json,
status.json, the series, passed, dump and barrier-load files, the LIGGGHTS log) and of the
table settings; a case whose fingerprint is unchanged is not rewritten. Merging: cases the
archive holds but the study folder does not (or holds only unfinished, with the same inputs)
are kept, so the results of several run folders of one study accumulate in one archive.

Atomic: every file is written to a temp name in its final folder and moved into place with
:func:`os.replace`; ``archive.json`` is rewritten after each case, so an interrupted archive is a
consistent, smaller archive. Serial: an update holds ``.slitflow-archive.lock`` in the archive
folder (``fcntl.flock``, released by the kernel if the process dies), so runners of several
study folders can archive into one archive at the same time without losing an index entry.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from slitflow import __version__
from slitflow.archive.inputs import case_decks
from slitflow.archive.layout import (
    CASES,
    FORMAT,
    INDEX,
    PRECISIONS,
    VERSION,
    case_file,
    read_attrs,
    write_case_file,
)
from slitflow.archive.read import ArchiveError, read_index
from slitflow.atomic import atomic_write, atomic_write_text
from slitflow.folders import (
    CASE_FILES,
    STUDY_FILES,
    CaseFolder,
    FolderError,
    StudyFolder,
    load_manifest,
    read_json_object,
)
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.tables import (
    CaseReadError,
    CaseTables,
    read_case_folder,
    read_case_json,
    read_state,
    table_config,
)

#: Files of a case folder whose change means the archived copy is stale.
SOURCES = tuple(CASE_FILES[k] for k in ("case_json", "status", "liggghts_log", "out", "series",
                                         "passed_particles"))

#: The barrier-load output (``output.barrier_pressure``: contacts dumps and mesh VTK files),
#: part of the fingerprint because the archive keeps its load table.
LOAD_FILES = "post/barrier_*"

#: The lock file an archive update holds (not part of the archive's content).
LOCK = ".slitflow-archive.lock"


@contextmanager
def archive_lock(out: Path) -> Iterator[None]:
    """Wait for, then hold, the exclusive lock of the archive folder ``out`` (created)."""
    out.mkdir(parents=True, exist_ok=True)
    fd = os.open(out / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


@dataclass
class ArchiveSummary:
    """What :func:`archive_study` did, case by case (``written``/``unchanged``/``kept``/...)."""

    out: Path
    actions: dict[str, str] = field(default_factory=dict)
    sizes: dict[str, int] = field(default_factory=dict)


def utc_now() -> str:
    return datetime.now(UTC).replace(microsecond=0).isoformat()


def fingerprint(case_dir: Path, settings: dict, precision: str) -> dict:
    """Size and mtime of every source file, plus the settings the tables depend on."""
    files = {}
    paths = [case_dir / s for s in SOURCES] + CaseFolder(case_dir).dumps() \
        + sorted(case_dir.glob(LOAD_FILES))
    for p in paths:
        try:
            st = p.stat()
        except OSError:
            continue
        files[p.relative_to(case_dir).as_posix()] = [st.st_size, st.st_mtime_ns]
    return {"files": files, "settings": settings, "precision": precision, "version": VERSION}


def check_target(out: Path, study: dict, settings: dict) -> dict | None:
    """The index of the archive ``out`` (None if there is none yet) after checking that an
    update of it by ``study`` with table ``settings`` can go ahead: ``out`` is missing, empty,
    or an archive of this study made with the same settings."""
    if out.exists() and not out.is_dir():
        raise ArchiveError(f"{out}: exists and is not a folder")
    if not (out / INDEX).exists():
        if out.exists() and any(p.name != LOCK for p in out.iterdir()):
            raise ArchiveError(f"{out}: exists, is not empty and is not a slitflow archive "
                               f"(no {INDEX}); choose another --out")
        return None
    idx = read_index(out)
    if idx.get("study") != study.get("name"):
        raise ArchiveError(f"{out}: archive of study {idx.get('study')!r}, not "
                           f"{study.get('name')!r}")
    if idx.get("table_config") != settings:
        raise ArchiveError(f"{out}: archived with table settings {idx.get('table_config')}, "
                           f"not {settings}; archive into a new --out")
    return idx


def _prepare_out(out: Path, study: dict, settings: dict) -> dict:
    """The archive's index (a new one for an empty or missing folder); refuses a folder that
    is something else, another study, or was built with other table settings."""
    idx = check_target(out, study, settings)
    (out / CASES).mkdir(parents=True, exist_ok=True)
    if idx is None:
        return {"format": FORMAT, "version": VERSION, "study": study.get("name"),
                "table_config": settings, "cases": {}}
    return idx


def _merged_manifest(out: Path, study: dict) -> dict:
    """The study folder's study.json plus the archived cases it does not list."""
    merged = dict(study)
    try:
        old = read_json_object(out / STUDY_FILES["study_json"], "study.json").get("cases")
    except FolderError:
        old = None
    old = [c for c in old if isinstance(c, dict)] if isinstance(old, list) else []
    ids = {c["id"] for c in study["cases"]}
    merged["cases"] = list(study["cases"]) + [c for c in old if c.get("id") not in ids]
    return merged


def _decide(case_dir: Path, entry: dict, old: dict | None, fp: dict) -> str:
    """``write``, ``status`` (status only), ``unchanged``, ``keep``, ``keep-other`` (a done copy
    of other inputs) or ``skip:<reason>``."""
    try:
        read_case_json(case_dir)
    except CaseReadError as exc:
        return "keep" if old else f"skip:{exc}"
    state = read_state(case_dir)[0]
    same_inputs = old is not None and old.get("input_hash") == (entry.get("input_hash") or "")
    if old is not None and json.loads(old.get("fingerprint", "{}")) == fp:
        return "unchanged"
    if state == "done":
        return "write"
    if old is not None and old.get("state") == "done":
        # an unfinished run never replaces a finished result, even of other inputs: the
        # archive keeps it until a finished run of the new inputs replaces it
        return "keep" if same_inputs else "keep-other"
    if old is not None and same_inputs and old.get("state") == state == "pending":
        return "unchanged"  # nothing to record: the same case, still not started
    return "status"


def _status_only(case_dir: Path, settings: dict) -> CaseTables:
    state, reason, status, flag = read_state(case_dir)
    return CaseTables(read_case_json(case_dir), status, state, reason,
                      flags=[flag] if flag else [], config=settings)


def archive_study(study_dir: str | Path, out: str | Path, cfg: MetricsConfig = DEFAULT, *,
                  precision: str = "compact", progress=None,
                  only: Collection[str] | None = None) -> ArchiveSummary:
    """Archive (or update the archive of) every case of ``study_dir`` (or only the case ids
    ``only``) into ``out``, holding the archive's lock."""
    if precision not in PRECISIONS:
        raise ArchiveError(f"--precision {precision}: use one of {', '.join(PRECISIONS)}")
    study_dir, out = Path(study_dir), Path(out)
    study = load_manifest(study_dir)
    if out.resolve() == study_dir.resolve():
        raise ArchiveError(f"{out}: the archive must be another folder than the study")
    if not (out / LOCK).exists():
        # refuse a foreign folder before the lock file is put into it; a folder with the lock
        # file is an archive being made, checked under the lock
        check_target(out, study, table_config(cfg))
    with archive_lock(out):
        return _archive(study_dir, study, out, cfg, precision, progress, only)


def _archive(study_dir: Path, study: dict, out: Path, cfg: MetricsConfig, precision: str,
             progress, only: Collection[str] | None) -> ArchiveSummary:
    settings = table_config(cfg)
    idx = _prepare_out(out, study, settings)
    summary = ArchiveSummary(out)
    atomic_write_text(out / STUDY_FILES["study_json"],
                      json.dumps(_merged_manifest(out, study), indent=2) + "\n")
    if (study_dir / "study.toml").is_file():
        atomic_write(out / "study.toml",
                     lambda p: shutil.copyfile(study_dir / "study.toml", p))
    for entry in study["cases"]:
        cid = entry["id"]
        if only is not None and cid not in only:
            continue
        if progress:
            progress(cid)
        case_dir = StudyFolder(study_dir).folder(entry).path
        target = case_file(out, cid)
        try:
            old = read_attrs(target) if target.exists() else None
        except (OSError, ValueError):
            old = None  # a broken archived copy is replaced
        fp = fingerprint(case_dir, settings, precision)
        action = _decide(case_dir, entry, old, fp)
        if action in ("write", "status"):
            try:
                tables = (read_case_folder(case_dir, cfg) if action == "write"
                          else _status_only(case_dir, settings))
            except CaseReadError as exc:
                summary.actions[cid] = f"skipped: {exc}"
                continue
            # the run folder's name only: an archive is published, its writer's paths are not
            kw = dict(precision=precision, fingerprint=fp, input_hash=entry.get("input_hash"),
                      extra={"source": study_dir.resolve().name, "archived": utc_now()},
                      decks=case_decks(case_dir))
            atomic_write(target, lambda p, t=tables, kw=kw: write_case_file(p, t, **kw))
            idx["cases"][cid] = {"file": f"{CASES}/{cid}.h5", "state": tables.state,
                                 "reason": tables.reason,
                                 "input_hash": entry.get("input_hash") or "",
                                 "tables": action == "write", "archived": utc_now()}
            summary.actions[cid] = "written" if action == "write" else \
                f"status only ({tables.state})"
        elif action.startswith("skip:"):
            summary.actions[cid] = f"skipped: {action[5:]}"
            continue
        else:
            summary.actions[cid] = {"unchanged": "unchanged",
                                    "keep": "kept (archived copy is done)",
                                    "keep-other": "kept (archived copy is done, of other "
                                                  "inputs: run it again to replace it)"}[action]
        if target.exists():
            summary.sizes[cid] = target.stat().st_size
            idx["cases"].setdefault(cid, {"file": f"{CASES}/{cid}.h5"})["bytes"] = \
                summary.sizes[cid]
        idx.update(updated=utc_now(), slitflow_version=__version__)
        atomic_write_text(out / INDEX, json.dumps(idx, indent=2) + "\n")
    idx.update(updated=utc_now(), slitflow_version=__version__)
    atomic_write_text(out / INDEX, json.dumps(idx, indent=2) + "\n")
    _write_metrics(out, cfg)
    return summary


def _write_metrics(out: Path, cfg: MetricsConfig) -> None:
    """``metrics.csv`` of every case the archive now holds (what ``slitflow report DIR``
    writes too), so the table beside the case files never describes an older state of them,
    however many run folders and runners have updated the archive."""
    from slitflow.metrics.study import compute_study

    df, _ = compute_study(out, cfg)
    atomic_write_text(out / "metrics.csv", df.to_csv(index=False))
