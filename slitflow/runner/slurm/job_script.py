"""The bash job script of a submission, rendered from ``templates/slurm/job.sh.j2``.

One array task per line of ``cases_<n>.txt``: the task finds its case by
``$SLURM_ARRAY_TASK_ID`` and runs the per-case runner on it, so the script is the same whatever
the cases, and can be read and submitted again by hand.

It is rendered with the project's template environment (the same search path, strict undefined
names), but a job script is a bash program rather than a LIGGGHTS deck, so what may reach it
is checked the bash way: every ``{{ }}`` value is a number or went through one of the filters
here: ``sh`` (shell-quoted), ``sbatch`` (one ``#SBATCH`` line's text: no newline, no ``#``) or
``comment`` (one comment line's text). Anything else fails to render rather than reaching bash.
"""

from __future__ import annotations

import re
import shlex
import sys
from pathlib import Path
from typing import Any

import jinja2

from slitflow.errors import SlitflowError
from slitflow.prepare import deck
from slitflow.runner.slurm.records import SUBDIR
from slitflow.runner.status import now

TEMPLATE = "slurm/job.sh.j2"


class _ScriptText(str):
    """Text a filter of this module quoted or checked for the job script."""


def sh(value: Any) -> _ScriptText:
    """One shell word, quoted only where bash needs it (``shlex.quote``)."""
    return _ScriptText(shlex.quote(str(value)))


def sbatch(value: Any) -> _ScriptText:
    """Text of an ``#SBATCH`` line: sbatch reads the line to its end and stops at a ``#``."""
    text = str(value)
    if any(ch in text for ch in "\n\r#"):
        raise SlitflowError(f"{text!r}: an #SBATCH line cannot hold a newline or '#'")
    return _ScriptText(text)


def comment(value: Any) -> _ScriptText:
    """Text of a comment line: a newline would end the comment and start a command."""
    text = str(value)
    if "\n" in text or "\r" in text:
        raise SlitflowError(f"{text!r}: a job-script comment cannot hold a newline")
    return _ScriptText(text)


def _finalize(value: Any) -> Any:
    if isinstance(value, jinja2.Undefined):
        return str(value)  # StrictUndefined raises here, naming the missing variable
    if isinstance(value, _ScriptText):
        return str(value)
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    raise SlitflowError(f"job script value {value!r}: neither a whole number nor passed "
                        f"through |sh, |sbatch or |comment")


def environment() -> jinja2.Environment:
    """The project's template environment with the job script's filters and value check.

    The package's own templates are searched after ``$SLITFLOW_TEMPLATES``, so that a folder
    of custom decks need not carry a copy of the job script.
    """
    package = Path(deck.__file__).resolve().parent / "templates"
    env = deck.environment(root=package, extra=(deck.templates_dir(),))
    env.filters.update(sh=sh, sbatch=sbatch, comment=comment)
    env.finalize = _finalize
    return env


def check_sbatch_arg(arg: str) -> str:
    """``arg`` if it is one sbatch option (``--mem=4G``); SlitflowError otherwise."""
    if not arg.startswith("-") or any(ch in arg for ch in "\n\r#"):
        raise SlitflowError(f"--sbatch-arg {arg!r}: expected one sbatch option such as "
                            f"--mem=4G or --account=proj (no newline or '#')")
    return arg


def render_script(study_dir: Path, n: int, cases: list[dict], *, partition: str | None = None,
                  time: str | None = None, ranks: int = 1, max_parallel: int | None = None,
                  sbatch_args: list[str] | tuple[str, ...] = (), fresh: bool = False,
                  case_timeout: float | None = None, python: str | None = None,
                  job_name: str | None = None) -> str:
    """The bash job script of submission ``n``: one array task per line of ``cases_<n>.txt``."""
    study_dir = Path(study_dir).resolve()
    sdir = study_dir / SUBDIR
    name = job_name or f"slitflow-{study_dir.name}"
    for p in (str(study_dir), str(sdir)):
        if any(ch.isspace() for ch in p):
            raise SlitflowError(f"{p}: Slurm's #SBATCH lines cannot hold a path with spaces; "
                                f"move the study to a path without them")
    context = {
        "study_name": name.removeprefix("slitflow-"), "n": n, "ncases": len(cases),
        "written": now(), "script": sdir / f"array_{n}.sh",
        "job_name": re.sub(r"[^A-Za-z0-9_.+-]", "_", name),
        "array": f"0-{len(cases) - 1}" + (f"%{max_parallel}" if max_parallel else ""),
        "ranks": int(ranks), "study": study_dir, "output": sdir / "logs" / "%A_%a.out",
        "partition": partition, "time": time,
        "sbatch_args": [check_sbatch_arg(a) for a in sbatch_args],
        "python": python or sys.executable, "cases_file": sdir / f"cases_{n}.txt",
        "fresh": fresh, "case_timeout": repr(float(case_timeout)) if case_timeout else None,
    }
    return environment().get_template(TEMPLATE).render(**context)
