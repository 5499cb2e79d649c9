"""Prediction maps (thesis §4.1-4.3): invariants, hand-derived values, bad input."""

import numpy as np
import pytest

from mmlib import examples, maps
from mmlib.models import SARA_BASE, SARA_JOINTS, laura_sara
from mmlib.testing import assert_abs_close, assert_rel_close

R = SARA_JOINTS[:2]


def _ls(s1=30.0, s2=-60.0, tL2=-15.0):
    return laura_sara(tL2, s1, s2, 0.0).drop(["theta_S3"])


@pytest.mark.parametrize("theta", [0.0, 30.0, 90.0, 150.0])
def test_mim_is_peak_locking_torque_single_link(theta):
    # §4.3.1: base vibrating in its dominant mode with unit amplitude, joint locked;
    # Newton-Euler about the joint: tau = m_r (L_r/2) cos(theta) a_y + (m_r L_r^2/3) alpha
    m_b, R_b, m_r, L_r = 3.0, 0.1, 1.0, 0.6
    m = examples.single_link(theta, m_b=m_b, R_b=R_b, m_r=m_r, L_r=L_r)
    c = np.cos(np.radians(theta))
    M_ee = np.array([[m_b + m_r, m_r * L_r / 2 * c],
                     [m_r * L_r / 2 * c, 0.5 * m_b * R_b**2 + m_r * L_r**2 / 3]])
    K_ee = m.K[:2, :2]
    w2, V = np.linalg.eig(np.linalg.solve(M_ee, K_ee))
    k = int(np.argmin(w2.real))
    q = V[:, k].real / np.linalg.norm(V[:, k].real)
    a_y, alpha = w2[k].real * q
    tau = m_r * L_r / 2 * c * a_y + m_r * L_r**2 / 3 * alpha
    assert_rel_close(maps.modal_inertia_map(m, ["theta_r"]), abs(tau), 1e-9, "MIM vs peak torque")


def test_adm_single_link_closed_form():
    # R = M_er^T K_ee^-1 M_er with M_er = [m L/2 cos, m L^2/3]^T (eq. 4.13)
    m = examples.single_link(40.0, L_r=0.5)
    Mer = np.array([0.5 * 0.5 * np.cos(np.radians(40.0)), 0.5**2 / 3])
    expected = Mer @ np.linalg.solve(m.K[:2, :2], Mer)
    assert_rel_close(maps.accelerative_damping_map(m, ["theta_r"]), expected, 1e-10, "ADM")


def test_coupling_matrix_massless_structure_closed_form():
    rng = np.random.default_rng(3)
    A = rng.standard_normal((3, 3))
    M_b = A @ A.T + 3 * np.eye(3)
    B = rng.standard_normal((3, 3))
    K_b = B @ B.T + 2 * np.eye(3)
    M_br = rng.standard_normal((3, 2))
    G = -np.linalg.inv(M_b) @ M_br
    Q = maps.coupling_matrix(M_b, M_br, K_b)
    assert_abs_close(Q, G.T @ np.linalg.inv(K_b) @ G, 1e-12, "Q (eq. 4.10)")
    assert np.all(np.linalg.eigvalsh(Q) >= -1e-14)


@pytest.mark.parametrize("dx,dy", [(0.1, 0.0), (0.0, 0.1), (0.3, -0.2)])
def test_frame_dependence_adm_invariant_cm_not(dx, dy):
    # §4.1.2: moving the base reference point changes Q, not R
    m = _ls()
    ms = maps.shift_base_frame(m, SARA_BASE, dx, dy)
    assert_rel_close(maps.accelerative_damping_map(ms, R), maps.accelerative_damping_map(m, R),
                     1e-9, "ADM after frame shift")
    cm0, cm1 = maps.coupling_map(m, R, SARA_BASE), maps.coupling_map(ms, R, SARA_BASE)
    assert abs(cm1 / cm0 - 1) > 0.01, f"CM unchanged by frame shift ({cm0} vs {cm1})"
    # the physical system is unchanged: frequencies and mass-normalised MIM agree
    from mmlib.modal import modes
    assert_rel_close(modes(ms).freq_hz[3:], modes(m).freq_hz[3:], 1e-8, "frequencies")
    assert_rel_close(maps.modal_inertia_map(ms, R, shape_norm="mass"),
                     maps.modal_inertia_map(m, R, shape_norm="mass"), 1e-8, "MIM (mass norm)")


def test_dominant_mode_change_zero_for_stiff_gain():
    # a very stiff joint spring is the locked joint: no change (Figures 5.3, 5.6)
    m = examples.single_link(30.0)
    ch = maps.dominant_mode_change(m, ["theta_r"], np.array([[1e10]]))
    assert abs(ch.frac_change) < 1e-6 and ch.shape_error < 1e-5
    soft = maps.dominant_mode_change(m, ["theta_r"], np.array([[5.0]]))
    assert soft.frac_change < -1e-3  # added compliance lowers the frequency


def test_mode_shape_error_is_sine():
    assert_abs_close(maps.mode_shape_error([1, 0], [1, 1]), np.sqrt(0.5), 1e-15, "45 deg")
    assert_abs_close(maps.mode_shape_error([1, 2], [-2, -4]), 0.0, 1e-7, "parallel")


def test_bad_input():
    m = _ls()
    with pytest.raises(ValueError, match="rigid: coordinate 'nope'"):
        maps.accelerative_damping_map(m, ["nope"])
    with pytest.raises(ValueError, match="carry stiffness"):
        maps.accelerative_damping_map(m, ["y_S0"])
    with pytest.raises(ValueError, match="base"):
        maps.coupling_map(m, R, ["theta_S1"])
    with pytest.raises(ValueError, match="K_ee"):
        maps.accelerative_damping_matrix(np.ones((2, 1)), np.array([[1.0, 0], [0, -1.0]]))
    with pytest.raises(ValueError, match="M_er must have 2 rows"):
        maps.accelerative_damping_matrix(np.ones((3, 1)), np.eye(2))
    with pytest.raises(ValueError, match="shape_norm"):
        maps.modal_inertia_map(m, R, shape_norm="max")
    with pytest.raises(ValueError, match="non-negative"):
        maps.normalise([1.0, -1.0])
    with pytest.raises(ValueError, match="all zero"):
        maps.normalise([0.0, 0.0])
    with pytest.raises(ValueError, match="dx"):
        maps.shift_base_frame(m, SARA_BASE, np.nan, 0.0)
