"""Studies: the schema, loading and resolving a study file, the sweep, derived quantities.

The public entry points:

- :func:`load_study` (defaults < preset < study file, checked) returns the resolved study as a
  nested dict, the form that is hashed and written into ``case.json``;
- :class:`Study` / :class:`Case` are typed, frozen views of that dict, one attribute per
  schema field (``Study.from_dict(load_study(...)).run.end_time``);
- :func:`expand` turns a study into its cases.
"""

from slitflow.study.load import StudyError, list_presets, load_study
from slitflow.study.sweep import expand
from slitflow.study.typed import (
    BarrierSection,
    Case,
    CaseSection,
    ContactSection,
    GeometrySection,
    OutputSection,
    ParticlesSection,
    ReleaseSection,
    RunSection,
    Study,
    StudySection,
    SweepSection,
)

__all__ = ["BarrierSection", "Case", "CaseSection", "ContactSection", "GeometrySection",
           "OutputSection", "ParticlesSection", "ReleaseSection", "RunSection", "Study",
           "StudyError", "StudySection", "SweepSection", "expand", "list_presets", "load_study"]
