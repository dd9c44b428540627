"""The paper's metrics, from a run study folder or an archive (``docs/metrics.md``).

Public API:

- :func:`compute_study` -- one row per case (columns :data:`COLUMNS`) as a pandas DataFrame,
  plus the per-case results (arch table, series, flags);
- :func:`replicate_summary` -- replicate means, standard deviations and the clogging
  probability with its Wilson interval;
- :class:`MetricsConfig` / :data:`DEFAULT` -- the settings the metrics are computed with.

``slitflow report`` writes the same table as ``metrics.csv``.
"""

from slitflow.metrics.case import COLUMNS
from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.metrics.study import compute_study, replicate_summary

__all__ = ["COLUMNS", "DEFAULT", "MetricsConfig", "compute_study", "replicate_summary"]
