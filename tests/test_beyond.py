"""Issue 14: batched kappa, Den Hartog tuning, retuning and the decentralised-PD bound."""

import numpy as np
import pytest

from mmlib import bounds, gains, kappa, modal, recipes, simulate, sweeps, tuning
from mmlib.structures import LinearModel
from mmlib.testing import assert_rel_close


def _loop_kappa(gs, dominant="first_mode"):
    m = gs.plant()
    return kappa.kappa_from_poles(gs.closed_loop(), m.M, m.K, dominant=dominant).kappa


def test_batched_kappa_equals_the_loop_kappa():
    # VS, OLS (full P-PED, diagonal IM) and LAURA-SARA (design model) gain sets, mixed
    sets = [recipes.vs_gains(m, "VS2", a) for m in recipes.METHODS["vs"]
            for a in (-60.0, 0.0, 90.0)]
    for a, b in ((0.0, 0.0), (45.0, -90.0), (150.0, 30.0)):
        d = recipes.ols_gain_sets(a, b, 0.0, diagonal=dict(pped_a=False, pped_b=False, im=True))
        sets += list(d.values())
    sets += [recipes.laura_sara_gains(m, -15.0, 45.0, 90.0) for m in ("pped", "im")]
    for dominant in ("first_mode", "slowest_strain"):
        got = sweeps.gain_sets_kappa(sets, dominant=dominant).kappa_per_s.to_numpy()
        ref = np.array([_loop_kappa(g, dominant) for g in sets])
        assert np.max(np.abs(got - ref)) <= 1e-9 * max(1.0, np.abs(ref).max()), dominant


def test_ols_gain_sets_are_the_recipe_gains():
    d = recipes.ols_gain_sets(30.0, -60.0, 0.0, diagonal=dict(pped_a=False, pped_b=True, im=True))
    for meth, diag in (("pped_a", False), ("pped_b", True), ("im", True)):
        ref = recipes.ols_gains(meth, 30.0, -60.0, 0.0, diagonal=diag)
        np.testing.assert_array_equal(d[meth].P, ref.P)
        np.testing.assert_array_equal(d[meth].D, ref.D)


def test_ols_kappa_grid_equals_the_study():
    from mmlib import performance as pf

    g = [-90.0, 0.0, 75.0]
    b = sweeps.ols_kappa_grid(g, g, progress=False)
    ref = pf.ols_study(g, g, time_history=False, progress=False)
    assert list(b.method) == list(ref.method)
    np.testing.assert_allclose(b.kappa_per_s, ref.kappa_per_s, rtol=1e-9, atol=1e-12)


def test_eig_checked_batch_repairs_vectors_like_the_single_version():
    rng = np.random.default_rng(0)
    A = rng.standard_normal((5, 6, 6))
    A[2] = np.diag([1.0, 1.0 + 1e-14, 2.0, 3.0, 4.0, 5.0]) + np.diag([1.0] + [0.0] * 4, 1)
    s, W = modal.eig_checked_batch(A)
    for i in range(5):
        res = np.abs(A[i] @ W[i] - W[i] * s[i]).max()
        assert res <= 1e-8 * max(np.abs(A[i]).max(), 1.0)


@pytest.mark.parametrize("mu", [0.01, 0.1, 0.5, 1.0, 3.0, 4.0, 8.0])
def test_appendix_b_tuning_is_den_hartog(mu):
    # eq. B.5-B.8: omega_r / omega_b = 1 / (1 + mu), analytically, for every branch
    m_b, k_b = 2.5, 40.0
    ratio, z = tuning.appendix_b_tuning(m_b, mu * m_b, k_b)
    assert_rel_close(ratio, 1.0 / (1.0 + mu), 1e-12, "frequency ratio")
    assert_rel_close(float(tuning.den_hartog_ratio(mu)), 1.0 / (1.0 + mu), 1e-15, "DH")
    if mu <= 4.0:  # under- / critically damped branch: zeta_r = sqrt(mu / (1 + mu))
        assert_rel_close(z, np.sqrt(mu / (1.0 + mu)), 1e-12, "zeta_r")


def test_den_hartog_zeta_closed_form():
    # sqrt(3 mu / (8 (1 + mu)^3)): mu = 1 -> sqrt(3/64)
    assert_rel_close(float(tuning.den_hartog_zeta(1.0)), np.sqrt(3.0 / 64.0), 1e-15, "zeta_DH")


def test_effective_mass_ratio_of_the_appendix_b_system():
    m_b, m_r, k_b = 3.0, 1.2, 50.0
    model = LinearModel(["y_b", "y_r"], np.array([[m_b + m_r, m_r], [m_r, m_r]]),
                        np.array([[k_b, 0.0], [0.0, 0.0]]))
    assert_rel_close(tuning.effective_mass_ratio(model, ["y_r"]), m_r / m_b, 1e-12, "mu")


def test_retuned_im_at_scale_one_is_the_recipe():
    for g in (recipes.vs_gains("im", "VS1", 20.0), recipes.ols_gains("im", 30.0, 60.0, 0.0)):
        r = tuning.retuned_im(g, 1.0, zeta=recipes.IM_ZETA)
        np.testing.assert_allclose(r.P, g.P, rtol=1e-14)
        np.testing.assert_allclose(r.D, g.D, rtol=1e-14)


def test_fixed_point_is_tuned_to_its_own_closed_loop_frequency():
    sets = [recipes.vs_gains("im", "VS3", a) for a in (0.0, 40.0)]
    sets += [recipes.ols_gains("im", 45.0, 90.0, 0.0)]
    for fp in tuning.im_fixed_point_batch(sets, zeta=recipes.IM_ZETA, tol=1e-8):
        if not fp.converged:
            continue
        m = fp.gains.plant()
        pk = kappa.kappa_from_poles(fp.gains.closed_loop(), m.M, m.K)
        assert_rel_close(2 * np.pi * pk.freq_hz, fp.gains.info["omega_tuned"][0], 1e-6, "fp")
    assert any(fp.converged for fp in tuning.im_fixed_point_batch(sets, zeta=0.5))


def test_bound_without_search_is_the_best_start():
    g = recipes.ols_gains("im", 30.0, 60.0, 0.0)
    m = g.plant()
    half = (g.P * 0.5, g.D)
    for rule in ("first_mode", "slowest_strain"):
        b = bounds.damping_bound(m, g.joints, starts=[(g.P, g.D), half], max_iter=0,
                                 default_starts=(), polish=0, objective=rule)
        k = [_loop_kappa(g, rule), _loop_kappa(gains.GainSet("im", g.joints, half[0], half[1],
                                                            [], {}, model=m), rule)]
        assert b.kappa == pytest.approx(max(k), rel=1e-12)


def test_bound_is_at_least_im_and_pped_on_every_configuration(monkeypatch):
    from mmlib.studies import beyond as B

    for name, step in (("BOUND_VS_STEP_DEG", 90.0), ("BOUND_OLS_STEP_DEG", 120.0),
                       ("BOUND_LS_STEP_DEG", 180.0), ("OUTPUT_FEEDBACK_STEP_DEG", 60.0)):
        monkeypatch.setattr(B, name, step)
    monkeypatch.setattr(B, "BOUND_OPTIONS", dict(max_iter=8, min_step=0.5, polish=8))
    df = B.bound_results.__wrapped__()
    assert set(df.system) == {"VS1", "VS2", "VS3", "VS4", "OLS", "LAURA-SARA"}
    tol = 1e-12
    # the slowest-strain best found on every system, within IM's peak torque
    assert df.kappa_best_per_s.notna().all()
    assert (df.best_torque_ratio <= 1 + 1e-8).all()
    assert (df.kappa_best_per_s >= df.kappa_im_slowest_per_s - tol).all()
    # P-PED's gains are starts: never above the best found where within the torque limit
    for m in ("pped_a", "pped_b", "pped"):
        ok = df[f"{m}_torque_ratio"] <= 1 - 1e-6
        assert df[f"kappa_{m}_slowest_per_s"].notna().any()
        assert (df.kappa_best_per_s[ok] >= df[f"kappa_{m}_slowest_per_s"][ok] - tol).all(), m
    # the output-feedback reference starts from the decentralised best: never below it
    ok = df.kappa_coupled_per_s.notna()
    assert ok.sum() == 9
    assert (df.kappa_coupled_per_s[ok] >= df.kappa_best_per_s[ok] * (1 - 1e-12)).all()
    assert (df.coupled_torque_ratio[ok] <= 1 + 1e-8).all()
    # the search improves on IM somewhere (it is a search, not a copy of the starts)
    assert (df.kappa_best_per_s > 1.05 * df.kappa_im_slowest_per_s).any()
    assert (df.search_starts >= 4).all()


def test_lqr_meets_the_torque_budget():
    g = recipes.ols_gains("im", 0.0, 90.0, 0.0)
    m = g.plant()
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    budget = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=30.0)
    lq = bounds.lqr_reference(m, g.joints, x0, budget)
    assert lq.matched
    assert_rel_close(lq.peak_torque, budget, 1e-3, "peak torque")
    assert lq.kappa > 0


def test_online_retuning_without_updates_is_the_eigenvalue_kappa():
    # a configuration with one dominant mode: the simulated decay (exact discretisation, envelope
    # fit) gives the pole's kappa
    g = recipes.ols_gains("im", 45.0, 90.0, 0.0)
    m = g.plant()
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    r = tuning.im_online(g, x0, zeta=recipes.IM_ZETA, update=False)
    assert r.updates == 0
    assert_rel_close(r.kappa, _loop_kappa(g), 1e-3, "kappa")


def test_online_retuning_settles_on_the_fixed_point_where_one_exists():
    g = recipes.ols_gains("im", 45.0, 90.0, 0.0)
    m = g.plant()
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    fp = tuning.im_fixed_point(g, zeta=recipes.IM_ZETA)
    assert fp.converged
    r = tuning.im_online(g, x0, zeta=recipes.IM_ZETA)
    assert r.updates > 0
    assert_rel_close(r.final_scale, fp.scale, 5e-3, "scale")


def test_inertial_damping_feedback_damps_the_first_mode(ols_im_release):
    from mmlib import methods

    g, m, _ = ols_im_release(30.0, 60.0)
    k = [kappa.kappa_from_poles(methods.closed_loop_matrix(
        m, g.joints, methods.inertial_damping_feedback(m, g.joints, x)), m.M, m.K).kappa
        for x in (0.0, 0.5)]
    assert k[1] > k[0]


def test_sharf_accelerations_apply_the_damping_wrench(ols_im_release):
    # reaction of the commanded accelerations on the base: -M_br q_r'' = -c v_b (M_br invertible)
    from mmlib import methods

    g, m, _ = ols_im_release(30.0, 60.0)
    c = 2.0
    G = methods.sharf_feedback(m, g.joints, ["y_b", "theta_b"], c)
    r, b = m.index(g.joints), m.index(["y_b", "theta_b"])
    acc_gain = -np.linalg.solve(m.M[np.ix_(r, r)], G)[:, [m.n + i for i in b]]  # q_r'' per v_b
    np.testing.assert_allclose(-m.M[np.ix_(b, r)] @ acc_gain, -c * np.eye(2), atol=1e-10)


def test_match_torque_meets_the_budget(ols_im_release):
    from mmlib import methods

    g, m, x0 = ols_im_release(30.0, 60.0)
    budget = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=30.0)
    d = methods.match_torque(m, g.joints, lambda x: methods.sharf_feedback(
        m, g.joints, ["y_b", "theta_b"], x), x0, budget, t_end=30.0)
    assert d.matched and d.stable
    assert_rel_close(d.peak_torque, budget, 0.011, "peak torque")


def test_inertial_damping_scaled_to_the_total_budget(ols_im_release):
    """The reading "total" of INERTIAL_BUDGETS: the whole feedback (stiff PD included) scaled by
    one factor s so that the total peak joint torque is IM's; its excursion and rate are those
    of the same release (independent check: the response's joint rows on the same samples)."""
    from mmlib import methods

    g, m, x0 = ols_im_release(30.0, 60.0)
    budget = bounds.pd_peak_torque(m, g.joints, g.P, g.D, x0, t_end=30.0, samples=4000)
    G0 = methods.inertial_damping_feedback(m, g.joints, 0.0)   # the stiff PD alone ...
    t = np.linspace(0.0, 30.0, 4000)
    A0 = methods.closed_loop_matrix(m, g.joints, G0)
    assert methods.peak_torque(A0, G0, x0, t) > budget           # ... exceeds IM's budget
    d = methods.match_total_torque(m, g.joints, G0, x0, budget, t_end=30.0, samples=4000)
    assert d.matched and d.stable and 0.0 < d.gain < 1.0
    assert_rel_close(d.peak_torque, budget, 0.011, "total peak torque")
    A = methods.closed_loop_matrix(m, g.joints, d.gain * G0)
    X = simulate.free_response(A, x0, t)
    r = m.index(g.joints)
    assert_rel_close(d.peak_excursion, np.abs(X[:, r]).max(), 1e-12, "peak excursion")
    assert_rel_close(d.peak_rate, np.abs(X[:, [m.n + i for i in r]]).max(), 1e-12, "peak rate")


def test_joint_peaks_of_a_released_undamped_joint():
    """q'' = -w^2 q from q0: excursion q0, rate w q0 (closed form), sampled at the extrema."""
    w, q0 = 3.0, 0.2
    A = np.array([[0.0, 1.0], [-w * w, -1e-9]])
    t = np.linspace(0.0, np.pi / w, 201)              # contains t = pi/(2w): the rate's peak
    exc, rate = simulate.joint_peaks(A, [q0, 0.0], [0], t)
    assert_rel_close(exc, q0, 1e-8, "excursion")
    assert_rel_close(rate, w * q0, 1e-8, "rate")
    assert simulate.joint_peaks(np.array([[0.0, 1.0], [-w * w, 0.1]]), [q0, 0.0], [0], t) == (
        np.inf, np.inf)
    with pytest.raises(ValueError, match="joint_index"):
        simulate.joint_peaks(A, [q0, 0.0], [1], t)


def test_committed_csd_methods_hold_every_method_to_ims_total_torque():
    """Like for like, on the committed table (make check ties it to the code): every method with a
    result is at IM's total peak joint torque of the same configuration within the 1 % the match
    allows (with the exact state and with the estimated one), excursion and rate are reported
    for it, and `common` marks exactly the configurations where all three methods have a
    result (per information; `common_all`: in both)."""
    import pandas as pd

    from mmlib import paths

    cs = pd.read_csv(paths.TABLES / "csd_methods.csv")
    ok = cs[cs.kappa_per_s.notna()]
    assert set(ok.method) == {"im", "inertial", "sharf"}
    ratio = ok.peak_torque_Nm / ok.torque_budget_Nm
    assert ratio.between(0.99, 1.01).all(), ok[~ratio.between(0.99, 1.01)]
    im = ok[ok.method == "im"]
    assert (im.peak_torque_Nm == im.torque_budget_Nm).all()
    assert (ok.peak_excursion_rad > 0).all() and (ok.peak_rate_rad_per_s > 0).all()
    keys = ["system", "laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    info = ["information"] if "information" in cs else []
    full = cs.groupby(keys + info, dropna=False).kappa_per_s.transform(
        lambda k: k.notna().all())
    assert (cs.common == full).all()
    assert cs.common.any()
    if info:  # the measured information (mmlib.observers): IM's rows repeat the ideal ones
        assert set(cs.information) == {"ideal", "measured"}
        im_i = cs[(cs.method == "im") & (cs.information == "ideal")].set_index(keys)
        im_m = cs[(cs.method == "im") & (cs.information == "measured")].set_index(keys)
        assert_rel_close(im_m.kappa_per_s.loc[im_i.index].to_numpy(),
                         im_i.kappa_per_s.to_numpy(), 1e-12, "IM measured = ideal")
        both = cs.groupby(keys, dropna=False).kappa_per_s.transform(lambda k: k.notna().all())
        assert (cs.common_all == both).all() and (cs.common_all <= cs.common).all()


def test_csd_study_refuses_an_unknown_inertial_budget(monkeypatch):
    """A misspelt reading of "inertial damping at IM's peak torque" is refused, not read as
    the other one."""
    from mmlib import methods
    from mmlib.studies import beyond

    monkeypatch.setattr(methods, "INERTIAL_BUDGET", "totl")
    monkeypatch.setenv("MMLIB_CACHE", "0")
    with pytest.raises(ValueError, match="INERTIAL_BUDGET must be one of"):
        beyond.csd_results.__wrapped__()


def test_csd_measured_information_on_two_configurations(monkeypatch):
    """The csd study on two OLS configurations: the ideal rows first, then the measured ones;
    IM's measured row repeats its ideal one (no estimator); every measured design with a result
    is at IM's total peak joint torque within the 1 % of the match; common_all implies common."""
    from mmlib.studies import beyond

    cases = [c for c in beyond._csd_cases() if c[0] == "OLS" and c[1]["theta_s1_deg"] == 0.0
             and c[1]["theta_s2_deg"] in (0.0, 90.0)]
    assert len(cases) == 2
    monkeypatch.setattr(beyond, "_csd_cases", lambda damping="none": cases)
    monkeypatch.setenv("MMLIB_CACHE", "0")
    df = beyond.csd_results.__wrapped__()
    assert list(df.information) == ["ideal"] * 6 + ["measured"] * 6
    im = df[df.method == "im"]
    assert_rel_close(im.kappa_per_s.iloc[2:].to_numpy(), im.kappa_per_s.iloc[:2].to_numpy(),
                     1e-15, "IM measured = ideal")
    ok = df[(df.information == "measured") & df.kappa_per_s.notna()]
    assert set(ok.method) >= {"im", "sharf"}
    assert_rel_close(ok.peak_torque_Nm.to_numpy(), ok.torque_budget_Nm.to_numpy(), 0.011,
                     "measured peak torque")
    assert (df.common_all <= df.common).all()


def test_csd_observer_sensitivity_at_the_default_noise_is_the_measured_information(monkeypatch):
    """On three OLS configurations (two of the sensitivity's subset, one off it) and two
    process-noise intensities: the rows at mmlib.observers.ACCEL_NOISE are the csd study's
    measured rows (κ, scale, flags within 1e-9 relative), the ideal κ beside them is the csd
    study's ideal one, the configuration off the 90 deg grid is left out, and a design with a
    result is matched and stable."""
    from mmlib import observers
    from mmlib.studies import beyond

    cases = [c for c in beyond._csd_cases() if c[0] == "OLS" and c[1]["theta_s1_deg"] == 0.0
             and c[1]["theta_s2_deg"] in (0.0, 45.0, 90.0)]
    assert len(cases) == 3
    monkeypatch.setattr(beyond, "_csd_cases", lambda damping="none": cases)
    monkeypatch.setattr(beyond, "CSD_ACCEL_NOISES", (0.1, observers.ACCEL_NOISE))
    monkeypatch.setenv("MMLIB_CACHE", "0")
    cs = beyond.csd_results.__wrapped__()
    monkeypatch.setattr(beyond, "csd_results", lambda damping="none": cs)
    sv = beyond.csd_observer_sensitivity.__wrapped__()
    assert len(sv) == 2 * 2 * 2 and set(sv.theta_s2_deg) == {0.0, 90.0}
    keys = ["theta_s1_deg", "theta_s2_deg", "method"]
    d = sv[sv.accel_noise == observers.ACCEL_NOISE].set_index(keys).sort_index()
    for info, cols in (("measured", ["scale", "kappa_per_s"]), ("ideal", ["kappa_per_s"])):
        ref = cs[(cs.information == info) & cs.method.isin(["inertial", "sharf"])
                 & (cs.theta_s2_deg != 45.0)].set_index(keys).sort_index()
        assert list(ref.index) == list(d.index)
        for c in cols:
            got = d[c if info == "measured" else "kappa_ideal_per_s"].to_numpy(float)
            want = ref[c].to_numpy(float)
            assert (np.isnan(got) == np.isnan(want)).all(), (info, c)
            ok = ~np.isnan(want)
            assert_rel_close(got[ok], want[ok], 1e-9, f"{info} {c} at the default noise")
        if info == "measured":
            assert (d.matched == ref.matched).all() and (d.stable == ref.stable).all()
    res = sv[sv.kappa_per_s.notna()]
    assert len(res) and (res.matched & res.stable).all()


def test_csd_observer_summary_compares_one_set_of_configurations():
    """Synthetic rows: a configuration without a measured result at one noise, or without an
    ideal κ, is left out of the means at every noise; the ratio is mean measured / mean
    ideal over the rest; with_result counts per noise."""
    import pandas as pd

    from mmlib.studies import beyond

    rows = []
    for s2, ideal, kap in ((0.0, 1.0, {0.1: 0.5, 1.0: 0.8}), (90.0, 3.0, {0.1: 1.5, 1.0: 2.4}),
                           (180.0, 2.0, {0.1: np.nan, 1.0: 9.0}),
                           (270.0, np.nan, {0.1: 7.0, 1.0: 7.0})):
        for noise, k in kap.items():
            rows.append(dict(system="OLS", laura2_deg=np.nan, theta_s1_deg=0.0,
                             theta_s2_deg=s2, method="sharf", accel_noise=noise,
                             kappa_per_s=k, scale=0.5, matched=True, stable=True,
                             kappa_ideal_per_s=ideal))
    so = beyond.csd_observer_summary(pd.DataFrame(rows)).set_index("accel_noise")
    assert (so.compared == 2).all() and (so.configurations == 4).all()
    assert list(so.with_result) == [3, 4]
    assert_rel_close(so.ratio.to_numpy(), [(0.5 + 1.5) / 4.0, (0.8 + 2.4) / 4.0], 1e-12, "ratio")
    assert_rel_close(so.mean_kappa_ideal_per_s.to_numpy(), [2.0, 2.0], 1e-12, "ideal mean")
