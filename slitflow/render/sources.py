"""Where a case's frames come from: the dumps of a run folder, or the last frame an archive
keeps (``/final`` of its case file; docs/archive.md).

A :class:`FrameSource` lists the dump steps without reading them (from the file names,
``particles_<step>.dump``) and reads one frame when asked, so that a picture of three moments
parses three dumps, not all of them.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from slitflow.render.scene import CaseScene, case_scene

__all__ = ["FrameSource", "archive_source", "folder_source"]

_STEP = re.compile(r"particles_(\d+)\.dump$")


@dataclass
class FrameSource:
    """The frames of one case: ``steps`` (sorted) and ``load(step) -> columns``."""

    case_id: str
    scene: CaseScene
    steps: list[int]
    load: Callable[[int], dict]
    series: object = None  # the barrier series (DataFrame) when known
    archived: bool = False
    notes: list[str] = field(default_factory=list)

    def time(self, step: int) -> float:
        return step * self.scene.timestep

    @property
    def end_time(self) -> float:
        """The time the run ended [s] (the last series row), NaN when unknown."""
        import math

        s = self.series
        return float(s["time"].iloc[-1]) if s is not None and len(s) else math.nan


def _dump_steps(case_dir: Path) -> dict[int, Path]:
    from slitflow.folders import CaseFolder

    out = {}
    for p in CaseFolder(case_dir).dumps():
        m = _STEP.search(p.name)
        if m:
            out[int(m.group(1))] = p
    return out


def _read_dump(path: Path) -> dict:
    from slitflow.io import read_frames

    frames = read_frames(str(path), on_error="ignore")
    if not frames:
        raise ValueError(f"{path.name}: no readable frame")
    return dict(frames[-1].columns)


def folder_source(case_dir: str | Path, *, with_series: bool = True) -> FrameSource:
    """The frames of a run folder (:class:`slitflow.metrics.tables.CaseReadError` when its
    case.json cannot be used)."""
    from slitflow.folders import CaseFolder
    from slitflow.metrics.tables import read_case_json

    case_dir = Path(case_dir)
    cj = read_case_json(case_dir)
    folder = CaseFolder(case_dir)
    scene = case_scene(cj, folder.file("barrier"))
    files = _dump_steps(case_dir)
    series = None
    if with_series and folder.series_path.exists():
        from slitflow.io.series import read_series

        try:
            series = read_series(folder.series_path, on_error="ignore")
        except Exception:  # a picture without moments is still a picture of the end
            series = None
    return FrameSource(scene.case_id, scene, sorted(files), lambda s: _read_dump(files[s]),
                       series=series)


def _archived_final(path: Path) -> tuple[dict, int | None, dict]:
    """(case.json, step, columns) of an archived case's last frame, reading nothing else of
    the case file (the series and tables are what makes it big)."""
    import json

    import h5py

    from slitflow.archive.layout import CASE_FORMAT, _get
    from slitflow.archive.validate import checked_attrs
    from slitflow.folders import FolderError, parse_json_object
    from slitflow.metrics.tables import CaseReadError, check_case_json

    try:
        with h5py.File(path, "r") as h5:
            a = checked_attrs(h5)
            if a.get("format") != CASE_FORMAT or "case_json" not in a:
                raise CaseReadError(f"{path.name}: not a {CASE_FORMAT} file with a case.json")
            cj = check_case_json(parse_json_object(a["case_json"], path, "archived case.json"),
                                 f"archive {path.name}: case.json")
            if "final" not in h5:
                return cj, None, {}
            g = h5["final"]
            cols = {c: _get(g[c]) for c in json.loads(g.attrs["columns"])}
            return cj, int(g.attrs["step"]), cols
    except (OSError, KeyError, ValueError, TypeError, FolderError) as exc:
        raise CaseReadError(f"{path.name}: {exc}") from None


def archive_source(root: str | Path, case_id: str) -> FrameSource:
    """The last frame of an archived case (:class:`~slitflow.metrics.tables.CaseReadError`
    when its case file cannot be used)."""
    from slitflow.archive.read import case_path

    cj, step, columns = _archived_final(case_path(root, case_id))
    scene = case_scene(cj)
    steps = [] if step is None else [step]
    return FrameSource(case_id, scene, steps, lambda s: columns, archived=True)
