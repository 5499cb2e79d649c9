"""Exact linear response and strain energy (thesis §4.4, §5.1.2)."""

import numpy as np
import pytest

from mmlib import examples, simulate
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
