"""The damping measure kappa (thesis §4.4): time-history fit vs closed-loop poles."""

import numpy as np
import pytest

from mmlib import examples, gains, kappa, modal, recipes, simulate
from mmlib.testing import assert_rel_close

SEEDS = (0, 1, 2, 3, 4, 5)


def synthetic(seed, kap=0.5, f_hz=0.45, noise=0.0, T=20.0, dt=0.01):
    """eq. 4.18 with additive Gaussian noise of standard deviation noise * V_max."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, T, dt)
    phi = rng.uniform(0, np.pi)
    V = np.exp(-kap * t) * np.sin(2 * np.pi * f_hz * t + phi) ** 2
    return t, V + noise * rng.standard_normal(t.size)


@pytest.mark.parametrize("method", ["sine2", "envelope"])
def test_fit_exact_on_noiseless_decay(method):
    for seed in SEEDS[:3]:
        t, V = synthetic(seed)
        r = kappa.fit_decay(t, V, method=method)
        assert_rel_close(r.kappa, 0.5, 1e-4, f"kappa {method} seed {seed}")
        assert_rel_close(r.freq_hz, 0.45, 1e-3, f"frequency {method} seed {seed}")


@pytest.mark.parametrize("noise,rtol", [(0.01, 0.02), (0.05, 0.08)])
def test_fit_recovers_truth_on_noisy_decays(noise, rtol):
    for seed in SEEDS:
        t, V = synthetic(seed, noise=noise)
        r = kappa.fit_decay(t, V)
        assert_rel_close(r.kappa, 0.5, rtol, f"kappa seed {seed} noise {noise}")
        # the standard error is honest: the truth lies within 3.5 standard errors
        assert abs(r.kappa - 0.5) <= 3.5 * r.stderr, (seed, r.kappa, r.stderr)


@pytest.mark.parametrize("offset", [False, True])
def test_fit_standard_error_is_the_numerical_jacobians(offset):
    # fit_decay's least squares uses the exact derivatives of eq. 4.18's model; the standard
    # error they give equals the one from a central-difference Jacobian of the same model,
    # taken here at the fitted parameters (an independent derivative, in kappa and omega)
    t, V = synthetic(2, noise=0.02)
    r = kappa.fit_decay(t, V, offset=offset)
    p = r.params
    x0 = np.array([r.kappa, 2 * r.omega, p["a"], p["b"], p["c"]] + ([p["d"]] if offset else []))

    def model(x):
        e = np.exp(-x[0] * t)
        f = e * (x[2] + x[3] * np.cos(x[1] * t) + x[4] * np.sin(x[1] * t))
        return f + (x[5] if offset else 0.0)

    h = 1e-6 * np.maximum(np.abs(x0), 1e-3)
    J = np.column_stack([(model(x0 + h[i] * np.eye(x0.size)[i])
                          - model(x0 - h[i] * np.eye(x0.size)[i])) / (2 * h[i])
                         for i in range(x0.size)])
    res = model(x0) - V
    s2 = res @ res / (t.size - x0.size)
    se = np.sqrt(s2 * np.linalg.inv(J.T @ J)[0, 0])
    assert_rel_close(r.stderr, se, 1e-5, "kappa standard error")


def test_fit_with_offset_on_displacement_noise():
    # noise on the displacement, V = q^2: a positive noise floor; fit it as an offset
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        t = np.arange(0.0, 20.0, 0.01)
        q = np.exp(-0.25 * t) * np.sin(2 * np.pi * 0.45 * t + 1.0)
        V = (q + 0.05 * rng.standard_normal(t.size)) ** 2
        r = kappa.fit_decay(t, V, offset=True)
        assert_rel_close(r.kappa, 0.5, 0.04, f"kappa seed {seed} (offset)")


@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.3])
def test_sdof_fit_equals_poles(zeta):
    m, k = 1.5, 600.0
    c = 2 * zeta * np.sqrt(k * m)
    M, K = np.array([[m]]), np.array([[k]])
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    t = np.linspace(0.0, 6.0 / (zeta * np.sqrt(k / m)), 3000)
    V = simulate.strain_energy(simulate.free_response(A, [0.01, 0.0], t)[:, :1], K)
    pk = kappa.kappa_from_poles(A, M, K)
    assert_rel_close(pk.kappa, 2 * zeta * np.sqrt(k / m), 1e-12, "kappa = 2 zeta w_n")
    assert_rel_close(kappa.fit_decay(t, V).kappa, pk.kappa, 0.01, "fit vs poles")


def test_complex_mode_fit_equals_poles():
    # non-classical damping; start on one complex mode: V is single-mode but never zero
    M = np.diag([2.0, 1.0])
    K = np.array([[300.0, -100.0], [-100.0, 100.0]])
    C = np.array([[0.0, 0.0], [0.0, 3.0]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    s, W = np.linalg.eig(A)
    j = int(np.argmin(np.where(s.imag > 0, s.imag, np.inf)))
    x0 = np.real(W[:, j])
    t = np.linspace(0, 12 / -s[j].real, 3000)
    V = simulate.strain_energy(simulate.free_response(A, x0, t)[:, :2], K)
    assert V.min() > 1e-3 * V.max() * np.exp(-2 * -s[j].real * t[-1])  # no zero crossings
    pk = kappa.kappa_from_poles(A, M, K)
    assert_rel_close(pk.kappa, -2 * s[j].real, 1e-10, "first-mode pole")
    assert_rel_close(kappa.fit_decay(t, V).kappa, pk.kappa, 0.01, "fit vs poles")


def test_single_link_release_fit_equals_poles_after_transient():
    m = examples.single_link(30.0, L_r=1.0)
    p = modal.split(m, ["theta_r"])
    w, _ = modal.dominant_mode(p.M_ee, p.K_ee)
    P, D = gains.im_gains_full(p.M_rr, w, 0.5)
    t = np.arange(0.0, 6.0, 0.002)
    r = simulate.simulate_release(m, ["theta_r"], P, D, t, base=["y_b", "theta_b"],
                                  q_b0=[0.01, 0.0])
    pk = kappa.kappa_from_poles(r.A, m.M, m.K)
    fit = kappa.fit_decay(t, r.V, t_start=1.0)
    assert_rel_close(fit.kappa, pk.kappa, 0.01, "single link: fit after 1 s vs first-mode pole")


def test_dominant_rules_exclude_joint_mode():
    # a joint with no gain: zero poles excluded; with P only, an undamped joint pole
    # carrying little strain energy is 'least_damped' but not 'first_mode'
    m = examples.single_link(0.0, L_r=0.2)
    cl = gains.closed_loop(m.M, m.K, np.array([[1e-3]]), np.array([[0.0]]), [2],
                           C=np.diag([2.0, 0.0, 0.0]))
    fm = kappa.kappa_from_poles(cl, m.M, m.K)
    ld = kappa.kappa_from_poles(cl, m.M, m.K, dominant="least_damped")
    assert fm.kappa > 1e-6 * np.abs(cl.poles).max() and ld.kappa < 1e-6 * fm.kappa
    z = gains.closed_loop(m.M, m.K, np.zeros((1, 1)), np.zeros((1, 1)), [2],
                          C=np.diag([2.0, 0.0, 0.0]))
    assert kappa.kappa_from_poles(z, m.M, m.K).kappa > 1e-6 * np.abs(z.poles).max()


def test_fit_refuses_bad_records():
    t, V = synthetic(0)
    with pytest.raises(ValueError, match="same length"):
        kappa.fit_decay(t, V[:-1])
    bad = V.copy()
    bad[10] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        kappa.fit_decay(t, bad)
    with pytest.raises(ValueError, match="strictly increasing"):
        kappa.fit_decay(t[::-1], V)
    with pytest.raises(ValueError, match="too short"):
        kappa.fit_decay(t[:10], V[:10])
    with pytest.raises(ValueError, match="too short"):
        kappa.fit_decay(t, V, t_end=2.0)
    grow = np.exp(0.2 * t) * np.sin(2 * np.pi * 0.45 * t) ** 2
    with pytest.raises(ValueError, match="not decaying"):
        kappa.fit_decay(t, grow)
    steady = np.sin(2 * np.pi * 0.45 * t) ** 2 + 0.01 * np.random.default_rng(1).standard_normal(t.size)
    with pytest.raises(ValueError, match="not decaying"):
        kappa.fit_decay(t, steady)
    with pytest.raises(ValueError, match="method"):
        kappa.fit_decay(t, V, method="peaks")
    with pytest.raises(ValueError, match="dominant"):
        kappa.kappa_from_poles(np.eye(2), np.eye(1), np.eye(1), dominant="slowest")


def test_kappa_from_poles_survives_a_nearly_free_joint():
    # P-PED_A at theta_r = 90 deg gives a round-off gain; LAPACK's eigenvectors of the nearly
    # defective closed loop are wrong there, and the checked eigen-decomposition repairs them
    from mmlib.models import vs_manipulator

    m = vs_manipulator("VS1", 90.0)
    cl = gains.closed_loop(m.M, m.K, np.array([[1e-32]]), np.array([[1e-32]]), [2])
    pk = kappa.kappa_from_poles(cl, m.M, m.K)
    # an undamped free joint: kappa is zero up to rounding (measured -1.4e-14 on one
    # machine, +0 on another), so the test allows rounding of the largest pole
    scale = np.abs(cl.poles).max()
    assert pk.kappa >= -1e-12 * scale and pk.strain_share.max() > 0.4
    g = recipes.vs_gains("pped_a", "VS1", 90.0)
    assert g.P[0, 0] == 0.0 and g.D[0, 0] == 0.0


# -- the named readings (issue 21, item 1) -------------------------------------------------------
def two_dof(w=(2.0, 10.0), z=(0.2, 0.01), angle=0.6):
    """M = I, K = R diag(w^2) R^T, C = R diag(2 z w) R^T: classically damped, with known poles
    -z_i w_i +- i w_i sqrt(1 - z_i^2); the first mode (w_1) is the more damped one."""
    from mmlib.closedloop import state_matrix

    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    w, z = np.asarray(w), np.asarray(z)
    M, K, C = np.eye(2), R @ np.diag(w**2) @ R.T, R @ np.diag(2 * z * w) @ R.T
    return state_matrix(M, K, C), M, K, R


def test_two_dof_readings_are_the_known_poles():
    A, M, K, R = two_dof()
    fm = kappa.reading(A, M, K, "first_mode")
    assert_rel_close(fm.kappa, 2 * 0.2 * 2.0, 1e-12, "first-mode kappa = 2 zeta_1 w_1")
    assert_rel_close(fm.pole.imag, 2.0 * np.sqrt(1 - 0.2**2), 1e-12, "its damped frequency")
    sl = kappa.reading(A, M, K, "slowest_strain")
    assert_rel_close(sl.kappa, 2 * 0.01 * 10.0, 1e-12, "slowest strain kappa = 2 zeta_2 w_2")
    # a release on the first mode shape: the strain energy decays at the first-mode kappa
    x0 = np.concatenate([0.01 * R[:, 0], [0.0, 0.0]])
    th = kappa.reading(A, M, K, "time_history", x0=x0, t=np.linspace(0.0, 30.0, 3000))
    assert_rel_close(th.kappa, fm.kappa, 1e-3, "time-history kappa")


def test_every_reading_reaches_its_computation():
    from mmlib import performance, study

    A, M, K, R = two_dof()
    assert set(kappa.READINGS) == {"first_mode", "slowest_strain", "time_history"}
    x0 = np.concatenate([0.01 * R[:, 0] + 0.001 * R[:, 1], [0.0, 0.0]])
    t = np.linspace(0.0, 30.0, 3000)
    for name in kappa.READINGS:
        if name == "time_history":
            V = simulate.strain_energy(simulate.free_response(A, x0, t)[:, :2], K)
            ref = kappa.fit_decay(t, V, t_start=2.0, method="envelope")
            r = kappa.reading(A, M, K, name, x0=x0, t=t, t_start=2.0, method="envelope")
            assert (r.kappa, r.stderr, r.method) == (ref.kappa, ref.stderr, "envelope")
        else:
            ref = kappa.kappa_from_poles(A, M, K, dominant=name)
            r = kappa.reading(A, M, K, name)
            assert (r.kappa, r.pole, r.dominant) == (ref.kappa, ref.pole, name)
    # the studies' columns are the named readings, described by their texts
    assert set(performance.KAPPA_COLUMNS.values()) == set(kappa.READINGS)
    assert study.KAPPA_READINGS == {c: kappa.READINGS[n]
                                    for c, n in performance.KAPPA_COLUMNS.items()}
    assert list(study.KAPPA_READINGS) == ["kappa_per_s", "kappa_slowest_per_s", "kappa_fit_per_s"]


def test_reading_refuses_bad_requests():
    A, M, K, _ = two_dof()
    with pytest.raises(ValueError, match="name must be one of"):
        kappa.reading(A, M, K, "least_damped")
    with pytest.raises(ValueError, match="give x0 and t"):
        kappa.reading(A, M, K, "time_history")
    with pytest.raises(ValueError, match="of the poles"):
        kappa.reading(A, M, K, "first_mode", t=np.linspace(0, 1, 10))
