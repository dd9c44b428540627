"""``slitflow archive DIR --refresh-hashes``: renew the input hashes an archive holds.

Archives written before the decks were hashed normalized (:mod:`slitflow.prepare.fingerprint`)
hold the earlier byte hash of each case's inputs. For a case whose stored hash equals the byte
hash of what ``prepare`` renders now from the archive's study file, the inputs are proven the
same byte for byte; its case file then gets the new-form hash and the rendered deck texts
(``/inputs``), and ``archive.json`` and ``study.json`` the new hash. A case already in the new
form only gets the deck texts if it lacks them. A case that matches neither (stale) is left as
it is: it ran with other inputs, and ``run --archive`` runs it again.

Idempotent, under the archive's lock (:func:`slitflow.archive.write.archive_lock`), every file
replaced atomically; the study is rendered before the lock is taken (it takes a while for a
full study), so a runner archiving into DIR is not held up.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import h5py

from slitflow.archive.current import check_archive, render_file, study_file
from slitflow.archive.inputs import put_decks, read_decks
from slitflow.archive.layout import INDEX
from slitflow.archive.read import case_path, read_index
from slitflow.archive.write import archive_lock, utc_now
from slitflow.atomic import atomic_write, atomic_write_text
from slitflow.folders import STUDY_FILES, FolderError, read_json_object
from slitflow.prepare.fingerprint import DECKS


@dataclass
class RefreshSummary:
    """Case ids per outcome of :func:`refresh_hashes`."""

    study: Path
    refreshed: list[str] = field(default_factory=list)
    current: list[str] = field(default_factory=list)
    stale: list[str] = field(default_factory=list)
    other: dict[str, str] = field(default_factory=dict)  # id -> why it was not checked


def _rewrite(path: Path, new_hash: str, decks: dict[str, bytes]) -> None:
    def write(tmp: Path) -> None:
        shutil.copyfile(path, tmp)
        with h5py.File(tmp, "r+") as h5:
            h5.attrs["input_hash"] = new_hash
            put_decks(h5, decks)
    atomic_write(path, write)


def _renew_manifest(root: Path, hashes: dict[str, str]) -> None:
    """The new hashes in the archive's study.json (its entries name the cases' inputs)."""
    path = root / STUDY_FILES["study_json"]
    try:
        study = read_json_object(path, "study.json")
    except FolderError:
        return
    cases = study.get("cases")
    if not isinstance(cases, list):
        return
    changed = False
    for c in cases:
        if isinstance(c, dict) and c.get("id") in hashes and c.get("input_hash") != hashes[c["id"]]:
            c["input_hash"] = hashes[c["id"]]
            changed = True
    if changed:
        atomic_write_text(path, json.dumps(study, indent=2) + "\n")


def refresh_hashes(root: str | Path, study: str | Path | None = None) -> RefreshSummary:
    """Renew the input hashes and deck texts of the archive ``root`` against the cases its
    study file (``study``, else ``root/study.toml``) renders now."""
    root = Path(root)
    read_index(root)  # a foreign folder or a damaged index: one line, before the rendering
    path = study_file(root, study)
    rendered = render_file(path)
    summary = RefreshSummary(path)
    with archive_lock(root):
        idx = read_index(root)
        renewed: dict[str, str] = {}
        for chk in check_archive(root, rendered):
            if chk.form == "stale":
                summary.stale.append(chk.id)
                continue
            if chk.form not in ("current", "legacy"):
                summary.other[chk.id] = chk.problem or "not a case of the study file"
                continue
            target = case_path(root, chk.id)
            new_hash = chk.rendered.manifest["input_hash"]
            have = read_decks(target)
            decks = {name: chk.rendered.files[name] for name in DECKS
                     if name in chk.rendered.files}
            if chk.form == "current" and all(have.get(k) is not None for k in decks):
                summary.current.append(chk.id)
                continue
            _rewrite(target, new_hash, decks)
            renewed[chk.id] = new_hash
            entry = idx["cases"][chk.id]
            entry["input_hash"] = new_hash
            entry["bytes"] = target.stat().st_size
            idx["updated"] = utc_now()
            atomic_write_text(root / INDEX, json.dumps(idx, indent=2) + "\n")
            summary.refreshed.append(chk.id)
        _renew_manifest(root, renewed)
    return summary
