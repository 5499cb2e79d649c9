"""Exact linear response and strain energy (thesis §4.4, §5.1.2)."""

import numpy as np
import pytest

from mmlib import examples, gains, simulate
from mmlib.structures import LinearModel
from mmlib.testing import assert_abs_close, assert_rel_close


def test_sdof_matches_closed_form():
    m, k, c = 2.0, 800.0, 4.0
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    t = np.linspace(0, 3, 301)
    X = simulate.free_response(A, [0.01, 0.0], t)
    wn, z = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - z**2)
    x = 0.01 * np.exp(-z * wn * t) * (np.cos(wd * t) + z * wn / wd * np.sin(wd * t))
    assert_abs_close(X[:, 0], x, 1e-14, "x(t)")
    # non-uniform sampling gives the same numbers
    tn = np.sort(np.concatenate([t[::7], [0.123, 2.71]]))
    Xn = simulate.free_response(A, [0.01, 0.0], tn)
    assert_abs_close(Xn[:, 0], np.interp(tn, t, x) * 0 + 0.01 * np.exp(-z * wn * tn) * (
        np.cos(wd * tn) + z * wn / wd * np.sin(wd * tn)), 1e-14, "x(t) non-uniform")


def test_energy_conserved_without_gains_damping():
    # joint spring, no damper: strain + kinetic + joint-spring energy constant
    m = examples.single_link(20.0)
    P, D = np.array([[3.0]]), np.array([[0.0]])
    t = np.linspace(0, 5, 2001)
    r = simulate.simulate_release(m, ["theta_r"], P, D, t, base=["y_b", "theta_b"],
                                  q_b0=[0.01, 0.0])
    Ktot = m.K.copy()
    Ktot[2, 2] += 3.0
    E = 0.5 * np.einsum("ki,ij,kj->k", r.q, Ktot, r.q) + \
        0.5 * np.einsum("ki,ij,kj->k", r.qd, m.M, r.qd)
    assert_rel_close(E, E[0], 1e-9, "total energy")
    assert_rel_close(r.V[0], 0.5 * r.q[0, :2] @ m.K[:2, :2] @ r.q[0, :2], 1e-14, "V(0)")


def test_static_initial_shape_is_guyan():
    from mmlib.models import SARA_BASE, SARA_JOINTS, laura_sara
    m = laura_sara(-15, 30, -60, 0).drop(["theta_S3"])
    x0 = simulate.base_deflection_state(m, SARA_BASE, [0.0, 0.01, 0.0], rigid=SARA_JOINTS[:2])
    q = x0[:m.n]
    assert_abs_close(q[m.index(SARA_BASE)], [0.0, 0.01, 0.0], 1e-15, "base deflection")
    f = m.K @ q  # a static load on the base only
    others = [i for i in range(m.n) if i not in m.index(SARA_BASE)]
    assert np.abs(f[others]).max() < 1e-9 * np.abs(f).max()
    assert np.all(x0[m.n:] == 0)


def test_bad_input():
    A = np.eye(2)
    with pytest.raises(ValueError, match="strictly increasing"):
        simulate.free_response(A, [1, 0], [0, 1, 1])
    with pytest.raises(ValueError, match="len"):
        simulate.free_response(A, [1, 0, 0], [0, 1])
    m = examples.single_link()
    with pytest.raises(ValueError, match="q_b0 must have 2"):
        simulate.base_deflection_state(m, ["y_b", "theta_b"], [0.01])
    with pytest.raises(ValueError, match="shape"):
        simulate.base_deflection_state(m, ["y_b", "theta_b"], [0.01, 0], shape="kink")


# -- release metrics (issue 21: the budget every comparison states) ------------------------------
def test_release_peak_torque_is_bounds_pd_peak_torque():
    """The same peak from the expm response as from bounds' eigen-decomposition (another path)."""
    from mmlib import bounds, recipes

    g = recipes.ols_gains("im", 30.0, 60.0, 0.0)
    m = g.plant()
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    t = np.linspace(0.0, 20.0, 4000)
    cl = gains.closed_loop(m.M, m.K, g.P, g.D, m.index(g.joints))
    r = simulate.release_metrics(simulate.free_response(cl.A, x0, t), m.index(g.joints), g.P,
                                 g.D, t)
    ref = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=20.0, samples=4000)
    assert r.peak_torque_Nm == pytest.approx(ref, rel=1e-9)
    assert r.t_end_s == 20.0 and r.samples == 4000


def test_release_excursion_and_rate_of_an_overdamped_joint():
    # J th'' + D th' + P th = 0 from th0, overdamped: |th| is largest at t = 0 and the rate peaks
    # where th'' = 0; both from the closed form th = a e^{s1 t} + b e^{s2 t}
    J, P, D, th0 = 0.5, 8.0, 20.0, 0.2
    m = LinearModel(["th"], np.array([[J]]), np.zeros((1, 1)))
    cl = gains.closed_loop(m.M, m.K, np.array([[P]]), np.array([[D]]), [0])
    t = np.linspace(0.0, 10.0, 200001)
    r = simulate.release_metrics(simulate.free_response(cl.A, [th0, 0.0], t), [0], [[P]], [[D]], t)
    s1, s2 = np.roots([J, D, P])
    a, b = th0 * s2 / (s2 - s1), -th0 * s1 / (s2 - s1)
    tp = np.log((b * s2 ** 2) / (-a * s1 ** 2)) / (s1 - s2)  # th''(tp) = 0
    rate = abs(a * s1 * np.exp(s1 * tp) + b * s2 * np.exp(s2 * tp))
    assert r.peak_excursion_rad == pytest.approx(th0, rel=1e-12)
    assert r.peak_rate_rad_per_s == pytest.approx(rate, rel=1e-6)  # sampled peak, 5e-5 s steps
    assert r.peak_torque_Nm == pytest.approx(P * th0, rel=1e-12)  # tau(0) = P th0, then decays


def test_release_metrics_refuse_a_mismatched_record():
    with pytest.raises(ValueError, match="one row per time"):
        simulate.release_metrics(np.zeros((3, 4)), [1], [[1.0]], [[1.0]], [0.0, 1.0])


def test_release_peaks_sample_for_the_fastest_pole():
    """The peaks on release_peaks' own grid are those of a 400 001-sample response, to 0.31 %."""
    from mmlib import recipes

    g = recipes.ols_gains("im", 45.0, -90.0, 0.0)
    m = g.plant()
    idx = m.index(g.joints)
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    cl = gains.closed_loop(m.M, m.K, g.P, g.D, idx)
    fine = np.linspace(0.0, 9.8, 400_001)
    ref = simulate.release_metrics(simulate.free_response(cl.A, x0, fine), idx, g.P, g.D, fine)
    r = simulate.release_peaks(cl.A, x0, idx, g.P, g.D, 9.8)
    for name in ("peak_torque_Nm", "peak_excursion_rad", "peak_rate_rad_per_s"):
        a, b = getattr(r, name), getattr(ref, name)
        assert b * (1 - 3.1e-3) <= a <= b * (1 + 1e-9), name  # 40 points per fastest cycle
