"""Structural damping as an option of the design model (mmlib.damping) and its κ paths."""

import numpy as np
import pytest

from mmlib import damping, kappa, performance, recipes, sweeps, thesis
from mmlib.closedloop import state_matrix
from mmlib.gains import closed_loop_matrices
from mmlib.models import laura_sara
from mmlib.structures import LinearModel


def _locked(tL2=60.0, s1=45.0, s2=-90.0):
    return laura_sara(tL2, s1, s2, 0.0, sara="locked")


def _poles_by_frequency(M, K, C):
    s = np.linalg.eigvals(state_matrix(M, K, C))
    s = s[s.imag > 0]
    return s[np.argsort(np.abs(s))]


def _undamped_w(M, K):
    return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real))


@pytest.mark.parametrize("beyond", damping.BEYOND)
def test_modal_damping_gives_each_mode_exactly_its_zeta(beyond):
    m = _locked()
    z = (0.012, 0.004)
    C = damping.structural_damping(m, z, kind="modal", beyond=beyond)
    want = np.full(m.n, z[-1] if beyond == "last" else 0.0)
    want[:2] = z
    # the modal projection ...
    f, got = damping.passive_damping_ratios(m, C)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    # ... and the passive poles: classical damping keeps |s| = omega_i and gives -Re s/|s| = zeta_i
    s = _poles_by_frequency(m.M, m.K, C)
    np.testing.assert_allclose(np.abs(s), _undamped_w(m.M, m.K), rtol=1e-9)
    np.testing.assert_allclose(-s.real / np.abs(s), want, rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose(f, _undamped_w(m.M, m.K) / (2 * np.pi), rtol=1e-9)


def test_rayleigh_matches_zeta_at_its_two_anchors_and_follows_its_curve():
    m = _locked(-15.0, 0.0, 0.0)
    z = (0.0067, 0.0031)
    C = damping.structural_damping(m, z, kind="rayleigh")
    w = _undamped_w(m.M, m.K)
    s = _poles_by_frequency(m.M, m.K, C)
    zeta = -s.real / np.abs(s)
    np.testing.assert_allclose(zeta[:2], z, rtol=1e-7)
    # zeta(omega) = alpha/(2 omega) + beta omega/2 through the two anchors (analytic)
    A = np.array([[1 / (2 * w[0]), w[0] / 2], [1 / (2 * w[1]), w[1] / 2]])
    alpha, beta = np.linalg.solve(A, z)
    assert alpha > 0 and beta > 0
    np.testing.assert_allclose(zeta[2:5], alpha / (2 * w[2:5]) + beta * w[2:5] / 2, rtol=1e-6)
    # Rayleigh is alpha M + beta K on the reference coordinates
    np.testing.assert_allclose(C, alpha * m.M + beta * m.K, rtol=1e-9, atol=1e-12 * np.abs(C).max())


def test_rayleigh_through_the_printed_bounds_has_no_dissipative_curve():
    # §2.4.2: zeta_1 < 0.06, zeta_2 < 0.01; with omega_2 / omega_1 < 6 (the model's 4.7),
    # 0.06 omega_1 > 0.01 omega_2 and beta = 2 (zeta_2 w_2 - zeta_1 w_1)/(w_2^2 - w_1^2) < 0
    m = _locked()
    w = _undamped_w(m.M, m.K)
    assert w[1] / w[0] < 6
    with pytest.raises(ValueError, match="negative coefficient"):
        damping.structural_damping(m, thesis.IMPACT_ZETA_BOUNDS, kind="rayleigh")


def test_damping_lives_on_the_reference_structure_only():
    full = laura_sara(60.0, 45.0, -90.0, 0.0)
    C = damping.structural_damping(full, (0.01, 0.003))
    j = full.index(["theta_S1", "theta_S2", "theta_S3"])
    assert np.count_nonzero(C[j]) == 0 and np.count_nonzero(C[:, j]) == 0  # never set
    np.testing.assert_allclose(C, C.T, rtol=0, atol=1e-14 * np.abs(C).max())
    assert np.linalg.eigvalsh(C).min() > -1e-12 * np.abs(C).max()
    # the reference is the SARA-locked model of §2.4.3: the same C on its coordinates
    keep = [i for i in range(full.n) if i not in j]
    C_locked = damping.structural_damping(_locked(), (0.01, 0.003))
    np.testing.assert_allclose(C[np.ix_(keep, keep)], C_locked, rtol=1e-9,
                               atol=1e-12 * np.abs(C).max())


@pytest.mark.parametrize("bad", [dict(zeta=(-0.01, 0.0)), dict(zeta=(np.nan,)),
                                 dict(zeta=(0.01,), kind="rayleigh"), dict(kind="viscous"),
                                 dict(beyond="hold")])
def test_bad_options_raise(bad):
    opts = dict(zeta=(0.01, 0.003))
    opts.update(bad)
    with pytest.raises(ValueError):
        damping.structural_damping(_locked(), **opts)


def test_one_dof_oscillator_kappa_is_two_zeta_omega():
    m_, k_, zeta = 2.0, 50.0, 0.03
    model = LinearModel(["x"], np.array([[m_]]), np.array([[k_]]))
    C = damping.structural_damping(model, [zeta])
    np.testing.assert_allclose(C, [[2 * zeta * np.sqrt(k_ * m_)]], rtol=1e-12)
    w = np.sqrt(k_ / m_)
    A = closed_loop_matrices(model.M, model.K, np.zeros((1, 1)), np.zeros((1, 1)), [0], C)[0]
    for rule in ("first_mode", "slowest_strain"):
        pk = kappa.kappa_from_poles(A, model.M, model.K, dominant=rule)
        assert pk.kappa == pytest.approx(2 * zeta * w, rel=1e-10)
        assert pk.zeta == pytest.approx(zeta, rel=1e-10)


def _im_sets():
    return [recipes.laura_sara_gains("im", tL2, s1, s2, 0.0, diagonal=True,
                                     reduction=recipes.IM_REDUCTION)
            for tL2, s1, s2 in ((60.0, 45.0, -90.0), (-15.0, 0.0, 0.0), (-15.0, 90.0, 45.0))]


def test_default_paths_unchanged():
    gs = _im_sets()
    for rule in ("first_mode", "slowest_strain"):
        old = sweeps.gain_sets_kappa(gs, dominant=rule)
        none = sweeps.gain_sets_kappa(gs, dominant=rule, C=None)
        each_none = sweeps.gain_sets_kappa(gs, dominant=rule, C=[None] * len(gs))
        zero = sweeps.gain_sets_kappa(gs, dominant=rule,
                                      C=[np.zeros((g.plant().n,) * 2) for g in gs])
        for col in ("kappa_per_s", "freq_hz", "zeta"):
            np.testing.assert_allclose(none[col], old[col], rtol=1e-12, atol=0)
            np.testing.assert_allclose(each_none[col], old[col], rtol=1e-12, atol=0)
            np.testing.assert_allclose(zero[col], old[col], rtol=1e-12, atol=0)
    g = gs[0]
    m = g.plant()
    idx = m.index(g.joints)
    np.testing.assert_allclose(closed_loop_matrices(m.M, m.K, g.P, g.D, idx)[0],
                               state_matrix(m.M, m.K, P=g.P, D=g.D, idx=idx), rtol=1e-12, atol=0)


def test_batched_kappa_with_damping_equals_the_loop_kappa():
    gs = _im_sets()
    Cs = [damping.structural_damping(g.plant(), (0.0067, 0.0031)) for g in gs]
    got = sweeps.gain_sets_kappa(gs, dominant="slowest_strain", C=Cs)
    for g, C, k in zip(gs, Cs, got.kappa_per_s):
        m = g.plant()
        A = state_matrix(m.M, m.K, C, P=g.P, D=g.D, idx=m.index(g.joints))
        assert k == pytest.approx(kappa.kappa_from_poles(A, m.M, m.K,
                                                         dominant="slowest_strain").kappa,
                                  rel=1e-9)
    with pytest.raises(ValueError, match="entries"):
        sweeps.gain_sets_kappa(gs, C=Cs[:1])


def test_release_kappa_without_damping_is_case_kappa():
    g = _im_sets()[0]
    r = damping.release_kappa(g, ["y_S0"], [0.01])
    c = performance.case_kappa(g, ["y_S0"], q_b0=[0.01])
    for key in ("kappa_per_s", "kappa_slowest_per_s", "kappa_fit_per_s", "fit_r2",
                "fit_t_start_s"):
        assert r[key] == c[key]
    assert 0.0 <= r["first_mode_share_fit_end"] <= 1.0


def test_energy_parts_sum_to_the_model_and_shares_to_one():
    strain, kin = damping.laura_sara_energy_parts(60.0, 45.0, -90.0, drop=["theta_S3"])
    m = laura_sara(60.0, 45.0, -90.0, 0.0).drop(["theta_S3"])
    assert set(strain) == set(damping.STRAIN_PARTS) and set(kin) == set(damping.KINETIC_PARTS)
    np.testing.assert_allclose(sum(strain.values()), m.K, rtol=0, atol=1e-9 * np.abs(m.K).max())
    np.testing.assert_allclose(sum(kin.values()), m.M, rtol=0, atol=1e-9 * np.abs(m.M).max())
    for X in list(strain.values()) + list(kin.values()):
        assert np.linalg.eigvalsh(X).min() > -1e-9 * max(np.abs(X).max(), 1e-300)
    j = m.index(["theta_S1", "theta_S2"])
    for X in strain.values():  # SARA's joints carry no stiffness (eq. 3.2)
        assert np.count_nonzero(X[j]) == 0
    rng = np.random.default_rng(0)
    v = rng.normal(size=m.n) + 1j * rng.normal(size=m.n)
    ss, ks = damping.mode_energy_shares(v, strain, kin)
    assert sum(ss.values()) == pytest.approx(1.0, rel=1e-12)
    assert sum(ks.values()) == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("strain_share,kin_share,pole,want", [
    (dict(link1=0.05, link2=0.0, shoulder=0.9, elbow=0.05), dict(SARA0=0.9), 0.5, "LAURA joint"),
    (dict(link1=0.3, link2=0.7, shoulder=0.0, elbow=0.0), dict(SARA0=0.1), 0.5, "LAURA link"),
    (dict(link1=0.8, link2=0.2, shoulder=0.0, elbow=0.0), dict(SARA1=0.9), 0.1, "SARA-internal"),
    (dict(link1=0.8, link2=0.2, shoulder=0.0, elbow=0.0), dict(SARA2=0.9), 0.4, "coupled"),
])
def test_classify_mode_rules(strain_share, kin_share, pole, want):
    kin = dict.fromkeys(damping.KINETIC_PARTS, 0.0)
    kin.update(kin_share)
    kin["LAURA joints"] = 1.0 - sum(v for k, v in kin.items() if k != "LAURA joints")
    assert damping.classify_mode(strain_share, kin, pole) == want


def test_measured_zeta_within_the_printed_bounds():
    from mmlib.studies import structural

    z1, z2 = structural.zeta_measured("table_2_5")
    b1, b2 = thesis.IMPACT_ZETA_BOUNDS  # §2.4.2: "less than 0.06 ... and 0.01"
    assert 0 < z1 < b1 and 0 < z2 < b2
    assert structural.zeta_measured("printed_bound") == (b1, b2)
    assert structural.damping_matrix(_locked(), "none") is None
    with pytest.raises(ValueError):
        structural.zeta_measured("guess")


# -- the damping carried by the model (LinearModel.C) ------------------------------------
_Z = (0.0067, 0.0031)


def _damped_im(tL2=60.0, s1=45.0, s2=-90.0):
    from dataclasses import replace
    g = recipes.laura_sara_gains("im", tL2, s1, s2, 0.0, diagonal=True,
                                 reduction=recipes.IM_REDUCTION)
    return g, replace(g, model=g.model.with_damping(damping.structural_damping(g.model, _Z)))


def test_model_damping_travels_with_the_model():
    from mmlib.modal import guyan_model
    m = laura_sara(60.0, 45.0, -90.0, 0.0)
    C = damping.structural_damping(m, _Z)
    d = m.with_damping(C)
    assert d.M is m.M and d.K is m.K and m.C is None
    # dropping joints without stiffness keeps the reference structure: the same C as
    # building it on the dropped model
    p = d.drop(["theta_S3"])
    np.testing.assert_allclose(p.C, damping.structural_damping(m.drop(["theta_S3"]), _Z),
                               rtol=1e-9, atol=1e-12 * np.abs(C).max())
    # Guyan reduction maps C as it maps K: T^T C T
    masters = [n for n in m.names if n != "theta_L1"]
    g = guyan_model(d, masters)
    T = g.info["guyan_T"]
    np.testing.assert_allclose(g.C, T.T @ C @ T, rtol=1e-12, atol=0)
    assert guyan_model(m, masters).C is None
    with pytest.raises(ValueError, match="finite"):
        m.with_damping(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="finite"):
        m.with_damping(np.full((m.n, m.n), np.nan))


def test_every_closed_loop_reads_the_model_damping():
    from mmlib import bounds, methods, observers, simulate
    g0, g = _damped_im()
    m = g.plant()
    idx = m.index(g.joints)
    A = state_matrix(m.M, m.K, m.C, P=g.P, D=g.D, idx=idx)
    assert not np.allclose(A, g0.closed_loop().A)  # the damping is there ...
    np.testing.assert_allclose(g.closed_loop().A, A, rtol=1e-12, atol=0)  # ... every path has it
    for rule in ("first_mode", "slowest_strain"):
        own = sweeps.gain_sets_kappa([g], dominant=rule)
        given = sweeps.gain_sets_kappa([g0], dominant=rule, C=[m.C])
        np.testing.assert_allclose(own.kappa_per_s, given.kappa_per_s, rtol=1e-12)
    r = simulate.simulate_release(m, g.joints, g.P, g.D, [0.0, 0.1], base=["y_S0"],
                                  q_b0=[0.01])
    np.testing.assert_allclose(r.A, A, rtol=1e-12, atol=0)
    x0 = simulate.base_deflection_state(m, ["y_S0"], [0.01], rigid=g.joints)
    G = np.zeros((len(idx), 2 * m.n))
    G[:, idx], G[:, [m.n + i for i in idx]] = g.P, g.D
    t = np.linspace(0.0, 2.0, 400)
    assert bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=2.0, samples=400) == \
        pytest.approx(simulate.peak_torque(A, G, x0, t), rel=1e-9)
    Gm = np.zeros((len(idx), 2 * m.n))
    Gm[0, 0] = 1.0
    Minv = np.linalg.inv(m.M)
    B = np.zeros((2 * m.n, len(idx)))
    B[m.n:] = Minv[:, idx]
    np.testing.assert_allclose(methods.closed_loop_matrix(m, g.joints, Gm),
                               state_matrix(m.M, m.K, m.C) - B @ Gm, rtol=1e-12, atol=1e-12)
    obs = observers.kalman_observer(m, g.joints)
    Aobs, _ = obs._AB()
    np.testing.assert_allclose(Aobs, state_matrix(m.M, m.K, m.C), rtol=1e-12, atol=0)


def test_bound_search_uses_the_plant_damping():
    from mmlib import bounds
    m_b, k_b, mu = 2.0, 50.0, 0.2
    m_r = mu * m_b
    plant = LinearModel(["x_b", "q_r"], np.array([[m_b + m_r, m_r], [m_r, m_r]]),
                        np.diag([k_b, 0.0]))
    damped = plant.with_damping(np.diag([2 * 0.05 * np.sqrt(k_b * m_b), 0.0]))
    opts = dict(max_iter=40, min_step=0.25, polish=40)
    b0 = bounds.damping_bound(plant, ["q_r"], **opts)
    b1 = bounds.damping_bound(damped, ["q_r"], **opts)
    # the undamped optimum's gains on the damped plant: a point the damped search can reach
    A = closed_loop_matrices(damped.M, damped.K, np.atleast_2d(b0.P), np.atleast_2d(b0.D), [1],
                             damped.C)[0]
    k_at = kappa.kappa_from_poles(A, damped.M, damped.K, dominant="slowest_strain").kappa
    assert abs(k_at / b0.kappa - 1) > 0.05   # the base damper moves the kappa at those gains
    assert b1.kappa >= k_at * (1 - 1e-6)     # the damped search does at least as well there
    # and what it reports is the damped loop's kappa at its gains (ignoring C it would
    # report the undamped loop's)
    A1 = closed_loop_matrices(damped.M, damped.K, np.atleast_2d(b1.P), np.atleast_2d(b1.D),
                              [1], damped.C)[0]
    assert b1.kappa == pytest.approx(kappa.kappa_from_poles(
        A1, damped.M, damped.K, dominant="slowest_strain").kappa, rel=1e-9)


def test_beyond_studies_refuse_an_unknown_damping_reading():
    from mmlib.studies import beyond
    for study in (beyond.zeta_results, beyond.retuning_results, beyond.bound_results,
                  beyond.choice_results, beyond.csd_results):
        with pytest.raises(ValueError, match="damping must be one of"):
            study("modall")
    g0, g = _damped_im()
    d = beyond._damped(g0, "modal")
    from mmlib.studies import structural
    np.testing.assert_allclose(d.model.C, structural.damping_matrix(g0.model, "modal"),
                               rtol=1e-12, atol=0)
    assert beyond._damped(g0, "none") is g0 and beyond._damped(None, "modal") is None
