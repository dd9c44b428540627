"""Every exception class slitflow defines derives from SlitflowError, so the CLI's one handler
(one line per problem, exit code 2) covers them all."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import slitflow
from slitflow.errors import SlitflowError


def _modules():
    for info in pkgutil.walk_packages(slitflow.__path__, "slitflow."):
        if info.name.endswith("__main__"):
            continue
        yield importlib.import_module(info.name)


def test_every_slitflow_exception_derives_from_the_base():
    defined = {}
    for module in _modules():
        for name, obj in vars(module).items():
            if (inspect.isclass(obj) and issubclass(obj, BaseException)
                    and obj.__module__ == module.__name__):
                defined[f"{module.__name__}.{name}"] = obj
    assert len(defined) >= 8, defined
    strays = sorted(name for name, cls in defined.items() if not issubclass(cls, SlitflowError))
    assert strays == [], f"exception classes outside SlitflowError: {strays}"


def test_a_study_error_prints_one_line_per_problem(tmp_path, capsys):
    from slitflow.cli import main

    bad = tmp_path / "study.toml"
    bad.write_text('preset = "smoke"\n[sweep]\nslopes = [95.0]\nslit_over_r = [-1.0]\n')
    assert main(["prepare", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) >= 2 and all(line.startswith("error: ") for line in err)
    assert not (tmp_path / "out").exists()
