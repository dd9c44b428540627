"""One frame from the files of one step that LIGGGHTS wrote one per MPI rank.

A dump line with ``%`` in its file name makes every rank write its own grains of a step into
its own file (``particles_2000.0.dump``, ``particles_2000.1.dump``, ...). The reader yields the
parts as frames in file order; :func:`merge_ranks` joins consecutive frames of the same step
whose files differ only in the rank (:func:`slitflow.io.dump.paths.rank_siblings`) and have
the same columns, so that a caller sees one frame per step whatever the rank count.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from slitflow.io.dump.paths import rank_siblings
from slitflow.io.frame import Frame


def merge_pair(a: Frame, b: Frame) -> Frame:
    """Two ranks' parts of one step as one frame."""
    cols = {k: np.concatenate([a.columns[k], b.columns[k]]) for k in a.columns}
    return Frame(timestep=a.timestep, natoms=a.natoms + b.natoms, box=a.box, columns=cols,
                 boundary=a.boundary, tilt=a.tilt, time=a.time, source=a.source, line=a.line)


def merge_ranks(frames: Iterator[Frame]) -> Iterator[Frame]:
    """Merge consecutive frames of the same step from files that differ only in the rank."""
    held: Frame | None = None
    while True:
        try:
            fr = next(frames)
        except StopIteration:
            break
        except BaseException:
            if held is not None:  # frames before a broken one come first, even on "raise"
                yield held
            raise
        if (held is not None and fr.timestep == held.timestep and fr.source != held.source
                and not fr.is_mesh and not held.is_mesh
                and list(fr.columns) == list(held.columns)
                and rank_siblings(held.source, fr.source)):
            held = merge_pair(held, fr)
            continue
        if held is not None:
            yield held
        held = fr
    if held is not None:
        yield held
