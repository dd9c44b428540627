"""Design numbers of one case: impact coefficients and the energy that passes the slit.

Why: a designer does not use a DEM force directly; guidelines write the load as a coefficient
times a reference pressure of the approach flow (``docs/design.md``):

* hydrodynamic ``alpha = F_max / (rho_b v^2 h w)`` (e.g. Hübl et al. 2009; Kwan 2012, GEO
  Report 270), with phi, v and h of the approach flow at the gauge at its peak momentum flux
  before F_max (:func:`design_flow`) and the bulk density ``rho_b = phi rho_s``;
* hydrostatic ``kappa = F_st / (0.5 rho_b g cos(theta) h_d^2 w)``, an earth-pressure-like
  coefficient of the deposit at rest against the barrier;
* the static load beside the sliding-block balance of the retained mass on the slope
  (:mod:`slitflow.metrics.static_load`), and whether the deposit reaches the barrier's top;
* the kinetic energy the passed grains carry at the gauge, against that of the same mass at
  that approach velocity and against the released block's peak kinetic energy (the paper's closing
  question).

The functions below are pure (arrays in, numbers out) so that ``tests/test_design.py`` pins each
one on a synthetic case; :func:`design_numbers` feeds them a case's tables.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from slitflow.metrics import static_load
from slitflow.metrics.core import G
from slitflow.metrics.tables import above_bed, bed_lift, grain_types, reference_sizes
from slitflow.study.derive import APPROACH_GAUGE_HALF_LENGTH_D

#: Band upstream of the barrier's upstream face whose grains give the deposit height h_d, in
#: grain diameters: wide enough to hold a few grains per y column, short enough that the
#: deposit's surface slope over it is small.
DEPOSIT_BAND_D = 3.0

#: Why phi, alpha and kappa are NaN when no approach-gauge row qualifies.
NO_FLOW = ("no approach flow at the gauge before the peak load (or no gauge columns in the "
           "series): phi, alpha, kappa NaN")

#: The per-case columns, in metrics.csv order.
COLUMNS = ["design_time", "design_velocity", "design_depth", "design_froude", "phi_approach",
           "rho_bulk", "deposit_height", "phi_deposit", "alpha", "kappa",
           "kappa_deposit", *static_load.COLUMNS, "E_pass_J", "E_app_J", "KE_peak_J",
           "E_pass_over_E_app", "E_pass_over_KE_peak"]


@dataclass
class DesignFlow:
    """The approach-gauge row the impact coefficients refer to (:func:`design_flow`)."""

    time: float = math.nan
    phi: float = math.nan
    velocity: float = math.nan
    depth: float = math.nan
    froude: float = math.nan
    flux: float = math.nan
    flag: str | None = None


def design_flow(t, ap_count, ap_vx, ap_depth, t0: float, t_lag: float, *, density: float,
                grain_volume: float, gauge_length: float, width: float,
                slope_deg: float) -> DesignFlow:
    """The flow at the approach gauge at its instant of peak momentum flux before F_max.

    Why: a dry surge reaches the gauge as a dilute front (phi ~ 0.1) and the peak load comes
    ``t_lag`` later, when the dense body arrives; the reference load rho_b v^2 h w of the
    guidelines (Hübl et al. 2009; Kwan 2012) is that of the flow that loads the barrier, so it
    is taken at the row where the gauge carries the largest momentum flux

        M(t) = rho_s ap_count V / L_g ap_vx^2   [N]

    (= rho_b v^2 h w, since rho_b h w = rho_s n V / L_g)

    among the rows with ``ap_count >= 1``, ``ap_depth > 0``, ``ap_vx > 0`` (flow towards the
    barrier, not grains thrown back from it) and ``t_first <= t <= t0 + t_lag`` (t_first the
    first row with a grain in the gauge, t0 + t_lag the time of F_max). At that
    row t*: phi* = n V / (L_g w h*), v* = ap_vx, h* = ap_depth, Fr* = v* / sqrt(g h* cos
    theta), M* = M(t*). All NaN, with :attr:`DesignFlow.flag` saying why, when no row
    qualifies (no grain at the gauge, t0 or t_lag undefined, or a zero-size gauge).
    """
    t, n, vx, h = (np.asarray(a, float) for a in (t, ap_count, ap_vx, ap_depth))
    out = DesignFlow()
    t_end = t0 + t_lag
    seen = n >= 1
    if not seen.any() or not math.isfinite(t_end) or not gauge_length > 0 or not width > 0:
        out.flag = NO_FLOW
        return out
    t_first = float(t[seen][0])
    rows = seen & (h > 0) & (vx > 0) & (t >= t_first) & (t <= t_end)
    if not rows.any():
        out.flag = NO_FLOW
        return out
    flux = np.where(rows, density * n * grain_volume / gauge_length * vx * vx, -np.inf)
    i = int(np.argmax(flux))
    out.time, out.velocity, out.depth, out.flux = float(t[i]), float(vx[i]), float(h[i]), \
        float(flux[i])
    out.phi = float(n[i] * grain_volume / (gauge_length * width * h[i]))
    out.froude = out.velocity / math.sqrt(G * out.depth * math.cos(math.radians(slope_deg)))
    return out


def deposit_height(x, y, z, radius, *, barrier_x: float, width: float, diameter: float,
                   band_D: float = DEPOSIT_BAND_D, floor: float = 0.0) -> tuple[float, float]:
    """(h_d, phi_d): the deposit's height and solid fraction just upstream of the barrier.

    The grains with ``barrier_x - band_D D <= x <= barrier_x`` are split into y columns one
    grain diameter wide across ``0 <= y <= width``; each column's top is ``max(z + r)`` of its
    grains above the floor ``floor`` (0 for an empty column, where there is no deposit), and
    h_d is the mean of the column tops. phi_d = summed grain volume (4/3 pi r^3) in the band /
    (band_D D w h_d). (0, NaN) when the band holds no grain. ``floor`` is the datum the depth
    is measured from: the flat bed's z = 0, or the top of a rough bed's fixed grains (the
    released grains start on it), which are not in x, y, z.
    """
    x, y, z, r = (np.asarray(a, float) for a in (x, y, z, radius))
    sel = (x >= barrier_x - band_D * diameter) & (x <= barrier_x) & (y >= 0) & (y <= width)
    ncol = max(1, int(round(width / diameter)))
    if not sel.any():
        return 0.0, math.nan
    col = np.minimum((y[sel] / (width / ncol)).astype(int), ncol - 1)
    top = np.zeros(ncol)
    np.maximum.at(top, col, np.maximum(z[sel] + r[sel] - floor, 0.0))
    h_d = float(np.mean(top))
    volume = float(np.sum(4.0 / 3.0 * math.pi * r[sel] ** 3))
    return h_d, volume / (band_D * diameter * width * h_d)


def hydrodynamic_coefficient(force: float, rho_b: float, v: float, h: float, w: float) -> float:
    """alpha = F / (rho_b v^2 h w); NaN when the reference load is not positive."""
    ref = rho_b * v * v * h * w
    return float(force / ref) if ref > 0 and math.isfinite(ref) else math.nan


def hydrostatic_coefficient(force: float, rho_b: float, slope_deg: float, h_d: float,
                            w: float) -> float:
    """kappa = F / (0.5 rho_b g cos(theta) h_d^2 w); NaN when the reference load is not
    positive."""
    ref = 0.5 * rho_b * G * math.cos(math.radians(slope_deg)) * h_d * h_d * w
    return float(force / ref) if ref > 0 and math.isfinite(ref) else math.nan


def passed_energy(diameter, vx, vy, vz, density: float) -> tuple[float, float]:
    """(E_pass [J], m_pass [kg]): summed 1/2 m |v|^2 and mass of the passed grains, with
    m = rho_s pi d^3 / 6 from each grain's recorded diameter and velocity at the gauge."""
    d, vx, vy, vz = (np.asarray(a, float) for a in (diameter, vx, vy, vz))
    m = density * math.pi * d ** 3 / 6.0
    return float(np.sum(0.5 * m * (vx * vx + vy * vy + vz * vz))), float(np.sum(m))


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 and math.isfinite(a) else math.nan


@dataclass
class DesignNumbers:
    """The per-case design columns (:data:`COLUMNS`) and why any of them is NaN."""

    design_time: float = math.nan
    design_velocity: float = math.nan
    design_depth: float = math.nan
    design_froude: float = math.nan
    phi_approach: float = math.nan
    rho_bulk: float = math.nan
    deposit_height: float = math.nan
    phi_deposit: float = math.nan
    alpha: float = math.nan
    kappa: float = math.nan
    kappa_deposit: float = math.nan
    E_pass_J: float = math.nan
    E_app_J: float = math.nan
    KE_peak_J: float = math.nan
    E_pass_over_E_app: float = math.nan
    E_pass_over_KE_peak: float = math.nan
    static: static_load.StaticLoad = field(default_factory=static_load.StaticLoad)
    flags: list[str] = field(default_factory=list)

    def columns(self) -> dict:
        d = asdict(self)
        d.pop("flags")
        d.update(d.pop("static"))
        return {c: d[c] for c in COLUMNS}


def mean_grain_volume(cj: dict, final_radius=None) -> tuple[float, str | None]:
    """(V, note): pi D^3 / 6 for equal grains; when the last frame's radii differ (graded
    grains) the mean volume released_mass / (rho_s count), with a note saying so."""
    p = cj["parameters"]["particles"]
    d = cj["derived"]
    rho = float(p["density"])
    if final_radius is not None and len(final_radius) \
            and np.ptp(np.asarray(final_radius, float)) > 0:
        return float(d["released_mass"]) / (rho * int(p["count"])), \
            "graded grains: phi from the mean grain volume released_mass / (rho_s count)"
    return math.pi * float(p["diameter"]) ** 3 / 6.0, None


def design_numbers(tables, row: dict) -> DesignNumbers:
    """The design numbers of one finished case from its tables (``CaseTables``) and its
    metrics row (``F_max_N``, ``F_st_N``, ``t0``, ``t_lag``).
    """
    cj = tables.case_json
    p, geo = cj["parameters"]["particles"], cj["parameters"]["geometry"]
    b = cj["derived"]["barrier"]
    rho_s, diameter = float(p["density"]), reference_sizes(cj)[0]
    width, slope = float(geo["width"]), float(cj["case"]["slope"])
    out = DesignNumbers()
    s, fin = tables.series, tables.final
    radius = None if fin is None else fin.columns.get("radius")
    volume, note = mean_grain_volume(cj, radius)
    if note:
        out.flags.append(note)

    flow = DesignFlow(flag=NO_FLOW)
    if s is not None and {"ap_count", "ap_depth", "ap_vx"} <= set(s.columns):
        flow = design_flow(
            s["time"], s["ap_count"], s["ap_vx"], above_bed(s["ap_depth"], cj), float(row["t0"]),
            float(row["t_lag"]), density=rho_s, grain_volume=volume,
            gauge_length=2 * APPROACH_GAUGE_HALF_LENGTH_D * diameter, width=width,
            slope_deg=slope)
    if flow.flag:
        out.flags.append(flow.flag)
    out.design_time, out.design_velocity = flow.time, flow.velocity
    out.design_depth, out.design_froude = flow.depth, flow.froude
    out.phi_approach = flow.phi
    out.rho_bulk = out.phi_approach * rho_s
    out.alpha = hydrodynamic_coefficient(float(row["F_max_N"]), out.rho_bulk, flow.velocity,
                                         flow.depth, width)

    if fin is not None:
        c = fin.columns
        keep = c["type"] <= grain_types(cj) if "type" in c else np.ones(len(c["x"]), bool)
        out.deposit_height, out.phi_deposit = deposit_height(
            c["x"][keep], c["y"][keep], c["z"][keep], c["radius"][keep],
            barrier_x=float(b["x"]), width=width, diameter=diameter, floor=bed_lift(cj))
        if out.deposit_height == 0:
            out.flags.append("no deposit at the barrier in the last frame: kappa NaN")
    out.kappa = hydrostatic_coefficient(float(row["F_st_N"]), out.rho_bulk, slope,
                                        out.deposit_height, width)
    out.kappa_deposit = hydrostatic_coefficient(float(row["F_st_N"]), out.phi_deposit * rho_s,
                                                slope, out.deposit_height, width)

    mu_b = cj["parameters"].get("contact", {}).get("friction_wall", math.nan)
    out.static = static_load.sliding_block(
        float(row["F_st_N"]), float(row.get("retained_mass", math.nan)), slope, float(mu_b))
    out.static.deposit_at_lid = static_load.deposit_at_lid(
        out.deposit_height, float(b.get("height", math.nan)), bed_lift(cj), diameter)

    pa = tables.passed
    if pa is not None and len(pa):
        out.E_pass_J, m_pass = passed_energy(pa["diameter"], pa["vx"], pa["vy"], pa["vz"], rho_s)
    else:
        out.E_pass_J, m_pass = 0.0, 0.0
    out.E_app_J = 0.5 * m_pass * flow.velocity * flow.velocity
    if s is not None and "ke" in s and len(s):
        out.KE_peak_J = float(np.max(s["ke"].to_numpy(float)))
    out.E_pass_over_E_app = _ratio(out.E_pass_J, out.E_app_J)
    out.E_pass_over_KE_peak = _ratio(out.E_pass_J, out.KE_peak_J)
    return out
