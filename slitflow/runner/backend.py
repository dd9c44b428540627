"""Where a study's cases run: the one interface of the local and the Slurm backend.

``slitflow run`` does the same for every backend before it hands over: it reads the study,
lets the backend refuse options or a machine it cannot work with, selects the cases, locks
the study and plans which cases to take on (:mod:`.plan`). Only then does the backend act, on
the plan, with the study still locked, so that no two runners ever start the same case.

A backend is a :class:`Backend` subclass that registers itself by name with
:func:`register_backend` in its own module, listed in :data:`BACKENDS` (the one
:class:`~slitflow.registry.Registry` way of formats and benchmarks too): ``slitflow run
--backend NAME`` offers every registered name.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, ClassVar

from slitflow.errors import SlitflowError
from slitflow.folders import load_manifest
from slitflow.registry import Registry
from slitflow.runner.lock import StudyLock
from slitflow.runner.plan import Plan, archived_cases, plan, select_cases


@dataclass(frozen=True)
class RunOptions:
    """The options of ``slitflow run``; each backend reads the ones that concern it."""

    ranks: int = 1  #: MPI ranks per case (``--np``)
    jobs: int | None = None
    case: list[str] | None = None
    filter: list[str] | None = None
    retry_failed: bool = False
    force: bool = False
    archive: Path | None = None
    update_archive: bool = False
    timeout: float | None = None
    order: str = "longest"
    plain: bool = False
    quiet: bool = False
    interval: float = 30.0
    partition: str | None = None
    time: str | None = None
    max_parallel: int | None = None
    sbatch_arg: list[str] = field(default_factory=list)
    dry_run: bool = False

    @classmethod
    def from_namespace(cls, ns: Any) -> RunOptions:
        """The options from parsed arguments whose names match the fields (argparse's)."""
        return cls(**{f.name: getattr(ns, f.name) for f in fields(cls) if hasattr(ns, f.name)})


class Backend:
    """Runs, or hands to a scheduler, the planned cases of a study.

    Attributes
    ----------
    name : str
        ``slitflow run --backend NAME``.
    description : str
        One line for ``--help``.
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""

    def check(self, options: RunOptions) -> None:
        """Raise SlitflowError for options or a machine this backend cannot run with; called
        before the study is locked or any case is touched."""
        raise NotImplementedError

    def run(self, study_dir: Path, study: dict, planned: Plan, options: RunOptions) -> int:
        """Act on ``planned`` (the study lock is held) and return the exit code."""
        raise NotImplementedError


#: Name -> backend class, filled by the backends' own modules (imported on first use).
BACKENDS: Registry[type[Backend]] = Registry(
    "run backend", modules=("slitflow.runner.local", "slitflow.runner.slurm.backend"))


def register_backend(cls: type[Backend]) -> type[Backend]:
    """Class decorator: register a :class:`Backend` subclass under its ``name`` (a name taken
    already is a :class:`~slitflow.registry.DuplicateNameError`)."""
    if not (isinstance(cls, type) and issubclass(cls, Backend)):
        raise TypeError(f"register_backend takes a Backend subclass, not {cls!r}")
    return BACKENDS.register(cls.name, cls)


def run_study(study_dir: Path, backend: Backend, options: RunOptions) -> int:
    """Check, select, lock, plan, and let ``backend`` run the plan."""
    study = load_manifest(study_dir)
    backend.check(options)
    cases = select_cases(study, options.case, options.filter)
    if not cases:
        raise SlitflowError("no case matches the selection")
    if options.update_archive:
        if options.archive is None:
            raise SlitflowError("--update-archive needs --archive DIR (the archive to update)")
        from slitflow.archive.write import check_target
        from slitflow.metrics.config import DEFAULT
        from slitflow.metrics.tables import table_config
        # a new archive holds nothing yet: the first finished case creates it
        new = check_target(Path(options.archive), study, table_config(DEFAULT)) is None
    else:
        new = False
    archived = {} if new else archived_cases(options.archive)
    with StudyLock(study_dir):
        planned = plan(study_dir, cases, options.retry_failed, options.force, archived)
        return backend.run(study_dir, study, planned, options)
