"""Impact coefficients from the undisturbed flow: a barrier case beside its free-field companion.

Why: the approach gauge (:mod:`slitflow.metrics.design`) lies 10 D upstream of a barrier that
already sends its deposit back up the channel, so the flow it measures is the flow the barrier
has changed. The guidelines' reference load rho_b v^2 h w (Hübl et al. 2009; Kwan 2012, GEO
Report 270) is that of the *undisturbed* flow at the barrier's position, which only a run
without the barrier has. A study with ``sweep.free_field = true`` adds that run per distinct
flow (``barrier.kind = "none"``, id ``theta<slope>_free``); its deck records the free-field
gauge around the barrier's position in the series (``ff_count``, ``ff_vx``, ``ff_depth``,
``ff_phi``).

The free-field design row is the one of peak momentum flux

    M(t) = rho_s phi v^2 h w   [N]   (= rho_b v^2 h w, rho_b = phi rho_s)

over the whole companion run, among the rows with a grain in the window moving downslope
(:func:`free_field_flow`). The peak rather than the row at the barrier case's F_max time: the
guidelines size the barrier for the largest dynamic load the undisturbed flow brings, and a
barrier's F_max comes when its deposit has already slowed the flow upstream (the two times are
both recorded, ``ff_time`` and ``design_time``). With it,

* ``alpha_ff = F_max / M_ff``,
* ``kappa_ff = F_st / (0.5 rho_b,ff g cos(theta) h_d^2 w)``, h_d the barrier case's deposit,
* ``Fr_ff = v_ff / sqrt(g h_ff cos(theta))``,

beside the approach gauge's ``alpha`` and ``kappa`` and their ratios (:func:`pair_free_field`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from slitflow.metrics.design import hydrodynamic_coefficient, hydrostatic_coefficient
from slitflow.physics import GRAVITY as G

#: The free-field flow's columns of a companion's own row (copied onto its barrier cases).
FLOW_COLUMNS = ["ff_time", "ff_velocity", "ff_depth", "ff_phi", "ff_rho_bulk", "ff_froude",
                "ff_flux_N", "ff_width"]
#: The pairing's columns of a barrier case's row.
PAIR_COLUMNS = ["companion", "alpha_ff", "kappa_ff", "alpha_ff_over_alpha",
                "kappa_ff_over_kappa"]
#: Every free-field column of metrics.csv, in order (NaN where there is no companion).
COLUMNS = ["free_field", *FLOW_COLUMNS, *PAIR_COLUMNS]
#: The series columns the free-field gauge writes.
SERIES = ("ff_count", "ff_vx", "ff_depth", "ff_phi")
#: A companion's own row reports no barrier metric: these are NaN there (it has no barrier).
BARRIER_METRICS = ("t0", "arch_height_over_Hbar", "F_max_N", "F_max_N_avg", "F_max_N_ma",
                   "M_max_x", "M_max_over", "M_max_over_avg", "F_over_F0", "F_over_Fst",
                   "F_st_N", "F0_N", "t_lag", "t_lag_ma", "jammed", "t_clog", "slit_width",
                   "slit_over_r", "S_over_D50", "S_over_Dmax", "open_width", "open_area_ratio",
                   "design_time", "design_velocity", "design_depth", "design_froude",
                   "phi_approach", "rho_bulk", "deposit_height", "phi_deposit", "alpha",
                   "kappa", "kappa_deposit", "W_downslope_N", "W_basal_limit_N",
                   "F_st_over_W_downslope", "F_st_over_W_basal_limit", "deposit_at_lid",
                   "E_pass_J", "E_app_J", "E_pass_over_E_app")

NO_FREE_FLOW = "no grain moving downslope in the free-field gauge: ff_* NaN"


@dataclass
class FreeFieldFlow:
    """The free-field gauge's row of peak momentum flux (:func:`free_field_flow`)."""

    time: float = math.nan
    velocity: float = math.nan
    depth: float = math.nan
    phi: float = math.nan
    rho_bulk: float = math.nan
    froude: float = math.nan
    flux: float = math.nan
    width: float = math.nan
    flag: str | None = None

    def columns(self) -> dict:
        return {"ff_time": self.time, "ff_velocity": self.velocity, "ff_depth": self.depth,
                "ff_phi": self.phi, "ff_rho_bulk": self.rho_bulk, "ff_froude": self.froude,
                "ff_flux_N": self.flux, "ff_width": self.width}


def free_field_flow(t, count, vx, depth, phi, *, density: float, width: float,
                    slope_deg: float) -> FreeFieldFlow:
    """The undisturbed flow at the barrier's position at its peak momentum flux.

    Among the series rows with ``count >= 1``, ``depth > 0``, ``vx > 0`` and ``0 < phi``, the
    one of largest M = rho_s phi vx^2 depth w [N] (the guidelines' rho_b v^2 h w): there
    v = vx, h = depth (above the bed), phi, rho_b = phi rho_s, Fr = v / sqrt(g h cos theta).
    All NaN with :attr:`FreeFieldFlow.flag` when no row qualifies.
    """
    t, n, v, h, f = (np.asarray(a, float) for a in (t, count, vx, depth, phi))
    out = FreeFieldFlow(width=float(width))
    rows = (n >= 1) & (h > 0) & (v > 0) & (f > 0)
    if not rows.any() or not width > 0:
        out.flag = NO_FREE_FLOW
        return out
    flux = np.where(rows, density * f * v * v * h * width, -np.inf)
    i = int(np.argmax(flux))
    out.time, out.velocity, out.depth, out.phi = float(t[i]), float(v[i]), float(h[i]), \
        float(f[i])
    out.rho_bulk, out.flux = out.phi * density, float(flux[i])
    out.froude = out.velocity / math.sqrt(G * out.depth * math.cos(math.radians(slope_deg)))
    return out


def is_companion(cj: dict) -> bool:
    """True for the case.json of a barrier-less case (``case.free_field``)."""
    return bool(cj.get("case", {}).get("free_field"))


def companion_columns(row: dict, series: pd.DataFrame | None, cj: dict, depth) -> list[str]:
    """A companion's row in place: every barrier metric NaN (:data:`BARRIER_METRICS`), its
    free-field flow (:data:`FLOW_COLUMNS`) from the series; ``depth`` is ``ff_depth`` above
    the bed. Returns the flags."""
    row.update({k: math.nan for k in BARRIER_METRICS if k in row})
    row["free_field"] = True
    if series is None or not set(SERIES) <= set(series.columns):
        return ["free field: no free-field gauge columns in the series: ff_* NaN"]
    p = cj["parameters"]
    flow = free_field_flow(series["time"], series["ff_count"], series["ff_vx"], depth,
                           series["ff_phi"], density=float(p["particles"]["density"]),
                           width=float(p["geometry"]["width"]),
                           slope_deg=float(cj["case"]["slope"]))
    row.update(flow.columns())
    return [f"free field: {flow.flag}"] if flow.flag else []


def companion_mask(column: pd.Series) -> pd.Series:
    """Which rows of a ``free_field`` column are companions: True as a bool, a numpy bool or
    the text a CSV read back holds; NaN (a row from before the column existed) is not."""
    return column.astype(object).map(lambda v: str(v) == "True").astype(bool)


def flow_keys(df: pd.DataFrame) -> list[str]:
    """The columns that make a flow: slope, contact setting, seed and the swept fields but the
    barrier's (``barrier.*``), which the companion does not have."""
    return ["slope", "model", "rolling", "seed",
            *[c for c in df.columns if "." in str(c) and not str(c).startswith("barrier.")]]


def _key(r, keys) -> tuple:
    return tuple(round(float(r[k]), 9) if isinstance(r[k], float) and math.isfinite(r[k])
                 else r[k] for k in keys)


def pair_free_field(df: pd.DataFrame) -> list[str]:
    """Each barrier case beside its free-field companion (same :func:`flow_keys`), in place:
    the companion's id and flow (:data:`FLOW_COLUMNS`), and

    * ``alpha_ff = F_max_N / ff_flux_N`` (= F_max / (rho_b,ff v_ff^2 h_ff w)),
    * ``kappa_ff = F_st_N / (0.5 ff_rho_bulk g cos(theta) deposit_height^2 ff_width)``,
    * ``alpha_ff_over_alpha``, ``kappa_ff_over_kappa``: how far the free-field reading is from
      the approach gauge's.

    NaN where a case has no finished companion. Returns the paired cases."""
    for c in COLUMNS:
        if c not in df:
            df[c] = False if c == "free_field" else math.nan
    df["free_field"] = companion_mask(df["free_field"])
    df["companion"] = df["companion"].astype(object)
    keys = flow_keys(df)
    done = df[(df["state"] == "done") & df["free_field"]]
    companions = {_key(r, keys): r for _, r in done.iterrows()}
    paired = []
    for i, r in df[~df["free_field"]].iterrows():
        ff = companions.get(_key(r, keys))
        if ff is None:
            continue
        for c in FLOW_COLUMNS:
            df.at[i, c] = ff[c]
        df.at[i, "companion"] = ff["case"]
        alpha = hydrodynamic_coefficient(float(r["F_max_N"]), float(ff["ff_rho_bulk"]),
                                         float(ff["ff_velocity"]), float(ff["ff_depth"]),
                                         float(ff["ff_width"]))
        kappa = hydrostatic_coefficient(float(r["F_st_N"]), float(ff["ff_rho_bulk"]),
                                        float(r["slope"]), float(r["deposit_height"]),
                                        float(ff["ff_width"]))
        df.at[i, "alpha_ff"], df.at[i, "kappa_ff"] = alpha, kappa
        df.at[i, "alpha_ff_over_alpha"] = _ratio(alpha, float(r["alpha"]))
        df.at[i, "kappa_ff_over_kappa"] = _ratio(kappa, float(r["kappa"]))
        paired.append(str(r["case"]))
    return paired


def _ratio(a: float, b: float) -> float:
    return a / b if math.isfinite(a) and math.isfinite(b) and b != 0 else math.nan
