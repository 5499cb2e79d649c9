"""Modal analysis, Guyan reduction, translational decoupling, eq. 3.2 partition."""

import numpy as np
import pytest
import scipy.linalg as sla

from mmlib import examples, gains
from mmlib.modal import (check_symmetric_pd, decouple_translations, dominant_mode, eig_checked,
                         guyan, guyan_model, modes, normalise_shape, split)
from mmlib.models import SARA_BASE, laura_sara, vs_manipulator
from mmlib.testing import assert_rel_close


def _chain(n=5, seed=0):
    rng = np.random.default_rng(seed)
    k = rng.uniform(100, 1000, n)
    m = rng.uniform(0.5, 2.0, n)
    K = np.zeros((n, n))
    for i in range(n):
        K[i, i] += k[i]
        if i + 1 < n:
            K[i, i] += k[i + 1]
            K[i, i + 1] = K[i + 1, i] = -k[i + 1]
    return np.diag(m), K


def test_two_dof_frequencies_closed_form():
    # m = 1, k = 1 chain fixed at one end: omega^2 = (3 -+ sqrt 5) / 2
    M = np.eye(2)
    K = np.array([[2.0, -1.0], [-1.0, 1.0]])
    r = modes(M, K)
    assert_rel_close(r.omega2, [(3 - 5**0.5) / 2, (3 + 5**0.5) / 2], 1e-12, "omega^2")
    assert np.allclose(r.vectors.T @ M @ r.vectors, np.eye(2))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_guyan_is_exact_in_statics(seed):
    M, K = _chain(6, seed)
    b = [1, 4]
    Mb, Kb, T = guyan(M, K, b)
    f = np.zeros(6)
    f[b] = [3.0, -2.0]
    x = np.linalg.solve(K, f)
    assert np.allclose(np.linalg.solve(Kb, f[b]), x[b], rtol=1e-12)
    assert np.allclose(T @ x[b], x, rtol=1e-12)


@pytest.mark.parametrize("cfg", [(0, 0, 0), (0, 90, -45), (45, 180, 0), (-15, 30, 60)])
def test_guyan_frequencies_never_below_exact(cfg):
    m = laura_sara(*cfg, sara="locked")
    exact = modes(m).freq_hz
    red = modes(guyan_model(m, SARA_BASE)).freq_hz
    assert np.all(red >= exact[: len(red)] * (1 - 1e-12))


def test_guyan_of_laura_sara_is_exact_statically():
    m = laura_sara(-15, sara="base")
    g = guyan_model(m, SARA_BASE)
    f = np.zeros(m.n)
    idx = m.index(SARA_BASE)
    f[idx] = [1.0, 2.0, 0.5]
    x = np.linalg.solve(m.K, f)
    assert np.allclose(np.linalg.solve(g.K, f[idx]), x[idx], rtol=1e-10)


def test_guyan_singular_slave_stiffness_is_a_clear_error():
    M = np.eye(3)
    K = np.array([[1.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="K_aa"):
        guyan(M, K, [0])


def test_decoupling_diagonalises_and_orders():
    MTT = np.array([[3.0, 0.5], [0.5, 2.0]])
    KTT = np.array([[5000.0, 800.0], [800.0, 400.0]])
    d = decouple_translations(MTT, KTT, (0, 1))
    assert abs(d.K_hat[0, 1]) < 1e-9 * d.K_hat.max()
    assert abs(d.M_hat[0, 1]) < 1e-12 * d.M_hat.max()
    assert np.allclose(np.linalg.norm(d.Z, axis=0), 1.0)
    assert d.k_hat[0] >= d.k_hat[1]
    assert_rel_close(d.condition_number, d.k_hat[0] / d.k_hat[1], 1e-12, "condition")
    # principal-direction frequencies are the eigenfrequencies of the 2-DOF system
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(MTT, KTT)).real)
    assert_rel_close(np.sort(d.k_hat / d.m_hat), w2, 1e-10, "omega^2")
    dm = decouple_translations(MTT, KTT, normalisation="mass")
    assert np.allclose(dm.M_hat, np.eye(2))


def test_bad_matrices_named():
    with pytest.raises(ValueError, match="M is not positive definite"):
        modes(np.zeros((2, 2)), np.eye(2))
    with pytest.raises(ValueError, match="K contains non-finite"):
        modes(np.eye(2), np.array([[1.0, np.nan], [np.nan, 1.0]]))
    with pytest.raises(ValueError, match="not symmetric"):
        check_symmetric_pd("X", np.array([[1.0, 2.0], [0.0, 1.0]]))


def test_normalise_shape_sign_and_norm():
    v = normalise_shape(np.array([0.1, -2.0, 0.3]), sign_index=1)
    assert v[1] > 0 and abs(np.linalg.norm(v) - 1) < 1e-12


# -- partition of eq. 3.2, dominant mode, checked eigen-decomposition -------------------
def test_split_blocks_and_dominant_mode_of_the_single_link():
    m = examples.single_link(30.0)
    p = split(m, ["theta_r"])
    assert p.r_names == ["theta_r"] and p.e_names == ["y_b", "theta_b"]
    np.testing.assert_array_equal(p.M_er, m.M[:2, 2:])
    np.testing.assert_array_equal(p.K_ee, m.K[:2, :2])
    w, q = dominant_mode(p.M_ee, p.K_ee)
    # the lowest mode of the locked system (§3.4.1), unit norm, largest entry positive
    assert_rel_close(w, 2 * np.pi * modes(m.drop(["theta_r"])).freq_hz[0], 1e-12, "omega_e")
    assert_rel_close(np.linalg.norm(q), 1.0, 1e-12, "unit norm")
    assert q[np.argmax(np.abs(q))] > 0
    _, qm = dominant_mode(p.M_ee, p.K_ee, shape_norm="mass")
    assert_rel_close(qm @ p.M_ee @ qm, 1.0, 1e-12, "mass norm")
    with pytest.raises(ValueError, match="carry stiffness"):
        split(m, ["y_b"])
    with pytest.raises(ValueError, match="rigid: coordinate 'nope'"):
        split(m, ["nope"])
    with pytest.raises(ValueError, match="mode must be"):
        dominant_mode(p.M_ee, p.K_ee, mode=2)


def test_eig_checked_repairs_vectors_of_a_nearly_defective_matrix():
    # P-PED_A on VS1 at theta_r = 90 deg: a joint gain of round-off size, a nearly defective
    # closed loop whose LAPACK eigenvectors can be wrong (residuals ~1e2 with OpenBLAS here)
    m = vs_manipulator("VS1", 90.0)
    A = gains.closed_loop(m.M, m.K, np.array([[1e-32]]), np.array([[1e-32]]), [2]).A
    s, W = eig_checked(A)
    np.testing.assert_array_equal(s, sla.eig(A)[0])  # eigenvalues are LAPACK's
    res = np.abs(A @ W - W * s).max(axis=0)
    assert res.max() <= 1e-8 * np.abs(A).max()
    assert np.all(np.linalg.norm(W, axis=0) > 0.5)
