"""Pure metric functions (paper Section 3) on arrays: no files, so each has a known-answer test.

Why pure: the definitions are where the paper is vague and where a reviewer will look; keeping
them free of I/O lets ``tests/test_metrics.py`` pin each one with a synthetic series or frame set
whose answer is known by construction. :mod:`slitflow.metrics.case` feeds them real output.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from statsmodels.stats.proportion import proportion_confint

from slitflow.metrics.config import DEFAULT, MetricsConfig
from slitflow.physics import GRAVITY as G

# --------------------------------------------------------------------------- forces


def first_arrival(t: np.ndarray, f: np.ndarray, threshold: float = 0.0) -> float:
    """t0: time of the first sample whose force magnitude exceeds ``threshold`` (Sec. 3).

    ``f`` is ``(n,)`` or ``(n, 3)``; the magnitude is used so that a grain touching the barrier
    from any direction counts as arrival. NaN when the force never rises above the threshold.
    """
    t = np.asarray(t, float)
    f = np.asarray(f, float)
    mag = np.abs(f) if f.ndim == 1 else np.linalg.norm(f, axis=1)
    hit = np.flatnonzero(mag > threshold)
    return float(t[hit[0]]) if hit.size else math.nan


def moving_average(t: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """Centred boxcar average over ``window`` seconds (odd number of samples, >= 1).

    Why: the raw peak of a DEM contact force depends on the sampling interval (a single grain
    impact lasts a few ms); the peak of the average over a fixed physical window does not.
    Edges use the samples available (no zero padding, which would bias the ends down). A
    window longer than the series is cut to the series' length (odd), so the result always
    has one value per sample.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.size < 2 or window <= 0:
        return y.copy()
    dt = float(np.median(np.diff(t)))
    n = max(1, int(round(window / dt)))
    if n % 2 == 0:
        n += 1
    n = min(n, y.size if y.size % 2 else y.size - 1)
    if n == 1:
        return y.copy()
    k = np.ones(n)
    num = np.convolve(y, k, mode="same")
    den = np.convolve(np.ones_like(y), k, mode="same")
    return num / den


@dataclass
class ForceMetrics:
    """The force and moment metrics of one case (paper Section 3, ``docs/metrics.md``).

    Attributes
    ----------
    t0 : float
        First arrival at the barrier [s].
    F_max_N, t_peak, t_lag : float
        Peak normal force on the barrier [N], its time [s] and t_peak - t0 [s].
    F_max_N_ma, t_peak_ma, t_lag_ma : float
        The same of the moving average of the force [N], [s], [s].
    M_max_x, M_max_over : float
        Peak |moment| about the x axis and the overturning peak |moment| about y, at the
        barrier's reference point [N m].
    F_st_N : float
        Static force at the end of the run [N] (mean over the final window).

    Examples
    --------
    >>> m = ForceMetrics(1.0, 3000.0, 1.2, 0.2, 2500.0, 1.3, 0.3, 900.0, 800.0, 1500.0)
    >>> m.F_over_Fst
    2.0
    """

    t0: float
    F_max_N: float
    t_peak: float
    t_lag: float
    F_max_N_ma: float
    t_peak_ma: float
    t_lag_ma: float
    M_max_x: float
    M_max_over: float
    F_st_N: float

    @property
    def F_over_Fst(self) -> float:
        return self.F_max_N / self.F_st_N if self.F_st_N > 0 else math.nan


def force_metrics(t: np.ndarray, fx: np.ndarray, fy: np.ndarray, fz: np.ndarray,
                  mx: np.ndarray, my: np.ndarray, cfg: MetricsConfig = DEFAULT
                  ) -> ForceMetrics:
    """F_max^N, t_lag, M_max^x, the overturning moment and F_st^N from the barrier series.

    * The barrier normal is x (the barrier is orthogonal to the bed and the flow, Sec. 2.2), so
      F^N = fx; F_max^N is its maximum, t_lag = t(F_max^N) - t0 (Fig. 7).
    * M_max^x = max |mx| (torque about the reference point, the centre of the barrier's base
      line); the overturning moment about the base line (the y axis) is max |my|.
    * F_st^N = mean fx over the last ``cfg.static_window`` seconds (the mass has halted there
      when the run ended on the quiescence criterion).
    """
    t = np.asarray(t, float)
    fx = np.asarray(fx, float)
    t0 = first_arrival(t, np.column_stack([fx, fy, fz]), cfg.force_threshold)
    if t.size == 0:
        nan = math.nan
        return ForceMetrics(nan, nan, nan, nan, nan, nan, nan, nan, nan, nan)
    i = int(np.argmax(fx))
    ma = moving_average(t, fx, cfg.ma_window)
    j = int(np.argmax(ma))
    tail = t >= t[-1] - cfg.static_window
    return ForceMetrics(
        t0=t0, F_max_N=float(fx[i]), t_peak=float(t[i]), t_lag=float(t[i] - t0),
        F_max_N_ma=float(ma[j]), t_peak_ma=float(t[j]), t_lag_ma=float(t[j] - t0),
        M_max_x=float(np.max(np.abs(mx))), M_max_over=float(np.max(np.abs(my))),
        F_st_N=float(np.mean(fx[tail])))


def averaged_peaks(fx_avg=None, my_avg=None) -> tuple[float, float]:
    """(F_max_N_avg, M_max_over_avg) from the step-averaged barrier columns (``fix ave/time``).

    Built exactly like F_max_N = max fx and M_max_over = max |my|, but on averages over every
    step of each series interval, so the peak no longer depends on which step the series
    happens to sample. NaN for a column that is missing (older decks) or empty.
    """
    def peak(a, f):
        a = None if a is None else np.asarray(a, float)
        return float(f(a)) if a is not None and a.size else math.nan
    return peak(fx_avg, np.max), peak(my_avg, lambda a: np.max(np.abs(a)))


# --------------------------------------------------------------------------- arch


@dataclass
class SlitGeometry:
    """The slit volume of Sec. 3: slits in y, an x window around the barrier, 0 <= z <= H_bar."""

    barrier_x: float
    thickness: float
    height: float
    slits: Sequence[Sequence[float]]
    diameter: float

    def window(self, cfg: MetricsConfig) -> tuple[float, float]:
        return (self.barrier_x - cfg.window_up_D * self.diameter,
                self.barrier_x + self.thickness + cfg.window_down_D * self.diameter)


def interval_sums(x, y, z, weights: Sequence, geom: SlitGeometry, cfg: MetricsConfig = DEFAULT
                  ) -> tuple[np.ndarray, list[np.ndarray]]:
    """Per height interval of one frame: grain count and the sum of each per-grain ``weights``.

    A grain belongs to the slit volume when its centre is inside any slit's y range, inside the
    x window and 0 <= z <= H_bar; its interval is ``floor(z / (H_bar / n))`` (the top edge goes
    to the last interval). Why sums and not the halted flag: (count, KE sum) per interval is all
    the arch metric needs, so an archive that keeps them can re-apply any KE threshold.
    """
    n = cfg.n_intervals
    x, y, z = (np.asarray(a, float) for a in (x, y, z))
    xlo, xhi = geom.window(cfg)
    iny = np.zeros(x.shape, bool)
    for lo, hi in geom.slits:
        iny |= (y >= lo) & (y <= hi)
    sel = iny & (x >= xlo) & (x <= xhi) & (z >= 0) & (z <= geom.height)
    k = np.minimum((z[sel] / (geom.height / n)).astype(int), n - 1)
    count = np.bincount(k, minlength=n)
    sums = [np.bincount(k, weights=np.asarray(w, float)[sel], minlength=n) for w in weights]
    return count, sums


def halted_intervals(count: np.ndarray, kesum: np.ndarray, cfg: MetricsConfig = DEFAULT
                     ) -> np.ndarray:
    """Halted = occupied and summed KE below ``cfg.ke_threshold`` (Sec. 3); any array shape."""
    return (np.asarray(count) > 0) & (np.asarray(kesum, float) < cfg.ke_threshold)


def interval_state(x, y, z, ke, geom: SlitGeometry, cfg: MetricsConfig = DEFAULT
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per height interval of one frame: (grain count, summed KE [J], halted flag)."""
    count, (kesum,) = interval_sums(x, y, z, [ke], geom, cfg)
    return count, kesum, halted_intervals(count, kesum, cfg)


@dataclass
class ArchResult:
    """Arch metric of one case. ``t_stop[k]`` is NaN for an interval not halted at the end."""

    centre_over_H: np.ndarray
    t_stop: np.ndarray
    t_stop_minus_t0: np.ndarray
    halted_end: np.ndarray
    arch_height_over_Hbar: float
    halted_history: np.ndarray = field(repr=False)  # (frames, n) bool
    times: np.ndarray = field(repr=False)


def arch_top(halted: np.ndarray, cfg: MetricsConfig = DEFAULT) -> int:
    """Intervals the arch spans, counted from the bed: the run of halted intervals from the
    lowest one up (``arch_contiguous``), or up to the highest halted interval."""
    halted = np.asarray(halted, bool)
    if cfg.arch_contiguous:
        top = 0
        while top < halted.size and halted[top]:
            top += 1
        return top
    hit = np.flatnonzero(halted)
    return int(hit[-1]) + 1 if hit.size else 0


def arch_from_history(times: np.ndarray, halted: np.ndarray, t0: float,
                      cfg: MetricsConfig = DEFAULT) -> ArchResult:
    """t_stop per interval: the first frame from which the interval stays halted to the end.

    Arch height: the top edge of the halted, occupied intervals at the last frame, stacked
    contiguously from the bed (``cfg.arch_contiguous``) or the highest one; 0 when none.
    Expressed over H_bar, so interval k (0-based) has centre (k + 0.5)/n and top (k + 1)/n.
    """
    times = np.asarray(times, float)
    halted = np.asarray(halted, bool).reshape(len(times), cfg.n_intervals)
    n = cfg.n_intervals
    centre = (np.arange(n) + 0.5) / n
    t_stop = np.full(n, math.nan)
    if len(times):
        end = halted[-1]
        for k in np.flatnonzero(end):
            notk = np.flatnonzero(~halted[:, k])
            first = notk[-1] + 1 if notk.size else 0
            t_stop[k] = times[first]
    else:
        end = np.zeros(n, bool)
    return ArchResult(centre, t_stop, t_stop - t0, end.copy(), arch_top(end, cfg) / n, halted,
                      times)


# --------------------------------------------------------------------------- approach flow


@dataclass
class ApproachFlow:
    """Flow at an upstream gauge just before impact (beyond the paper; designers use Fr)."""

    time: float = math.nan
    depth: float = math.nan
    gauge_velocity: float = math.nan
    front_velocity: float = math.nan
    froude: float = math.nan


def approach_from_frame(x, z, vx, radius, *, barrier_x: float, diameter: float, slope_deg: float,
                        cfg: MetricsConfig = DEFAULT) -> ApproachFlow:
    """Depth, velocities and Froude number from one frame taken before the first arrival.

    * gauge section: |x - x_g| <= ``gauge_half_length_D`` D, x_g = barrier_x -
      ``gauge_upstream_D`` D; depth h = max(z + r) of its grains (bed at z = 0), gauge velocity
      = their mean vx;
    * front velocity: mean vx of the grains within ``front_band_D`` D of the foremost grain
      that is still upstream of the barrier;
    * Fr = v_front / sqrt(g h cos(theta)).
    """
    x, z, vx, radius = (np.asarray(a, float) for a in (x, z, vx, radius))
    out = ApproachFlow()
    up = x < barrier_x
    if not up.any():
        return out
    xg = barrier_x - cfg.gauge_upstream_D * diameter
    sec = up & (np.abs(x - xg) <= cfg.gauge_half_length_D * diameter)
    if sec.any():
        out.depth = float(np.max(z[sec] + radius[sec]))
        out.gauge_velocity = float(np.mean(vx[sec]))
    xf = float(np.max(x[up]))
    band = up & (x >= xf - cfg.front_band_D * diameter)
    out.front_velocity = float(np.mean(vx[band]))
    if out.depth > 0:
        out.froude = out.front_velocity / math.sqrt(G * out.depth
                                                    * math.cos(math.radians(slope_deg)))
    return out


def approach_from_series(t, ap_count, ap_vx, ap_depth, t0: float, *, diameter: float,
                         slope_deg: float, cfg: MetricsConfig = DEFAULT) -> ApproachFlow:
    """Approach flow from the gauge columns the deck prints every series interval.

    Why: the frame-based estimate sees the gauge only once per dump interval (one or two frames
    before impact); the series sees it every ``output.series_interval``. The rows with
    ``ap_count >= 1`` and ``t < t0`` define the approach:

    * depth = mean of ``ap_depth`` (max z + r in the gauge section) over them, approach
      velocity = mean of ``ap_vx`` (mean vx in the section);
    * front velocity = ``gauge_upstream_D`` D / (t0 - t_first), t_first the first such row (the
      front's travel time from the gauge centre to the barrier face);
    * Fr = v_front / sqrt(g h cos(theta)). NaN when no row qualifies (or t0 is NaN).
    """
    t, n, vx, h = (np.asarray(a, float) for a in (t, ap_count, ap_vx, ap_depth))
    out = ApproachFlow()
    rows = (n >= 1) & (t < t0)
    if not rows.any():
        return out
    t_first = float(t[rows][0])
    out.time = t_first
    out.depth = float(np.mean(h[rows]))
    out.gauge_velocity = float(np.mean(vx[rows]))
    out.front_velocity = cfg.gauge_upstream_D * diameter / (t0 - t_first)
    if out.depth > 0:
        out.froude = out.front_velocity / math.sqrt(G * out.depth
                                                    * math.cos(math.radians(slope_deg)))
    return out


# --------------------------------------------------------------------------- clogging, stats


def is_jammed(t: np.ndarray, passed_mass: np.ndarray, grain_mass: float,
              arch_height_over_Hbar: float, cfg: MetricsConfig = DEFAULT, *,
              released_mass: float = math.nan) -> bool:
    """Permanently jammed: passed mass grows by less than ``clog_tolerance_grains`` grains over
    the final ``clog_window`` seconds, (if ``clog_requires_arch``) an arch stands at the end,
    and (if ``clog_min_retained`` > 0) at least that fraction of ``released_mass`` has not
    passed. Without a released mass the retention condition cannot hold: not jammed.
    """
    t = np.asarray(t, float)
    pm = np.asarray(passed_mass, float)
    if t.size == 0:
        return False
    tail = t >= t[-1] - cfg.clog_window
    growth = float(pm[-1] - pm[tail][0])
    stopped = growth < cfg.clog_tolerance_grains * grain_mass
    if cfg.clog_requires_arch and not arch_height_over_Hbar > 0:
        return False
    if cfg.clog_min_retained > 0:
        retained = 1.0 - float(pm[-1]) / released_mass if released_mass > 0 else math.nan
        if not retained >= cfg.clog_min_retained:
            return False
    return bool(stopped)


def clog_time(t: np.ndarray, passed_mass: np.ndarray, grain_mass: float,
              cfg: MetricsConfig = DEFAULT) -> float:
    """t_clog [s]: the first series time after which the passed mass grows by less than
    ``clog_tolerance_grains`` grain masses up to the end of the run, i.e. when the outlet
    last passed material (the time "clogged at" of a jammed case). The passed mass from
    ``fix massflow/mesh`` never decreases, so the condition holds from t_clog on."""
    t = np.asarray(t, float)
    pm = np.asarray(passed_mass, float)
    if t.size == 0:
        return math.nan
    rest = pm[-1] - pm < cfg.clog_tolerance_grains * grain_mass
    return float(t[int(np.argmax(rest))])


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """(p_hat, low, high): Wilson score interval of a binomial proportion k/n
    (``statsmodels.stats.proportion.proportion_confint(method="wilson")``).

    Why Wilson: with a handful of replicates (n = 3-10) and p near 0 or 1 the normal (Wald)
    interval collapses to zero width or leaves [0, 1]; Wilson's does neither.
    """
    if n <= 0:
        return math.nan, math.nan, math.nan
    lo, hi = proportion_confint(k, n, alpha=1 - confidence, method="wilson")
    p = k / n
    # the closed form rounds: at k = 0 (k = n) the bound is exactly 0 (1), and p lies inside
    return p, min(p, max(0.0, float(lo))) if k else 0.0, max(p, min(1.0, float(hi))) \
        if k < n else 1.0
