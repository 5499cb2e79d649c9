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
    """The same peak from free_response's step-by-step expm response as from bounds' (blocked
    powers of expm(A dt), simulate.peak_torque)."""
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


# -- the one response routine: transition matrix and peak torque (issue 21, item 1) -------------
def _joint(w, z, J=1.0):
    """J q'' + D q' + P q = 0 with P = J w^2, D = 2 z w J: the closed loop of one joint."""
    m = LinearModel(["q"], np.array([[J]]), np.zeros((1, 1)))
    P, D = J * w**2, 2 * z * w * J
    return gains.closed_loop(m.M, m.K, np.array([[P]]), np.array([[D]]), [0]).A, P, D


def test_transition_matrix_is_the_closed_form_step():
    w, z, dt = 3.0, 0.1, 0.37
    A, _, _ = _joint(w, z)
    wd, sg = w * np.sqrt(1 - z**2), z * w
    e, c, s = np.exp(-sg * dt), np.cos(wd * dt), np.sin(wd * dt)
    Phi = e * np.array([[c + sg / wd * s, s / wd], [-w**2 / wd * s, c - sg / wd * s]])
    assert_abs_close(simulate.transition_matrix(A, dt), Phi, 1e-15, "expm(A dt)")
    with pytest.raises(ValueError, match="dt"):
        simulate.transition_matrix(A, -1.0)


def test_peak_torque_of_a_released_damped_joint_is_the_closed_form():
    """q'' + 2 zeta w q' + w^2 q = 0 from q0: tau = P q + D q' = q0 w^2 e^(-sigma t)
    (cos wd t - sigma/wd sin wd t), |tau| largest at t = 0 (P q0) and, after it, at the
    extremum t1 = (pi - 2 atan(sigma/wd)) / wd; the damper's own torque D q' peaks at
    t* = atan2(wd, sigma) / wd with D q0 w e^(-sigma t*)."""
    w, z, q0 = 4.0, 0.15, 0.02
    A, P, D = _joint(w, z)
    wd, sg = w * np.sqrt(1 - z**2), z * w
    t = np.linspace(0.0, 10.0, 4001)
    assert simulate.peak_torque(A, [[P, D]], [q0, 0.0], t) == pytest.approx(P * q0, rel=1e-13)
    t1 = (np.pi - 2 * np.arctan(sg / wd)) / wd
    tt = t1 + np.linspace(0.0, 10.0, 4001)  # a window that starts at the extremum
    assert_rel_close(simulate.peak_torque(A, [[P, D]], [q0, 0.0], tt),
                     q0 * w**2 * np.exp(-sg * t1), 1e-12, "peak after t1")
    ts = np.arctan2(wd, sg) / wd
    t = np.linspace(0.0, 25 * ts, 2501)  # t* is sample 100
    assert_rel_close(simulate.peak_torque(A, [[0.0, D]], [q0, 0.0], t),
                     D * q0 * w * np.exp(-sg * ts), 1e-12, "damper torque peak")
    # non-uniform samples (free_response at every sample) give the same peak
    tn = np.sort(np.concatenate([t[::13], [ts]]))
    assert_rel_close(simulate.peak_torque(A, [[0.0, D]], [q0, 0.0], tn),
                     D * q0 * w * np.exp(-sg * ts), 1e-12, "non-uniform samples")


def test_peak_torque_is_the_eigen_formula_on_a_random_stable_system():
    """The removed eigen-decomposition path (W diag(exp(s t)) W^-1 x0) on a random stable
    6 x 6 system, 4000 samples: the same peak to 1e-10."""
    rng = np.random.default_rng(21)
    blocks = []
    for sg, wd in zip(rng.uniform(0.05, 2.0, 3), rng.uniform(0.5, 30.0, 3)):
        blocks.append(np.array([[-sg, wd], [-wd, -sg]]))
    L = np.zeros((6, 6))
    for i, b in enumerate(blocks):
        L[2 * i:2 * i + 2, 2 * i:2 * i + 2] = b
    T = rng.standard_normal((6, 6)) + 3 * np.eye(6)
    A = T @ L @ np.linalg.inv(T)
    G = rng.standard_normal((2, 6))
    x0 = rng.standard_normal(6)
    t = np.linspace(0.0, 12.0, 4000)
    s, W = np.linalg.eig(A)
    c = np.linalg.solve(W, x0.astype(complex))
    ref = float(np.abs(G @ np.real(W @ (c[:, None] * np.exp(np.outer(s, t))))).max())
    assert_rel_close(simulate.peak_torque(A, G, x0, t), ref, 1e-10, "peak torque")
    # and the blocked powers are free_response's step-by-step response
    X = simulate.free_response(A, x0, t)
    assert_rel_close(simulate.peak_torque(A, G, x0, t), np.abs(X @ G.T).max(), 1e-12, "stepping")


def test_peak_torque_of_defective_systems():
    """Where an eigen-decomposition fails (defective A), expm does not: a joint without gain
    (double zero pole) and a critically damped joint (double pole at -w)."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])  # q'' = 0: q = q0 + v0 t
    t = np.linspace(0.0, 2.0, 201)
    assert simulate.peak_torque(A, [[1.0, 0.0]], [0.0, 1.0], t) == pytest.approx(2.0, rel=1e-14)
    w, q0 = 5.0, 0.01
    A, P, D = _joint(w, 1.0)  # q = q0 (1 + w t) e^(-w t), q' = -q0 w^2 t e^(-w t)
    t = np.linspace(0.0, 40.0 / w, 4001)  # 1/w is sample 100
    assert_rel_close(simulate.peak_torque(A, [[0.0, D]], [q0, 0.0], t),
                     D * q0 * w / np.e, 1e-12, "critically damped joint")


def test_peak_torque_of_an_unstable_loop_is_infinite():
    A = np.array([[0.0, 1.0], [-4.0, 0.1]])  # negative damping
    assert simulate.peak_torque(A, [[1.0, 0.0]], [1.0, 0.0], np.linspace(0, 1, 11)) == np.inf
    with pytest.raises(ValueError, match="columns"):
        simulate.peak_torque(A, [[1.0, 0.0, 0.0]], [1.0, 0.0], np.linspace(0, 1, 11))



def test_peak_torque_of_an_overflowing_response_is_infinite_not_a_number():
    """Both poles at -1 (stable), but the transient 1e300 t e^-t times a gain of 1e10 exceeds
    floating point: no finite peak (inf, over any budget), never NaN or a number read from it."""
    A = np.array([[-1.0, 1e300], [0.0, -1.0]])
    pk = simulate.peak_torque(A, [[1e10, 0.0]], [0.0, 1.0], np.linspace(0.0, 5.0, 51))
    assert pk == np.inf


@pytest.mark.parametrize("k", [1, 2, 7, 100, 256, 300, 1000])
def test_blocked_response_is_the_powers_of_the_transition(k):
    # the doubling of _blocked_response against Phi^j x0 formed one product at a time, for
    # block lengths that are and are not powers of two and for more than one block
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6))
    A = A - A.T - 0.3 * np.eye(6)                  # stable, oscillating
    Phi = simulate.transition_matrix(A, 0.01)
    x0 = rng.normal(size=6)
    C = rng.normal(size=(2, 6))
    ref, x = [], x0
    for _ in range(k):
        ref.append(C @ x)
        x = Phi @ x
    got = simulate._blocked_response(Phi, x0, k, C)
    np.testing.assert_allclose(got, np.array(ref), rtol=1e-12, atol=1e-13 * np.abs(ref).max())
