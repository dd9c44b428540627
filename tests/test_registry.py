"""One registry for everything picked by name: run backends and verification benchmarks
register themselves as the formats do (``tests/test_formats.py``), once each, lazily."""

from __future__ import annotations

import subprocess
import sys

import pytest

from slitflow.registry import DuplicateNameError, Registry, UnknownNameError


def test_a_registry_imports_its_modules_on_first_use_only():
    code = ("import sys\n"
            "from slitflow.runner.backend import BACKENDS\n"
            "from slitflow.verify.suite import BENCHMARKS\n"
            "before = [m for m in ('slitflow.runner.local', 'slitflow.runner.slurm.backend',\n"
            "          'slitflow.verify.suite.spin') if m in sys.modules]\n"
            "print(before, BACKENDS.names(), 'spin' in BENCHMARKS)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[] ['local', 'slurm'] True"


def test_run_backends_register_once_and_cli_offers_them():
    from slitflow.runner.backend import BACKENDS, Backend, register_backend
    from slitflow.runner.local import LocalBackend

    assert BACKENDS["local"] is LocalBackend and issubclass(BACKENDS["slurm"], Backend)

    class Again(Backend):
        name = "local"

    with pytest.raises(DuplicateNameError, match="run backend 'local' is registered twice"):
        register_backend(Again)
    with pytest.raises(TypeError):
        register_backend(object)  # type: ignore[arg-type]
    with pytest.raises(UnknownNameError, match=r"unknown run backend 'pbs' \(known: local, "
                                               r"slurm\)"):
        BACKENDS["pbs"]


def test_a_benchmark_name_is_registered_once():
    from slitflow.verify.suite import BENCHMARKS, MODULES, register

    spin = BENCHMARKS["spin"]
    with pytest.raises(DuplicateNameError):
        register(spin)
    assert BENCHMARKS["spin"] is spin
    assert len(MODULES) == 8 and len(BENCHMARKS) == 9  # elastic registers two


def test_unknown_name_message_is_not_quoted():
    reg: Registry[int] = Registry("thing")
    reg.register("one", 1)
    with pytest.raises(UnknownNameError) as err:
        reg["two"]
    assert str(err.value) == "unknown thing 'two' (known: one)"
    with pytest.raises(ValueError):
        reg.register("", 0)
