"""Settings of the metrics (paper Section 3), with the defaults documented in ``docs/metrics.md``.

The paper fixes some numbers (10 height intervals, the 1e-5 J halt threshold) and leaves others
open (the x window of the "slit volume", the averaging windows, what "complete stop" and
"jammed permanently" mean). Every such choice is a field here so a user can change it from the
``slitflow report`` command line; lengths given in grain diameters ``D`` scale with the study.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from slitflow.study.derive import APPROACH_GAUGE_HALF_LENGTH_D, APPROACH_GAUGE_UPSTREAM_D


@dataclass(frozen=True)
class MetricsConfig:
    """All tunable choices of the metric definitions (SI units unless the name says ``_D``)."""

    #: Height intervals of the slit volume over the barrier height (paper Sec. 3: ten).
    n_intervals: int = 10
    #: An interval is halted when the summed kinetic energy of its grains is below this [J]
    #: (paper Sec. 3: 1e-5 J).
    ke_threshold: float = 1e-5
    #: Include the rotational kinetic energy 0.5 I w^2 (I = 2/5 m r^2) in the interval sum.
    ke_rotational: bool = False
    #: Slit window upstream of the barrier's upstream face, in grain diameters.
    window_up_D: float = 2.0
    #: Slit window downstream of the barrier's downstream face, in grain diameters.
    window_down_D: float = 0.5
    #: Arch height = top of the halted, occupied intervals stacked contiguously from the bed
    #: (True) or of the highest halted, occupied interval wherever it is (False).
    arch_contiguous: bool = True
    #: First arrival t0: first series row with |F| above this [N] (0: first non-zero force).
    force_threshold: float = 0.0
    #: Moving-average window for the smoothed force peak [s].
    ma_window: float = 0.05
    #: Final window for the static force F_st (mean of fx) [s].
    static_window: float = 0.2
    #: Final window for the clogging test: passed mass must not grow by more than
    #: ``clog_tolerance_grains`` grain masses over it [s].
    clog_window: float = 0.2
    clog_tolerance_grains: float = 0.5
    #: Jammed also requires a halted arch at the end (arch height > 0).
    clog_requires_arch: bool = True
    #: Jammed also requires that at least this fraction of the released mass stays upstream
    #: (0: any standing jam counts). A design reading: a slit that jams after most of the mass
    #: has passed has not retained the flow.
    clog_min_retained: float = 0.0
    #: Slopes [deg], (lowest, highest), whose cases the logistic fit with slope as a covariate
    #: takes and is evaluated at (None: every slope). That model is linear in slope, and the
    #: flow regime is not: frictional at 10-20 deg, inertial at 30-40 deg (paper Sec. 4).
    covariate_slopes: tuple[float, float] | None = None
    #: Approach gauge section, upstream of the barrier's face, in grain diameters (by default
    #: the section the deck writes into the series: :mod:`slitflow.study.derive`).
    gauge_upstream_D: float = APPROACH_GAUGE_UPSTREAM_D
    #: Half length (x) of the approach gauge section, in grain diameters.
    gauge_half_length_D: float = APPROACH_GAUGE_HALF_LENGTH_D
    #: Band behind the flow front whose mean vx is the front velocity, in grain diameters.
    front_band_D: float = 2.0
    #: Confidence level of the Wilson interval of the clogging probability.
    confidence: float = 0.95

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls)]


#: The defaults (frozen, so safe to share as a default argument).
DEFAULT = MetricsConfig()
