"""slitflow: LIGGGHTS studies of dry granular flow into open (slit) barriers.

The data path is ``prepare`` (study file -> case folders with decks and meshes), ``run``
(LIGGGHTS subprocesses), ``report`` (dumps and series -> metrics, tables, figures, VTK).
"""

__version__ = "0.1.0"
