"""The one closed loop: its state matrix and its three-state stability verdict."""

import numpy as np
import pytest

from mmlib import closedloop as cl
from mmlib.models import SARA_JOINTS
from mmlib.recipes import laura_sara_gains


def _chain():
    M = np.diag([1.0, 2.0, 0.5])
    K = np.array([[6.0, -2.0, 0.0], [-2.0, 5.0, -3.0], [0.0, -3.0, 3.0]])
    C = 0.01 * K
    return M, K, C


def test_state_matrix_is_the_first_order_form_of_eq_3_1():
    M, K, C = _chain()
    P, D = np.array([[2.0, 0.5], [0.5, 1.0]]), np.array([[0.3, 0.0], [0.0, 0.2]])
    idx = [1, 2]
    A = cl.state_matrix(M, K, C, P=P, D=D, idx=idx)
    Kc, Cc = K.copy(), C.copy()
    Kc[np.ix_(idx, idx)] += P
    Cc[np.ix_(idx, idx)] += D
    # x' = A x reproduces q'' = -M^-1 (Kc q + Cc q') for any state
    rng = np.random.default_rng(1)
    q, v = rng.normal(size=3), rng.normal(size=3)
    x_dot = A @ np.concatenate([q, v])
    np.testing.assert_allclose(x_dot[:3], v, rtol=0, atol=1e-15)
    np.testing.assert_allclose(M @ x_dot[3:], -(Kc @ q + Cc @ v), rtol=1e-13, atol=1e-13)
    # gains through input and output maps (the test bed's form): B P E = P on idx
    B = np.zeros((3, 2))
    B[idx, [0, 1]] = 1.0
    np.testing.assert_allclose(cl.state_matrix(M, K, C, P=P, D=D, B=B, E=B.T), A,
                               rtol=0, atol=1e-14)


def test_a_stack_gives_each_configurations_matrix():
    M, K, C = _chain()
    Ms = np.stack([M, 2 * M])
    Ks = np.stack([K, 3 * K])
    A = cl.state_matrix(Ms, Ks, P=np.eye(1), D=np.eye(1), idx=[0])
    assert A.shape == (2, 6, 6)
    for i in range(2):
        np.testing.assert_allclose(
            A[i], cl.state_matrix(Ms[i], Ks[i], P=np.eye(1), D=np.eye(1), idx=[0]),
            rtol=1e-15, atol=1e-15)


def test_gains_need_their_coordinates():
    M, K, _ = _chain()
    with pytest.raises(ValueError, match="idx"):
        cl.state_matrix(M, K, P=np.eye(1))
    with pytest.raises(ValueError, match="B and E"):
        cl.state_matrix(M, K, P=np.eye(1), B=np.ones((3, 1)))


def test_three_verdicts_under_one_tolerance():
    assert cl.verdict([-1 + 10j, -1 - 10j, -100.0]) == "stable"
    assert cl.verdict([-1 + 10j, -1 - 10j, 0.0, 0.0]) == "marginal"
    # a rounding-level split of a double zero pole: marginal on either side of zero
    assert cl.verdict([-1 + 1e3j, -1 - 1e3j, 3e-7, -3e-7]) == "marginal"
    assert cl.verdict([-1 + 1e3j, -1 - 1e3j, 1e-2]) == "unstable"
    stack = cl.verdict(np.array([[-1.0, -2.0], [0.0, -1.0], [1.0, -1.0]]))
    assert list(stack) == ["stable", "marginal", "unstable"]
    assert list(cl.not_unstable(np.array([[-1.0, -2.0], [0.0, -1.0], [1.0, -1.0]]))) == [
        True, True, False]
    # the discrete loop: relative to the unit circle
    assert cl.discrete_verdict(0.99) == "stable"
    assert cl.discrete_verdict(1.0 + 4e-13) == "marginal"
    assert cl.discrete_verdict(1.0 + 4e-6) == "unstable"
    assert list(cl.discrete_verdict([0.5, 1.0, 2.0])) == ["stable", "marginal", "unstable"]


def test_full_pped_on_laura_sara_is_marginal_and_diagonal_stable():
    # eq. 3.20: full P-PED on SARA's three joints has rank two, a joint direction without
    # stiffness or damping: a (split) double zero pole, marginal, never unstable
    for diagonal, want in ((False, "marginal"), (True, "stable")):
        g = laura_sara_gains("pped", 60.0, 45.0, 90.0, diagonal=diagonal)
        m = g.plant()
        A = cl.state_matrix(m.M, m.K, P=g.P, D=g.D, idx=m.index(list(SARA_JOINTS)))
        assert cl.verdict(np.linalg.eigvals(A)) == want, diagonal
    # and IM, eq. 3.32-3.39, damps every mode
    g = laura_sara_gains("im", 60.0, 45.0, 90.0)
    assert g.closed_loop().verdict == "stable"
    # the tolerance is also the resolution in kappa: at (-15, -90, 0) diagonal P-PED leaves
    # the first mode with kappa = 3.7e-5 1/s, below 2e-6 max|s| (8e-3 1/s): marginal
    g = laura_sara_gains("pped", -15.0, -90.0, 0.0)
    c = g.closed_loop()
    assert c.verdict == "marginal" and c.stable
    assert -2 * c.poles.real.max() < 2 * cl.STABILITY_RTOL * np.abs(c.poles).max()


def test_the_tolerance_separates_rounding_from_genuine_margins():
    # the module notes' evidence: rounding-level real parts below 1e-8 of the largest pole,
    # genuine discrete margins above 4e-6 (committed table full_matrix_stability)
    import pandas as pd

    from mmlib import paths

    d = pd.read_csv(paths.TABLES / "full_matrix_stability.csv")
    gap = (d.discrete_spectral_radius - 1.0).abs().dropna()
    assert gap[gap > 1e-9].min() > 4 * cl.STABILITY_RTOL
    assert gap[gap <= 1e-9].size > 0
    assert (d.design_max_real_per_s.dropna() < 1e-5).all()
