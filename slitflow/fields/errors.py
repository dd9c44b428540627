"""The one error of :mod:`slitflow.fields`: a bad option or an unusable source, in one line."""

from __future__ import annotations

from slitflow.errors import SlitflowError

__all__ = ["FieldsError"]


class FieldsError(SlitflowError, ValueError):
    """An option of ``slitflow fields`` out of range, or a case that cannot give what is asked;
    the message names the option (or file) and what is allowed. Raised before anything is
    written."""
