"""Where the grains come from: a case folder (every dump frame, and its contacts when the case
dumped them) or an archived case file (its last frame only: an archive keeps no dumps).

Frames are read with slitflow's dump reader (:mod:`slitflow.io`) and the archive's own reader
(:func:`slitflow.archive.layout.read_case_file`); the case's parameters come from its
``case.json`` (:meth:`slitflow.folders.CaseFolder.parameters` rules: a field an older slitflow
did not write takes its schema default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slitflow.fields.boundary import Domain, barrier_from_case
from slitflow.fields.errors import FieldsError
from slitflow.folders import CASE_FILES, Derived
from slitflow.io import DumpFormatError, read_frames
from slitflow.io.dump.paths import step_from_name

__all__ = ["FrameRef", "Grains", "Source", "open_source"]

COLUMNS = ("id", "x", "y", "z", "vx", "vy", "vz", "radius", "mass")


@dataclass(frozen=True)
class FrameRef:
    """One frame of a source: its step, its time [s] and its dump file (None in an archive)."""

    step: int
    time: float
    path: Path | None = None


@dataclass(frozen=True)
class Grains:
    """The grains of one frame, sorted by id."""

    ids: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    mass: np.ndarray
    radius: np.ndarray

    @classmethod
    def from_columns(cls, cols: dict, where: str) -> Grains:
        missing = [c for c in COLUMNS if c not in cols]
        if missing:
            raise FieldsError(f"{where}: no column {' '.join(missing)} in the frame (needs "
                              f"{' '.join(COLUMNS)})")
        ids = np.asarray(cols["id"], dtype=np.int64)
        o = np.argsort(ids, kind="stable")
        stack = lambda *n: np.column_stack([np.asarray(cols[k], float)[o] for k in n])  # noqa: E731
        return cls(ids[o], stack("x", "y", "z"), stack("vx", "vy", "vz"),
                   np.asarray(cols["mass"], float)[o], np.asarray(cols["radius"], float)[o])


@dataclass
class Source:
    """A case to coarse-grain: its id, ``case.json``, typed parameters, frames and walls."""

    path: Path
    case_id: str
    case_json: dict
    params: object  # slitflow.study.Case
    frames: list[FrameRef]
    box: np.ndarray
    contacts: dict | None = None
    _final: dict | None = None

    @property
    def slope(self) -> float:
        return float(self.params.case.slope)

    @property
    def d50(self) -> float:
        from slitflow.study import grading

        return grading.reference_diameter(self.params.to_dict()["particles"])

    @property
    def grain_density(self) -> float:
        return float(self.params.particles.density)

    @property
    def channel_width(self) -> float:
        return float(self.params.geometry.width)

    @property
    def gravity(self) -> np.ndarray:
        """``(3,)`` gravity [m/s2] in the channel frame: ``g (sin theta, 0, -cos theta)``."""
        from slitflow.physics import GRAVITY

        t = math.radians(self.slope)
        return GRAVITY * np.array([math.sin(t), 0.0, -math.cos(t)])

    @property
    def bed_top(self) -> float:
        """Height of the bed the flow rests on [m]: 0, or the top of a rough bed's grains."""
        return float(Derived.of(self.case_json).bed_lift)

    def domain(self) -> Domain:
        """The box of the walls (the lid's height when there is one) less the barrier."""
        g = self.params.geometry
        hi = np.array([g.length, g.width, g.height if g.lid else self.box[2, 1]], dtype=float)
        d = Derived.of(self.case_json)
        # a barrier-less companion (derived.free_field) has nothing to mirror or hide behind
        bar = None if d.free_field is not None else barrier_from_case(d.barrier, g.height)
        return Domain(np.zeros(3), hi, bar)

    def grains(self, ref: FrameRef) -> Grains:
        if ref.path is None:
            return Grains.from_columns(self._final, f"{self.path} (last frame)")
        try:
            frames = read_frames(ref.path, columns=list(COLUMNS))
        except (DumpFormatError, FileNotFoundError, KeyError) as exc:
            raise FieldsError(f"{ref.path}: frame unreadable "
                              f"({exc.args[0] if isinstance(exc, KeyError) else exc})") from None
        if len(frames) != 1:
            raise FieldsError(f"{ref.path}: {len(frames)} frames in one dump file, expected 1")
        return Grains.from_columns(frames[0].columns, str(ref.path))


def _typed(cj: dict, where: str):
    from slitflow.study.load import StudyError
    from slitflow.study.typed import Case

    params = cj.get("parameters")
    if not isinstance(params, dict) or not isinstance(cj.get("case"), dict):
        raise FieldsError(f"{where}: case.json has no 'parameters' or 'case' table")
    try:
        return Case.from_dict({**params, "case": cj["case"]}, fill_defaults=True)
    except StudyError as exc:
        raise FieldsError(f"{where}: case.json parameters unusable ({exc.lines()[0]})") from None


def _folder(path: Path) -> Source:
    from slitflow.folders import CaseFolder, FolderError

    folder = CaseFolder(path)
    try:
        cj = folder.case_json()
    except FolderError as exc:
        raise FieldsError(str(exc)) from None
    params = _typed(cj, str(folder.case_json_path))
    derived = Derived.of(cj)
    dt = float(derived.timestep)
    dumps = sorted(folder.dumps(), key=step_from_name)
    if not dumps:
        raise FieldsError(f"{path}: no dump frame ({CASE_FILES['dump']}); run the case first")
    frames = [FrameRef(step_from_name(p), step_from_name(p) * dt, p) for p in dumps]
    first = read_frames(dumps[0], columns=["id"])[0]
    record = derived.contacts
    has = record is not None and any(path.glob(CASE_FILES["contacts"]))
    return Source(path, cj["id"], cj, params, frames, np.asarray(first.box, float),
                  record if has else None)


def _archive_case(path: Path) -> Source:
    from slitflow.archive.layout import read_case_file
    from slitflow.metrics.tables import CaseReadError

    try:
        t = read_case_file(path, path.name)
    except CaseReadError as exc:
        raise FieldsError(f"{path}: {exc}") from None
    if t.final is None:
        raise FieldsError(f"{path}: the archived case has no last frame (state {t.state})")
    cj = t.case_json
    params = _typed(cj, f"{path} case.json")
    ref = FrameRef(int(t.final.step), float(t.final.time), None)
    return Source(path, str(cj.get("id", path.stem)), cj, params, [ref],
                  np.asarray(t.final.box, float), None, dict(t.final.columns))


def open_source(path: str | Path) -> Source:
    """A case folder (with ``case.json``) or an archive's case file (``DIR/cases/<id>.h5``)."""
    p = Path(path)
    if p.is_dir():
        if not (p / CASE_FILES["case_json"]).is_file():
            raise FieldsError(f"{p}: not a case folder (no case.json) nor an archived case "
                              f"file (DIR/cases/<id>.h5)")
        return _folder(p)
    if p.is_file() and p.suffix in (".h5", ".hdf5"):
        return _archive_case(p)
    raise FieldsError(f"{p}: not a case folder (with case.json) nor an archived case file "
                      f"(DIR/cases/<id>.h5)")


def select_frames(frames: list[FrameRef], times: list[str] | None) -> list[FrameRef]:
    """The frames at ``times`` (numbers [s] or ``last``; all when ``None``), nearest frame to
    each; a time more than half a frame interval outside the frames is a :class:`FieldsError`."""
    if not times:
        return list(frames)
    t = np.array([f.time for f in frames])
    gap = float(np.min(np.diff(t))) if len(t) > 1 else 0.0
    out: list[FrameRef] = []
    for text in times:
        if str(text).strip().lower() == "last":
            pick = frames[-1]
        else:
            try:
                want = float(text)
            except ValueError:
                raise FieldsError(f"--times {text!r}: give times in s or 'last'") from None
            tol = 0.5 * gap + 1e-9 * max(1.0, abs(want))
            if not math.isfinite(want) or want < t[0] - tol or want > t[-1] + tol:
                raise FieldsError(f"--times {text}: outside the frames ({t[0]:g} to {t[-1]:g} s, "
                                  f"{len(t)} frame{'s' if len(t) != 1 else ''}); allowed: "
                                  f"{t[0]:g} to {t[-1]:g} s or 'last'")
            pick = frames[int(np.argmin(np.abs(t - want)))]
        if pick not in out:
            out.append(pick)
    return sorted(out, key=lambda f: f.step)
