"""No committed archive names a path of the machine that wrote it."""

from __future__ import annotations

import re
from pathlib import Path

import h5py

from slitflow.archive.portable import portable_source

ROOT = Path(__file__).resolve().parent.parent
MACHINE_PATH = re.compile(r"(^|[\"' =:])(/(home|work|root|tmp|mnt|scratch|Users|var)/|[A-Z]:\\)")


def _texts(h5: h5py.File):
    for key, value in h5.attrs.items():
        yield f"attribute {key}", value
    for name, obj in h5.items():
        for key, value in obj.attrs.items():
            yield f"{name} attribute {key}", value


def test_no_committed_case_file_names_a_machine_path():
    bad = []
    for path in sorted((ROOT / "docs" / "reproduction").glob("*/cases/*.h5")):
        with h5py.File(path, "r") as h5:
            for where, value in _texts(h5):
                text = value.decode() if isinstance(value, bytes) else str(value)
                if MACHINE_PATH.search(text):
                    bad.append(f"{path.relative_to(ROOT)}: {where}")
    assert not bad, f"{len(bad)} machine path(s): {bad[:5]}"


def test_no_committed_index_or_table_names_a_machine_path():
    bad = []
    for path in sorted((ROOT / "docs" / "reproduction").rglob("*")):
        if path.suffix in (".json", ".csv", ".md", ".toml") and path.is_file():
            if MACHINE_PATH.search(path.read_text(errors="replace")):
                bad.append(str(path.relative_to(ROOT)))
    assert not bad, bad


def test_portable_source_keeps_the_folder_name():
    assert portable_source("/work/main/runs/replicates") == "replicates"
    assert portable_source("C:\\runs\\paper") == "paper"
    assert portable_source("design_reps_a") == "design_reps_a"
