"""Impedance Matching, virtual manipulator, P-PED and closed-loop pieces of mmlib.gains."""

import numpy as np
import pytest

from mmlib import gains
from mmlib.modal import modes
from mmlib.models import SARA_JOINTS, LauraSaraParameters, laura_sara
from mmlib.structures import LinearModel
from mmlib.testing import assert_rel_close


def _sara_mrr(s1=30.0, s2=-60.0):
    m = laura_sara(-15, s1, s2, 0)
    i = m.index(SARA_JOINTS[:2])
    return m.M[np.ix_(i, i)]


def test_im_objective_peaks_near_mu_one():
    mu = np.linspace(0.2, 3.0, 2801)
    # section 3.4.1: "for any value of zeta, g is maximized with mu ~ 1" (reasonable zeta)
    for zeta in (0.05, 0.1, 0.3, 0.5):
        g = gains.im_objective(mu, zeta)
        assert abs(mu[np.argmax(g)] - 1.0) < 0.1
    for zeta in (0.1, 0.5, 2.0):  # at mu = 1, g = 1 / (4 zeta)
        assert_rel_close(gains.im_objective(1.0, zeta), 1 / (4 * zeta), 1e-12, "g(1, zeta)")


@pytest.mark.parametrize("root", ["rule_of_thumb", "printed", "other"])
def test_diagonal_im_places_both_frequencies(root):
    M = _sara_mrr()
    w1, w2 = 2 * np.pi * 0.7, 2 * np.pi * 3.6
    P, D = gains.im_gains_diagonal(M, w1, w2, 0.5, root=root)
    assert np.count_nonzero(P - np.diag(np.diag(P))) == 0
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, P)).real)   # eq. 3.36
    assert_rel_close(np.sqrt(lam), [w1, w2], 1e-10, "closed-loop frequencies")
    assert_rel_close(np.diag(D), 2 * 0.5 * np.sqrt(np.diag(M) * np.diag(P)), 1e-12, "eq. 3.39")


def test_rule_of_thumb_focuses_first_mode_in_larger_joint():
    M = _sara_mrr()
    P, _ = gains.im_gains_diagonal(M, 4.0, 20.0)
    big = int(np.argmax(np.diag(M)))
    w2 = np.diag(P) / np.diag(M)
    assert w2[big] < w2[1 - big]


def test_full_im_places_all_frequencies():
    m = laura_sara(60, 45, 90, 0)
    i = m.index(SARA_JOINTS)
    M = m.M[np.ix_(i, i)]
    P, D = gains.im_gains_full(M, 5.0, 0.5)
    assert_rel_close(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, P)).real), [5.0] * 3, 1e-10,
                     "full IM")
    cl = gains.closed_loop(M, np.zeros((3, 3)), P, D, [0, 1, 2])
    assert_rel_close(cl.zeta, [0.5] * 6, 1e-9, "damping ratio")


def test_diagonal_im_no_real_solution_is_clear():
    M = np.array([[1.0, 0.9], [0.9, 1.0]])
    with pytest.raises(ValueError, match="no real diagonal IM gains"):
        gains.im_gains_diagonal(M, 5.0, 5.1)


def test_virtual_jacobian_matches_centre_of_mass_kinematics():
    # J_cm of eq. 3.11 is the derivative of the real manipulator's centre of mass
    b = LauraSaraParameters().bodies
    keys = ["SARA1", "SARA2", "SARA3"]
    m = [b[k].mass for k in keys]
    r = [b[k].r_cg for k in keys]
    L = [b[k].L for k in keys]
    Lv = gains.virtual_link_lengths(m, r, L)

    def com(q):
        th = np.cumsum(q)
        p = np.zeros(2)
        out = np.zeros(2)
        for mi, ri, Li, t in zip(m, r, L, th):
            e = np.array([np.cos(t), np.sin(t)])
            out += mi * (p + ri * e)
            p = p + Li * e
        return out / sum(m)

    q0 = np.radians([30.0, -75.0, 40.0])
    h = 1e-6
    Jfd = np.column_stack([(com(q0 + h * np.eye(3)[j]) - com(q0 - h * np.eye(3)[j])) / (2 * h)
                           for j in range(3)])
    assert np.allclose(gains.virtual_jacobian(Lv, q0), Jfd, atol=1e-8)


def test_pped_joint_gains_single_link_eq_5_2():
    # one link of length L_r (uniform rod, r = L/2): L_v = L/2; p = k_ry L_v^2 cos^2
    L, k_ry, c_ry, th = 0.4, 300.0, 12.0, np.radians(35.0)
    Lv = gains.virtual_link_lengths([1.0], [L / 2], [L])
    J = gains.virtual_jacobian(Lv, [th])
    P, D = gains.pped_joint_gains(J, np.diag([0.0, k_ry]), np.diag([0.0, c_ry]))
    assert_rel_close(P[0, 0], 0.25 * k_ry * L**2 * np.cos(th) ** 2, 1e-12, "p_A")
    assert_rel_close(D[0, 0], 0.25 * c_ry * L**2 * np.cos(th) ** 2, 1e-12, "d_A")
    P, _ = gains.pped_joint_gains(J, np.diag([k_ry, k_ry]), np.diag([c_ry, c_ry]))
    assert_rel_close(P[0, 0], 0.25 * k_ry * L**2, 1e-12, "p_B")


def test_closed_loop_single_oscillator():
    cl = gains.closed_loop(np.array([[2.0]]), np.array([[0.0]]), np.array([[8.0]]),
                           np.array([[1.6]]), [0])
    # m = 2, p = 8 -> omega_n = 2 rad/s, zeta = d / (2 sqrt(m p)) = 0.2
    assert_rel_close(np.abs(cl.poles), [2.0, 2.0], 1e-12, "|s|")
    assert_rel_close(cl.zeta, [0.2, 0.2], 1e-12, "zeta")
    assert cl.stable
    unstable = gains.closed_loop(np.eye(1), np.zeros((1, 1)), np.eye(1), -np.eye(1), [0])
    assert not unstable.stable


# -- P-PED -----------------------------------------------------------------
def test_pped_variant_a_drops_and_b_equalises_the_stiff_direction():
    kr, cr = gains.pped_direction_gains([5.0, 5.0], [1e5, 500.0], 4.0, variant="A")
    assert max(abs(kr[0]), abs(cr[0])) <= 1e-12 * abs(kr[1]) and kr[1] > 1.0
    kb, cb = gains.pped_direction_gains([5.0, 5.0], [1e5, 500.0], 4.0, variant="B")
    assert_rel_close(kb[0], kb[1], 1e-12, "P-PED_B isotropic")
    with pytest.raises(ValueError, match="variant"):
        gains.pped_direction_gains([5.0, 5.0], [1e5, 500.0], 4.0, variant="C")
    with pytest.raises(ValueError, match="m_hat"):
        gains.pped_direction_gains([-5.0, 5.0], [1e5, 500.0], 4.0)


def test_im_tuning_reduction():
    locked = laura_sara(-15, 0, 0, sara="locked")
    w0 = gains.im_tuning_frequencies(locked, 2)
    assert_rel_close(w0, 2 * np.pi * modes(locked).freq_hz[:2], 1e-12, "locked frequencies")
    w2 = gains.im_tuning_frequencies(locked, 2, reduction=0.2)
    assert_rel_close(w2, 0.8 * w0, 1e-12, "20 % reduction")
    with pytest.raises(ValueError, match="reduction"):
        gains.im_tuning_frequencies(locked, 2, reduction=1.5)


def test_gain_set_without_model_needs_one():
    # single oscillator: m = 2, p = 8 on the only coordinate
    g = gains.GainSet("im", ["q"], np.array([[8.0]]), np.array([[1.6]]), [], {})
    with pytest.raises(ValueError, match="carries no model"):
        g.closed_loop()
    m = LinearModel(["q"], np.array([[2.0]]), np.array([[0.0]]), {}, {})
    assert_rel_close(np.abs(g.closed_loop(m).poles), [2.0, 2.0], 1e-12, "|s|")
    with_model = gains.GainSet("im", ["q"], g.P, g.D, [], {}, model=m)
    np.testing.assert_array_equal(with_model.closed_loop().A, g.closed_loop(m).A)


def test_pped_bad_base_stiffness_is_named():
    J = gains.virtual_jacobian([0.1, 0.05], [0.0, 0.0])
    with pytest.raises(ValueError, match="K_TT is not positive definite"):
        gains.pped_design(np.eye(3), np.diag([-1.0, 2.0, 3.0]), 4.0, J)
    with pytest.raises(ValueError, match="m_r"):
        gains.pped_design(np.eye(3), np.eye(3), 0.0, J)


def test_closed_loop_lowest_poles():
    # two uncoupled oscillators at 1 Hz and 3 Hz
    w = 2 * np.pi * np.array([1.0, 3.0])
    cl = gains.closed_loop(np.eye(2), np.diag(w**2), np.zeros((1, 1)), np.zeros((1, 1)), [0])
    assert_rel_close(cl.lowest(2).imag / (2 * np.pi), [1.0, 3.0], 1e-12, "lowest")


def test_unstable_gains_are_a_clear_error():
    with pytest.raises(ValueError, match="unstable gains"):
        gains.closed_loop(np.eye(1), np.zeros((1, 1)), np.eye(1), -np.eye(1), [0],
                          require_stable=True)


def test_split_zero_poles_are_marginal_not_unstable():
    # one free coordinate of a 2-DOF chain: a double zero pole, split by rounding
    M = np.diag([1.0, 2.0])
    K = np.array([[4.0, -4.0], [-4.0, 4.0]])
    cl = gains.closed_loop(M, K, np.zeros((1, 1)), np.array([[0.5]]), [1])
    assert np.abs(cl.poles).min() < 1e-6
    assert cl.verdict == "marginal" and cl.stable
    # with a stiffness gain as well every pole is damped
    ok = gains.closed_loop(M, K, np.array([[1.0]]), np.array([[0.5]]), [1])
    assert ok.verdict == "stable"
    # a negative damping gain is an instability at any tolerance
    bad = gains.closed_loop(M, K, np.zeros((1, 1)), np.array([[-0.5]]), [1])
    assert bad.verdict == "unstable" and not bad.stable