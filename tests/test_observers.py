"""The rig's measurements and the Kalman filter of mmlib.observers (issue 22 item 1)."""

import numpy as np
import pytest

from mmlib import methods, models, observers, recipes, simulate
from mmlib.closedloop import state_matrix
from mmlib.testing import assert_rel_close


def test_kalman_gain_of_a_double_integrator_is_the_closed_form():
    """x'' = w, y = x + v (intensities W, V): L = [sqrt(2) r, r^2], r = (W/V)^(1/4), and the
    error poles r (-1 +- i)/sqrt(2) in the left half plane."""
    W, V = 4.0, 1e-4
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    C = np.array([[1.0, 0.0]])
    L = observers.kalman_gain(A, C, np.array([[0.0], [1.0]]), np.array([[W]]), np.array([[V]]))
    r = (W / V) ** 0.25
    np.testing.assert_allclose(L.ravel(), [np.sqrt(2) * r, r * r], rtol=1e-9)
    s = np.linalg.eigvals(A - L @ C)
    np.testing.assert_allclose(np.sort(s.imag), [-r / np.sqrt(2), r / np.sqrt(2)], rtol=1e-9)
    assert np.all(s.real < 0)


def test_kalman_gain_refuses_an_undetectable_system():
    # an undamped oscillator of which nothing is measured
    A = np.array([[0.0, 1.0], [-1.0, 0.0]])
    with pytest.raises(ValueError):
        observers.kalman_gain(A, np.zeros((1, 2)), np.array([[0.0], [1.0]]), np.eye(1),
                              np.eye(1))


def test_ols_observer_converges(ols_im_release):
    """The filter from the OLS encoders and gauges: error poles in the left half plane, and the
    estimation error of a release from x_hat = 0 decays (below 1e-6 of its start in 1 s)."""
    g, m, x0 = ols_im_release(30.0, 60.0)
    ob = observers.kalman_observer(m, g.joints)
    A = state_matrix(m.M, m.K)
    assert np.all(np.linalg.eigvals(A - ob.L @ ob.C).real < 0)
    G = methods.inertial_damping_feedback(m, g.joints, 0.5)
    Aa = ob.closed_loop(G)
    X = simulate.free_response(Aa, ob.initial(x0), np.array([0.0, 1.0]))
    n2 = 2 * m.n
    err = X[:, :n2] - X[:, n2:]
    assert np.linalg.norm(err[0]) > 0
    assert np.linalg.norm(err[1]) < 1e-6 * np.linalg.norm(err[0])


def test_augmented_poles_are_controller_and_observer_poles(ols_im_release):
    """Separation: the plant-plus-observer poles are those of A - B G and of A - L C."""
    g, m, _ = ols_im_release(30.0, 60.0)
    ob = observers.kalman_observer(m, g.joints)
    G = methods.sharf_feedback(m, g.joints, ["y_b", "theta_b"], 1.0)
    s = np.sort_complex(np.linalg.eigvals(ob.closed_loop(G)))
    ref = np.sort_complex(np.concatenate([
        np.linalg.eigvals(methods.closed_loop_matrix(m, g.joints, G)),
        np.linalg.eigvals(state_matrix(m.M, m.K) - ob.L @ ob.C)]))
    np.testing.assert_allclose(s, ref, rtol=1e-7, atol=1e-7 * np.abs(ref).max())


def test_exact_initial_estimate_reproduces_the_ideal_release(ols_im_release):
    """Started at the true state the estimate stays exact: the plant's response, its peak joint
    torque and the matched scale equal the ideal ones (1e-7 relative: two matrix exponentials
    of different size)."""
    g, m, x0 = ols_im_release(30.0, 60.0)
    ob = observers.kalman_observer(m, g.joints, start="exact")
    G = methods.inertial_damping_feedback(m, g.joints, 0.5)
    t = np.linspace(0.0, 10.0, 2000)
    X = simulate.free_response(methods.closed_loop_matrix(m, g.joints, G), x0, t)
    Xa = simulate.free_response(ob.closed_loop(G), ob.initial(x0), t)
    np.testing.assert_allclose(Xa[:, :2 * m.n], X, rtol=0, atol=1e-7 * np.abs(X).max())
    np.testing.assert_allclose(Xa[:, 2 * m.n:], X, rtol=0, atol=1e-7 * np.abs(X).max())
    budget = 0.5 * methods.peak_torque(methods.closed_loop_matrix(m, g.joints, G), G, x0, t)
    di = methods.match_total_torque(m, g.joints, G, x0, budget, t_end=10.0, samples=2000)
    dm = methods.match_total_torque(m, g.joints, G, x0, budget, t_end=10.0, samples=2000,
                                    observer=ob)
    assert di.matched and dm.matched
    assert_rel_close(dm.gain, di.gain, 1e-6, "scale")
    assert_rel_close(dm.peak_torque, di.peak_torque, 1e-6, "peak torque")
    assert_rel_close(dm.peak_excursion, di.peak_excursion, 1e-6, "excursion")


def test_observer_from_zero_holds_the_torque_budget(ols_im_release):
    """The measured variant matched to a budget: the total peak joint torque -G x_hat of the
    plant-plus-observer release is the budget within the 1 % of the match."""
    g, m, x0 = ols_im_release(30.0, 60.0)
    ob = observers.kalman_observer(m, g.joints)
    G = methods.sharf_feedback(m, g.joints, ["y_b", "theta_b"], 1.0)
    t = np.linspace(0.0, 10.0, 2000)
    budget = 0.5 * methods.peak_torque(methods.closed_loop_matrix(m, g.joints, G), G, x0, t)
    d = methods.match_total_torque(m, g.joints, G, x0, budget, t_end=10.0, samples=2000,
                                   observer=ob)
    assert d.matched and d.stable
    A = ob.closed_loop(d.gain * G)
    tau = simulate.free_response(A, ob.initial(x0), t)[:, 2 * m.n:] @ (d.gain * G).T
    assert_rel_close(np.abs(tau).max(), budget, 0.011, "peak torque of -G x_hat")
    assert abs(tau[0]).max() == pytest.approx(0.0, abs=1e-300)  # x_hat(0) = 0: no torque yet


def test_gauges_read_the_static_bending_of_a_tip_load():
    """OLS link cantilevered at the ground, a static force F on y_b at the SARA base: the one
    cubic element is exact for an end load, so a gauge at s from the root reads
    eps = -c F (l_S0 - s) / EI (beam theory, l_S0 the SARA base's distance from the root)."""
    m = models.ols(0.0, 0.0)
    p = models.ols_parameters().link
    out = observers.rig_outputs(m)
    F = 5.0
    f = np.zeros(m.n)
    f[m.index("y_b")[0]] = F
    e = m.index(["y_b", "theta_b"])
    q = np.zeros(m.n)
    q[e] = np.linalg.solve(m.K[np.ix_(e, e)], f[e])
    eps = out.C[:, :m.n] @ q
    lab = {k: i for i, k in enumerate(out.labels)}
    c = observers.LINK_HALF_THICKNESS_M
    assert_rel_close(c, p.thickness / 2, 1e-12, "half thickness of the OLS link (ols.toml)")
    for k, fr in enumerate(observers.GAUGE_FRACTIONS):
        s = p.proximal_ext + fr * p.length
        ref = -c * F * (p.total_length - s) / (p.E * p.I)
        assert_rel_close(eps[lab[f"gauge link at {fr:g} L"]], ref, 1e-9, f"gauge at {fr} L")


def test_encoder_channels_and_their_quantisation():
    """Encoders on every joint the rig has (SARA; LAURA at the motor, the elbow's relative to
    its input), noise delta/sqrt(12) of the resolutions of §2.5.1."""
    m = recipes.laura_sara_gains("im", -15.0, 0.0, 0.0, 0.0, diagonal=True,
                                 reduction=recipes.IM_REDUCTION).plant()
    out = observers.rig_outputs(m)
    lab = {k: i for i, k in enumerate(out.labels)}
    row = out.C[lab["encoder theta_L2r"], :m.n]
    assert row[m.index("theta_L2r")[0]] == 1.0 and row[m.index("theta_L2i")[0]] == -1.0
    assert_rel_close(out.sigma[lab["encoder theta_S1"]], 2 * np.pi / 8000 / np.sqrt(12), 1e-12,
                     "SARA shoulder")
    assert sum(k.startswith("gauge link") for k in lab) == 4   # two bridges on each link
    assert not np.any(out.C[:, m.n:])                            # no rate sensor
    with pytest.raises(ValueError, match="distinct"):
        observers.rig_outputs(m, fractions=(0.5, 0.5))


def test_augmented_kappa_reads_the_plant_part_of_each_pole(ols_im_release):
    """The controller's poles reappear in the plant-plus-observer loop with the estimate equal
    to the state, so their strain share and first-mode overlap read from the plant part equal
    those of the ideal loop (1e-6), and the augmented kappa is 2 sigma of one of its poles."""
    from mmlib import kappa

    g, m, _ = ols_im_release(30.0, 60.0)
    ob = observers.kalman_observer(m, g.joints)
    G = methods.sharf_feedback(m, g.joints, ["y_b", "theta_b"], 1.0)
    ideal = kappa.kappa_from_poles(methods.closed_loop_matrix(m, g.joints, G), m.M, m.K)
    aug = ob.pole_kappa(ob.closed_loop(G))
    for s, share, ov in zip(ideal.poles, ideal.strain_share, ideal.first_mode_overlap):
        k = int(np.argmin(np.abs(aug.poles - s)))
        assert abs(aug.poles[k] - s) <= 1e-7 * abs(s)
        assert abs(aug.strain_share[k] - share) <= 1e-6
        assert abs(aug.first_mode_overlap[k] - ov) <= 1e-6
    assert np.min(np.abs(2 * -aug.poles.real - aug.kappa)) <= 1e-12 * aug.kappa
