"""Time to clog over replicates: Kaplan-Meier survival curves per (slope, S/D) cell
(``docs/design.md``).

Kaplan-Meier (statsmodels ``SurvfuncRight``) is the estimator for a time to an event that some
runs never reach: a run that has not clogged by its end time (still discharging, or drained) is
right-censored there, so it counts as "not clogged yet" up to that time and no further, and the
curve does not take a run's end for a clog. The outcomes are those of
:func:`slitflow.metrics.clogging.open_outcomes` (the finished open-barrier cases).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from statsmodels.duration.survfunc import SurvfuncRight

from slitflow.metrics.clogging import open_outcomes


def clog_survival(t_end, t_clog, clogged) -> pd.DataFrame:
    """Kaplan-Meier estimate of P(not yet clogged at t): event = clogged at ``t_clog``, else
    right-censored at ``t_end``. Columns time, survival, se, n_risk, n_events."""
    clogged = np.asarray(clogged, bool)
    t = np.where(clogged, np.asarray(t_clog, float), np.asarray(t_end, float))
    if not len(t):
        return pd.DataFrame(columns=["time", "survival", "se", "n_risk", "n_events"])
    sf = SurvfuncRight(t, clogged.astype(int))
    return pd.DataFrame({"time": sf.surv_times, "survival": sf.surv_prob,
                         "se": sf.surv_prob_se, "n_risk": sf.n_risk, "n_events": sf.n_events})


def survival_per_cell(metrics: pd.DataFrame) -> dict[tuple[float, float], pd.DataFrame]:
    """Kaplan-Meier curves of the time to clog, per (slope, S/D) cell.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Metrics rows; the finished open-barrier cases are used.

    Returns
    -------
    dict of (float, float) to pandas.DataFrame
        (slope [deg], S/D) -> :func:`clog_survival` of its runs: time [s], survival, se,
        n_risk, n_events; a run not clogged is right-censored at its end time.

    Examples
    --------
    >>> import pandas as pd
    >>> cells = survival_per_cell(pd.read_csv("docs/reproduction/paper/metrics.csv"))
    >>> (40.0, 3.0) in cells, list(cells[(40.0, 3.0)].columns)
    (True, ['time', 'survival', 'se', 'n_risk', 'n_events'])
    """
    o = open_outcomes(metrics)
    return {(s, x): clog_survival(g["t_end"], g["t_clog"], g["clogged"])
            for (s, x), g in o.groupby(["slope", "S_over_D"], sort=True)}
