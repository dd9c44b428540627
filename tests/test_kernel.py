"""Reference kernel against closed-form results (no LIGGGHTS needed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slitflow import physics
from slitflow.kernel import ContactLaw, Plane, Simulation, Triangle
from slitflow.kernel.geometry import closest_point_on_triangle
from slitflow.kernel.laws import effective_shear, hertz_beta
from slitflow.kernel.rolling import cdt, epsd
from slitflow.kernel.tangential import history

D, RHO = 0.1, 2500.0
R = 0.5 * D
M = physics.sphere_mass(D, RHO)


def hooke_law(e=0.2, mu=0.577, **kw):
    g = physics.hooke_gamma(1e6, M, e)
    return ContactLaw(normal="hooke", mu=mu, kn=1e6, kt=2e6 / 7, gamman=g, gammat=g, **kw)


def drop(law, speed=1.0, dt=None, liggghts=True):
    tc = physics.hooke_contact_time(law.kn, M, 0.2) if law.normal == "hooke" else 5e-3
    dt = dt or tc / 1000
    sim = Simulation([[0, 0, R + 5 * dt * speed]], [[0, 0, -speed]], [[0, 0, 0]], R, M, law,
                     law, dt, walls=[Plane()], liggghts=liggghts)
    return sim.run(int(1.4 * tc / dt)), dt


@pytest.mark.parametrize("e", [0.2, 0.5, 0.9])
def test_linear_restitution_and_contact_time(e):
    law = hooke_law(e)
    tr, dt = drop(law)
    e_out = tr["v"][-1, 0, 2] / 1.0
    assert e_out == pytest.approx(e, rel=5e-3)
    ov = R - tr["x"][:, 0, 2]
    t_c = np.count_nonzero(ov > 0) * dt
    assert t_c == pytest.approx(physics.hooke_contact_time(1e6, M, e), rel=5e-3)


def test_force_limit_raises_restitution():
    free, _ = drop(hooke_law(0.2))
    lim, _ = drop(hooke_law(0.2, limit_force=True))
    assert lim["v"][-1, 0, 2] > free["v"][-1, 0, 2] * 1.5  # Schwager & Poeschel: 0.325


def test_hertz_elastic_impact_matches_theory():
    y = physics.effective_youngs(70e9, 0.33, None, None)
    law = ContactLaw(normal="hertz", mu=0.0, y_eff=y, g_eff=1e10, beta=0.0)
    m = physics.sphere_mass(0.2, 2700)
    tc = physics.hertz_contact_time(m, 0.1, y, 0.2)
    dt = tc / 2000
    sim = Simulation([[0, 0, 0.1 + 10 * dt * 0.2]], [[0, 0, -0.2]], [[0, 0, 0]], 0.1, m, law,
                     law, dt, walls=[Plane()])
    tr = sim.run(int(1.3 * tc / dt))
    ov = 0.1 - tr["x"][:, 0, 2]
    assert ov.max() == pytest.approx(physics.hertz_max_overlap(m, 0.1, y, 0.2), rel=1e-4)
    assert np.abs(tr["f"][:, 0, 2]).max() == pytest.approx(
        physics.hertz_max_force(m, 0.1, y, 0.2), rel=1e-4)
    assert np.count_nonzero(ov > 0) * dt == pytest.approx(tc, rel=2e-3)


def test_hertz_beta_and_shear_modulus():
    assert hertz_beta(0.2) == pytest.approx(-physics.damping_ratio(0.2))
    g = effective_shear(70e9, 0.33, 70e9, 0.33)
    g1 = 70e9 / (2 * 1.33)
    assert g == pytest.approx(1 / (2 * (2 - 0.33) / g1))


def test_coulomb_cap_and_liggghts_uncapped_damping():
    en = np.array([[0.0, 0.0, 1.0]])
    vtr = np.array([[1.0, 0.0, 0.0]])
    fn = np.array([10.0])
    # first step: small spring, LIGGGHTS adds the damping uncapped
    ft, sh = history(np.zeros((1, 3)), vtr, en, np.array([1e3]), np.array([100.0]), 0.5, fn,
                     1e-4)
    assert ft[0, 0] == pytest.approx(-1e3 * 1e-4 - 100.0)
    assert abs(ft[0, 0]) > 0.5 * 10.0
    # textbook (Luding): the whole force is capped at mu Fn
    ft, sh = history(np.zeros((1, 3)), vtr, en, np.array([1e3]), np.array([100.0]), 0.5, fn,
                     1e-4, liggghts=False)
    assert np.linalg.norm(ft) == pytest.approx(5.0)
    # sliding spring: rescaled so that kt |xi| = mu Fn
    ft, sh = history(np.array([[1.0, 0, 0]]), vtr, en, np.array([1e3]), np.array([0.0]), 0.5,
                     fn, 1e-4)
    assert np.linalg.norm(ft) == pytest.approx(5.0)
    assert 1e3 * np.linalg.norm(sh) == pytest.approx(5.0)


def test_cdt_torque_is_constant_and_torsion_free():
    en = np.array([[0.0, 0.0, 1.0]] * 2)
    wr = np.array([[0.0, 1e-6, 0.0], [3.0, 0.0, 3.0]])
    m = cdt(wr, en, np.array([10.0, 10.0]), 0.1, np.array([0.05, 0.05]))
    assert np.linalg.norm(m[0]) == pytest.approx(0.1 * 10 * 0.05)
    assert m[1, 2] == 0.0
    assert np.linalg.norm(m[1]) == pytest.approx(0.1 * 10 * 0.05 / math.sqrt(2))


def test_epsd_spring_caps_at_full_mobilisation():
    en = np.array([[0.0, 0.0, 1.0]])
    wr = np.array([[0.0, 1.0, 0.0]])
    hist = np.zeros((1, 3))
    for _ in range(2000):
        m, hist = epsd(hist, wr, en, np.array([1e6]), np.array([0.0]), np.array([12.8]), R,
                       0.1356, 1e-5, np.array([1.4 * M * R * R]), 0.3)
    assert np.linalg.norm(m) == pytest.approx(0.1356 * 12.8 * R)


def test_sliding_sphere_rolls_at_five_sevenths_textbook_free_of_onset():
    law = hooke_law(0.2, tangential_damping=False).with_(gammat=0.0)
    z = R - M * 9.81 / 1e6
    sim = Simulation([[0, 0, z]], [[1.0, 0, 0]], [[0, 0, 0]], R, M, law, law, 1e-5,
                     walls=[Plane()], gravity=(0, 0, -9.81))
    tr = sim.run(8000, every=10)
    t, vx, wy = tr["step"] * 1e-5, tr["v"][:, 0, 0], tr["omega"][:, 0, 1]
    early = t < 0.03
    slope = np.polyfit(t[early & (t > 0.005)], vx[early & (t > 0.005)], 1)[0]
    assert -slope == pytest.approx(0.577 * 9.81, rel=1e-3)
    late = t > 0.06  # undamped tangential spring: average over its oscillation
    assert vx[late].mean() == pytest.approx(5 / 7, rel=2e-3)
    assert R * wy[late].mean() == pytest.approx(vx[late].mean(), rel=2e-3)


def test_triangle_contact_equals_plane_contact_inside_face():
    law = hooke_law(0.5)
    tri = Triangle((-1, -1, 0), (1, -1, 0), (0, 1, 0))
    out = []
    for wall in (Plane(), tri):
        sim = Simulation([[0, 0, R + 1e-5]], [[0, 0, -1.0]], [[0, 0, 0]], R, M, law, law, 4e-6,
                         walls=[wall])
        out.append(sim.run(1500)["v"][-1, 0, 2])
    assert out[0] == pytest.approx(out[1], rel=1e-12)
    assert out[0] == pytest.approx(0.5, rel=5e-3)


def test_closest_point_on_triangle_regions():
    a, b, c = (0, 0, 0), (1, 0, 0), (0, 1, 0)
    p = np.array([[0.2, 0.2, 1.0], [-1, -1, 0], [2, -0.5, 0.3], [0.6, 0.6, 0]])
    q = closest_point_on_triangle(p, a, b, c)
    np.testing.assert_allclose(q[0], [0.2, 0.2, 0])
    np.testing.assert_allclose(q[1], [0, 0, 0])
    np.testing.assert_allclose(q[2], [1, 0, 0])
    np.testing.assert_allclose(q[3], [0.5, 0.5, 0])


def test_pair_momentum_conserved():
    law = hooke_law(0.3)
    sim = Simulation([[-R - 1e-5, 0, 0], [R + 1e-5, 0.01, 0]], [[0.5, 0, 0], [-0.5, 0, 0]],
                     np.zeros((2, 3)), R, M, law, law, 3e-6)
    tr = sim.run(2000)
    p = (tr["v"][-1] * M).sum(axis=0)
    np.testing.assert_allclose(p, 0.0, atol=1e-12)
    assert np.abs(tr["omega"][-1]).max() > 0  # off-centre: friction spun them up
