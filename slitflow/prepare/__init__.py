"""The prepare stage: a resolved study becomes a study folder of ready-to-run case folders.

Modules, in the order a case is built:

- :mod:`~slitflow.prepare.contact`: LIGGGHTS contact settings from the SI inputs;
- :mod:`~slitflow.prepare.barrier`: the barrier wall and its slits as an STL mesh;
- :mod:`~slitflow.prepare.packing`: the released block (lattice or poured-and-settled);
- :mod:`~slitflow.prepare.deck`: Jinja rendering of the LIGGGHTS decks;
- :mod:`~slitflow.prepare.case`: one case's files, built in memory;
- :mod:`~slitflow.prepare.write`: the study folder written atomically (:func:`prepare`);
- :mod:`~slitflow.prepare.check`: a few steps of each deck in LIGGGHTS.

:func:`prepare` is imported on first use, so that importing the light modules (``deck``,
``contact``) does not pull in numpy and meshio.
"""

from __future__ import annotations

__all__ = ["PrepareResult", "prepare"]


def __getattr__(name: str):
    if name in __all__:
        from slitflow.prepare import write

        return getattr(write, name)
    raise AttributeError(f"module 'slitflow.prepare' has no attribute {name!r}")
