"""The command line as a user meets it: version, help, presets, --show round trip."""

from __future__ import annotations

import tomllib

import pytest

from slitflow import __version__
from slitflow.cli import build_parser
from slitflow.study.load import load_study, resolve
from tests.conftest import slitflow_cli


def test_version():
    res = slitflow_cli("--version")
    assert res.returncode == 0
    assert res.stdout.strip() == f"slitflow {__version__}"


def subcommands() -> list[str]:
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return sorted(action.choices)


def test_prepare_is_a_subcommand():
    assert "prepare" in subcommands()


@pytest.mark.parametrize("command", subcommands())
def test_every_subcommand_has_help(command):
    res = slitflow_cli(command, "--help")
    assert res.returncode == 0, res.stderr
    assert f"usage: slitflow {command}" in res.stdout


def test_list_presets_names_the_three_presets():
    res = slitflow_cli("prepare", "--list-presets")
    assert res.returncode == 0
    names = [line.split()[0] for line in res.stdout.splitlines()]
    assert {"paper", "demo", "smoke"} <= set(names)


@pytest.mark.parametrize("preset", ["paper", "demo", "smoke"])
def test_show_prints_a_study_file_that_resolves_to_the_same_study(preset):
    res = slitflow_cli("prepare", "--show", "--preset", preset)
    assert res.returncode == 0, res.stderr
    tomllib.loads(res.stdout)  # valid TOML
    assert resolve(res.stdout) == load_study(preset=preset)


def test_no_arguments_is_a_usage_error(tmp_path):
    res = slitflow_cli("prepare", cwd=tmp_path)
    assert res.returncode == 2
    assert "give a study file or --preset" in res.stderr
    assert "Traceback" not in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_one_line_help_of_every_command_matches_its_module():
    """`slitflow --help` lists commands without importing them: their texts must not drift."""
    import argparse

    from slitflow.cli import COMMANDS

    parser = build_parser()  # every module loaded
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    real = {c.dest: c.help for c in action._choices_actions}
    for name, (_, help_text) in COMMANDS.items():
        if help_text is not None:
            assert real[name] == help_text, name


def test_help_and_version_do_not_import_heavy_modules():
    import subprocess
    import sys

    code = ("import sys; from slitflow.cli import build_parser; build_parser(['--help']); "
            "print(sorted(m for m in ('matplotlib', 'h5py', 'pandas', 'meshio') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
