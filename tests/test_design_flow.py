"""The designer's-flow figure and section (slitflow.report.design_flow) and the impact
relations they draw (slitflow.metrics.impact_models)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from slitflow.metrics.impact_models import (
    alpha_cui,
    alpha_hubl,
    alpha_momentum,
    earth_pressure,
    fit_momentum,
)
from slitflow.metrics.trends import fit_log_trend
from slitflow.report.design_flow import fig_design_flow, flow_cases, markdown_section


def test_published_relations_at_fr_one_and_four():
    """At Fr = 1 each relation is its prefactor (plus k/2 for the momentum balance); at Fr = 4
    the power laws fall by 4^-1.5 = 1/8 and 4^-0.4."""
    assert alpha_cui(1.0) == pytest.approx(5.3)
    assert alpha_cui(4.0) == pytest.approx(5.3 / 8)
    assert alpha_hubl(4.0) == pytest.approx(5.0 * 4 ** -0.4)
    assert alpha_momentum(1.0) == pytest.approx(1.5)
    assert alpha_momentum(2.0, a=0.5, k=2.0) == pytest.approx(0.5 + 2.0 / 8)


def test_earth_pressure_coefficients_at_thirty_degrees():
    """sin 30 deg = 1/2: Rankine's K_a = 1/3 and K_p = 3, Jaky's K_0 = 1/2; a frictionless
    fill (phi = 0) is hydrostatic, every coefficient 1."""
    k = earth_pressure(30.0)
    assert k["K_a"] == pytest.approx(1 / 3) and k["K_p"] == pytest.approx(3.0)
    assert k["K_0"] == pytest.approx(0.5)
    assert all(v == pytest.approx(1.0) for v in earth_pressure(0.0).values())


def test_momentum_fit_recovers_its_coefficients():
    rng = np.random.default_rng(3)
    fr = np.linspace(1.0, 5.0, 12)
    alpha = alpha_momentum(fr, a=1.2, k=3.0) + rng.normal(0, 0.02, fr.size)
    fit = fit_momentum(fr, alpha)
    assert fit.n == 12
    assert fit.a == pytest.approx(1.2, abs=0.05) and fit.k == pytest.approx(3.0, abs=0.2)
    assert fit.a_ci[0] < 1.2 < fit.a_ci[1] and fit.k_ci[0] < 3.0 < fit.k_ci[1]
    assert fit.r2 > 0.99
    assert fit_momentum([1.0, 2.0], [1.0, 2.0]) is None  # two points fit no two-parameter line


def test_log_trend_is_the_change_per_doubling():
    """y = 40 + 12 log2 x: doubling x adds 12, whatever x; the fit finds it inside its
    interval, and the interval narrows with less noise."""
    rng = np.random.default_rng(5)
    x = np.geomspace(1.5, 5.5, 9)
    y = 40.0 + 12.0 * np.log2(x) + rng.normal(0, 2.0, x.size)
    fit = fit_log_trend(x, y)
    assert fit.n == 9 and fit.x_range == pytest.approx((1.5, 5.5))
    assert fit.b_ci[0] < 12.0 < fit.b_ci[1]
    assert fit.predict(4.0) - fit.predict(2.0) == pytest.approx(fit.b)
    quiet = fit_log_trend(x, 40.0 + 12.0 * np.log2(x) + rng.normal(0, 0.2, x.size))
    assert quiet.b_ci[1] - quiet.b_ci[0] < 0.3 * (fit.b_ci[1] - fit.b_ci[0])
    assert fit_log_trend([1.0, 2.0, -1.0], [1.0, 2.0, 3.0]) is None  # x <= 0 is dropped


def _metrics() -> pd.DataFrame:
    rows = []
    for fr in (1.6, 2.2, 3.0, 4.0):
        for closed, sr in ((True, 6.0), (False, 6.0), (False, 10.0)):
            rows.append(dict(case=f"c{fr}_{closed}_{sr}", state="done", closed=closed,
                             slit_over_r=sr, ff_froude=fr, ff_velocity=2 * fr, ff_depth=0.3,
                             alpha_ff=alpha_momentum(fr, 1.0, 4.0), kappa_ff=5.0, alpha=3.0,
                             kappa_deposit=2.0, mu_b=0.577,
                             F_max_N=2e4, hF_over_h_peak=0.3, edge_factor_peak=1.8,
                             pct_not_retained=0.0 if closed else 20.0 * fr,
                             jammed=not closed and sr == 6.0, t_clog=5.0 if sr == 6.0 else
                             np.nan))
    rows.append(dict(case="free", state="done", closed=False, slit_over_r=np.nan,
                     ff_froude=2.0, alpha_ff=np.nan))  # a companion has no alpha_ff
    rows.append(dict(case="pending", state="pending", closed=True, slit_over_r=6.0,
                     ff_froude=2.0, alpha_ff=np.nan))
    return pd.DataFrame(rows)


def test_cases_section_and_figure(tmp_path):
    m = _metrics()
    d = flow_cases(m)
    assert len(d) == 12 and list(d["barrier"].unique()) == ["closed", "S/D = 3", "S/D = 5"]
    lines = markdown_section(m)
    assert sum(line.startswith("| closed |") for line in lines) == 4
    closed_fit = next(line for line in lines if line.startswith("- closed"))
    assert "a = 1.00" in closed_fit and "k = 4.00" in closed_fit
    png, svg = fig_design_flow(m, tmp_path)
    assert png.stat().st_size > 30_000 and svg.exists()


def test_kappa_panel_draws_the_earth_pressure_at_the_grains_friction_angle():
    """mu = 0.577 is phi = 30 deg: the panel's Rankine passive line is at K_p = 3, and each
    barrier has a kappa_ff and a kappa_deposit series."""
    import matplotlib.pyplot as plt

    from slitflow.report.design_flow import _kappa_panel

    d = flow_cases(_metrics())
    fig, ax = plt.subplots()
    _kappa_panel(ax, d, {"closed": "C0", "S/D = 3": "C1", "S/D = 5": "C2"})
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    plt.close(fig)
    passive = next(ln for label, ln in lines.items() if label.startswith("Rankine passive"))
    assert "φ = 30°" in passive.get_label()
    assert np.allclose(passive.get_ydata(), 3.0, rtol=1e-3)
    assert {"closed: κ_ff", "closed: κ_deposit", "S/D = 5: κ_deposit"} <= set(lines)


def test_no_section_without_companions():
    m = _metrics().drop(columns=["alpha_ff"])
    assert flow_cases(m).empty
    assert markdown_section(m) == []
