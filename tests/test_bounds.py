"""The best decentralised PD found (mmlib.bounds): Appendix B's optimum, the torque limit, search."""

import numpy as np
import pytest

from mmlib import bounds, msd, simulate
from mmlib.gains import closed_loop_matrices
from mmlib.structures import LinearModel


def _absorber(m_b, m_r, k_b):
    """Appendix B's 2-DOF absorber: base x_b on k_b, micro mass on the joint q_r = x_r - x_b."""
    M = np.array([[m_b + m_r, m_r], [m_r, m_r]])
    return LinearModel(["x_b", "q_r"], M, np.diag([k_b, 0.0]))


@pytest.mark.parametrize("mu", [0.05, 0.2, 1.0])
def test_search_finds_the_appendix_b_optimum(mu):
    # below m_r = 4 m_b, B.5-B.8 (all four poles at one conjugate pair) is the max-min
    # optimum; its slowest decay is kappa = 2 zeta |sigma| (mmlib.msd); the table's search
    # options must reach it within 0.1 % (gains within 1 %) and never pass it
    from mmlib.studies.beyond import BOUND_OPTIONS

    m_b, k_b = 2.0, 50.0
    g = msd.optimal_gains_analytic(m_b, mu * m_b, k_b)
    k_opt = 2 * g.slowest_decay_rate
    b = bounds.damping_bound(_absorber(m_b, mu * m_b, k_b), ["q_r"], **BOUND_OPTIONS)
    assert b.kappa == pytest.approx(k_opt, rel=1e-3)
    assert b.kappa <= k_opt * (1 + 1e-6)
    assert b.P[0, 0] == pytest.approx(g.k_r, rel=1e-2)
    assert b.D[0, 0] == pytest.approx(g.c_r, rel=1e-2)


def test_peak_torques_are_the_exact_response(ols_im_release):
    g, m, x0 = ols_im_release(-165.0, 120.0)
    idx = m.index(g.joints)
    rng = np.random.default_rng(3)
    sc = np.exp(rng.uniform(-2.0, 2.0, (12, 2, 2)))
    P = np.stack([np.diag(np.diag(g.P) * s[0]) for s in sc])
    D = np.stack([np.diag(np.diag(g.D) * s[1]) for s in sc])
    P[0, 0, 1] = 0.3 * P[0, 0, 0]  # a coupled one
    A = closed_loop_matrices(m.M, m.K, P, D, idx)
    G = np.zeros((12, 2, 2 * m.n))
    G[:, :, idx] = P
    G[:, :, [m.n + i for i in idx]] = D
    t_end, T = 25.0, 3000
    got = bounds.peak_torques(A, G, x0, t_end, T)
    ref = np.array([simulate.peak_torque(A[i], G[i], x0, np.linspace(0.0, t_end, T))
                    for i in range(12)])
    assert np.all(np.abs(got / ref - 1) <= 1e-9)
    # with a budget only the test peak <= budget is computed, and it is the exact one
    budget = np.median(ref)
    test = bounds.peak_torques(A, G, x0, t_end, T, budget=budget)
    assert np.array_equal(test <= budget, ref <= budget)


def test_peak_torque_at_coalescing_poles():
    # Appendix B's optimum has a double pole pair (a defective A): the modal sum cancels,
    # and the exact response must still come out
    m_b, m_r, k_b = 2.0, 0.4, 50.0
    g = msd.optimal_gains_analytic(m_b, m_r, k_b)
    mdl = _absorber(m_b, m_r, k_b)
    A = closed_loop_matrices(mdl.M, mdl.K, np.array([[g.k_r]]), np.array([[g.c_r]]), [1])
    G = np.array([[[0.0, g.k_r, 0.0, g.c_r]]])
    x0 = np.array([0.01, -0.01, 0.0, 0.0])
    got = bounds.peak_torques(A, G, x0, 10.0, 2000)[0]
    ref = simulate.peak_torque(A[0], G[0], x0, np.linspace(0.0, 10.0, 2000))
    assert got == pytest.approx(ref, rel=1e-9)


def test_torque_limited_search_keeps_the_limit_and_beats_im(ols_im_release):
    g, m, x0 = ols_im_release(-165.0, 120.0)
    budget = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=20.0, samples=2000)
    lim = bounds.TorqueLimit(x0, 20.0, 2000, budget)
    b = bounds.damping_bound(m, g.joints, starts=[(g.P, g.D)], torque=lim,
                             max_iter=10, min_step=0.5, polish=15)
    pk = bounds.pd_peak_torque(m, g.joints, b.P, b.D, x0, t_end=20.0, samples=2000)
    assert pk <= budget * (1 + 1e-8)
    assert b.peak_torque == pytest.approx(pk, rel=1e-9)
    k_im = b.kappa_starts[0]  # IM's own gains: at the limit, a feasible start
    assert np.isfinite(k_im)
    assert b.kappa >= k_im
    # without the limit the first-mode objective buys far more first-mode kappa
    free = bounds.damping_bound(m, g.joints, starts=[(g.P, g.D)], objective="first_mode",
                                max_iter=10, min_step=0.5, polish=0)
    assert free.kappa > b.kappa_first_mode


def test_starts_over_the_budget_are_scaled_or_dropped(ols_im_release):
    g, m, x0 = ols_im_release(-165.0, 120.0)
    budget = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=20.0, samples=1000)
    lim = bounds.TorqueLimit(x0, 20.0, 1000, 1e-3 * budget)  # IM's gains are over it
    b = bounds.damping_bound(m, g.joints, starts=[(g.P, g.D)], torque=lim, max_iter=3,
                             polish=0, default_starts=((1.0, 1.0),))
    assert np.isnan(b.kappa_starts[0])  # IM as given: infeasible, not counted
    assert not b.from_start
    if np.isfinite(b.kappa):
        pk = bounds.pd_peak_torque(m, g.joints, b.P, b.D, x0, t_end=20.0, samples=1000)
        assert pk <= 1e-3 * budget * (1 + 1e-8)


def test_coupled_output_feedback_is_at_least_the_decentralised_start(ols_im_release):
    g, m, x0 = ols_im_release(0.0, -90.0)
    budget = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=20.0, samples=1000)
    lim = bounds.TorqueLimit(x0, 20.0, 1000, budget)
    dec = bounds.damping_bound(m, g.joints, starts=[(g.P, g.D)], torque=lim, max_iter=6,
                               min_step=0.5, polish=10)
    cpl = bounds.damping_bound(m, g.joints, starts=[(dec.P, dec.D)], torque=lim,
                               structure="coupled", default_starts=(), max_iter=6,
                               min_step=0.5, polish=10)
    assert cpl.kappa >= dec.kappa * (1 - 1e-12)
    assert cpl.P.shape == (2, 2)
    pk = bounds.pd_peak_torque(m, g.joints, cpl.P, cpl.D, x0, t_end=20.0, samples=1000)
    assert pk <= budget * (1 + 1e-8)


def test_bad_options_are_refused(ols_im_release):
    g, m, _ = ols_im_release(-165.0, 120.0)
    with pytest.raises(ValueError, match="structure"):
        bounds.damping_bound(m, g.joints, structure="full")
    with pytest.raises(ValueError, match="objective"):
        bounds.damping_bound(m, g.joints, objective="fastest")
