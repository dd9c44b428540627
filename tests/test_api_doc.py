"""The examples of docs/api.md run as written: the first on a real LIGGGHTS run of the smoke
study, the second on the reproduction archives in the repository."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "api.md"


def _examples() -> list[str]:
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
    assert len(blocks) == 2, "docs/api.md should hold two python examples"
    return blocks


@pytest.mark.liggghts
def test_the_api_example_runs_on_a_run_study(smoke_ran, tmp_path, capsys):
    study = tmp_path / "smoke"
    shutil.copytree(smoke_ran, study)
    exec(compile(_examples()[0], str(DOC), "exec"), {"STUDY_DIR": str(study)})
    out = capsys.readouterr().out
    assert "theta40_Sr4" in out and "peak |F_x| [N]:" in out
    assert re.search(r"step \d+: \d+ grains, \d+ moving", out)
    assert "pct_not_retained" in out


def test_the_comparison_example_runs_on_the_archives(monkeypatch, capsys):
    from slitflow.metrics import compute_study

    monkeypatch.chdir(ROOT)
    exec(compile(_examples()[1], str(DOC), "exec"), {"compute_study": compute_study})
    out = capsys.readouterr().out
    assert "baseline_case" in out and "theta30_Sr6" in out


def test_every_name_in_the_api_table_exists():
    import importlib

    names = re.findall(r"`(slitflow(?:\.\w+)+)", DOC.read_text())
    assert len(names) >= 10
    for dotted in names:
        parts = dotted.split(".")
        for cut in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except ModuleNotFoundError:
                continue
            for attr in parts[cut:]:
                obj = getattr(obj, attr)
            break
        else:
            pytest.fail(f"{dotted} does not exist")
