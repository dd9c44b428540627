"""Study and case folders: their layout, and the one way their small files are read.

- :mod:`~slitflow.folders.files`: the JSON reader and :class:`FolderError`;
- :mod:`~slitflow.folders.case`: :class:`CaseFolder` and :data:`CASE_FILES`;
- :mod:`~slitflow.folders.derived`: :class:`Derived`, the typed ``derived`` part of
  ``case.json`` (what ``prepare`` computed);
- :mod:`~slitflow.folders.study`: :class:`StudyFolder`, :data:`STUDY_FILES` and
  :func:`load_manifest` (``study.json``).
"""

from slitflow.folders.case import (
    CASE_FILES,
    OUTPUT_DIRS,
    STATES,
    CaseFolder,
    StatusRead,
    has_finished_outputs,
    rerun_refusal,
)
from slitflow.folders.derived import Derived
from slitflow.folders.files import FolderError, parse_json_object, read_json_object
from slitflow.folders.study import STUDY_FILES, StudyFolder, load_manifest

__all__ = ["CASE_FILES", "OUTPUT_DIRS", "STATES", "STUDY_FILES", "CaseFolder", "Derived",
           "FolderError",
           "StatusRead", "StudyFolder", "has_finished_outputs", "load_manifest",
           "parse_json_object", "read_json_object", "rerun_refusal"]
