"""The ζ sweep's joint motion and Pareto front, retuning over common sets, the online limit
flag and the strain shares behind the LAURA-SARA window question, and the configuration
choice's best configuration, regret and top-10 % overlap."""

import numpy as np
import pandas as pd
import pytest

from mmlib import recipes, simulate, tuning
from mmlib.studies import beyond as B
from mmlib.testing import assert_rel_close


def _vs_release(theta=30.0, zeta=0.5):
    g = recipes.vs_gains("im", "VS2", theta, zeta=zeta)
    m = g.plant()
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    w1 = float(np.asarray(g.info["omega_tuned"], float)[0])
    return g, m, x0, np.linspace(0.0, 10 * 2 * np.pi / w1, 4000)


def test_release_joint_peaks_are_the_joint_peaks_of_the_free_response():
    # the blocked selection-matrix path against simulate.joint_peaks (matrix exponential
    # at every sample): the same peaks
    g, m, x0, t = _vs_release()
    got = tuning.release_joint_peaks(g, x0, t)
    ref = simulate.joint_peaks(g.closed_loop().A, x0, m.index(g.joints), t)
    assert_rel_close(got[0], ref[0], 1e-9, "excursion")
    assert_rel_close(got[1], ref[1], 1e-9, "rate")


def test_release_joint_peaks_of_an_undamped_released_joint():
    # q'' = -w^2 q from q0 (one joint, no structure): excursion q0, rate w q0
    from mmlib.gains import GainSet
    from mmlib.structures import LinearModel

    w, q0, J = 2.0, 0.1, 0.5
    m = LinearModel(["q"], np.array([[J]]), np.array([[0.0]]))
    g = GainSet("im", ["q"], np.array([[J * w * w]]), np.array([[1e-12]]), [], {}, model=m)
    t = np.linspace(0.0, np.pi / w, 401)           # contains the rate's peak at pi / (2 w)
    exc, rate = tuning.release_joint_peaks(g, np.array([q0, 0.0]), t)
    assert_rel_close(exc, q0, 1e-8, "excursion")
    assert_rel_close(rate, w * q0, 1e-8, "rate")


def test_pareto_efficient_marks_the_undominated_points():
    kap = [1.0, 2.0, 3.0, 2.5, np.nan, 3.0]
    exc = [0.5, 0.4, 0.6, 0.7, 0.1, 0.6]
    # 0 dominated by 1 (less kappa, more motion); 3 by 2; 4 has a NaN; 2 and 5 tie (both kept)
    np.testing.assert_array_equal(tuning.pareto_efficient(kap, exc),
                                  [False, True, True, False, False, True])
    with pytest.raises(ValueError, match="1-d"):
        tuning.pareto_efficient([1.0, 2.0], [1.0])


def _zeta_frame():
    rows = []
    # configuration a: every zeta; b: zeta 0.1 has no kappa -> left out of the common set
    for cfg, kap in (("a", {0.1: 1.0, 0.5: 3.0, 1.0: 2.0}), ("b", {0.1: np.nan, 0.5: 9.0,
                                                                    1.0: 9.0})):
        for z, k in kap.items():
            rows.append(dict(system="S", theta_r_deg={"a": 0.0, "b": 5.0}[cfg], tuning="im",
                             zeta=z, kappa_per_s=k, peak_excursion_rad=1.0 / z,
                             peak_rate_rad_per_s=2.0 / z))
    rows.append(dict(system="S", theta_r_deg=0.0, tuning="den_hartog", zeta=0.2,
                     kappa_per_s=50.0, peak_excursion_rad=0.0, peak_rate_rad_per_s=0.0))
    return pd.DataFrame(rows)


def test_zeta_means_are_over_the_configurations_where_every_zeta_has_a_value():
    z = _zeta_frame()
    p = B.zeta_pareto(z).set_index("zeta")
    assert (p.configurations == 1).all() and (p.configurations_all == 2).all()
    np.testing.assert_allclose(p.mean_kappa_per_s.loc[[0.1, 0.5, 1.0]], [1.0, 3.0, 2.0])
    # excursion falls with zeta: 0.1 is dominated by 0.5 (less kappa, more motion)
    assert list(p.pareto) == [False, True, True]
    assert list(p.best_kappa) == [False, True, False]
    bz = B.best_zeta(z).set_index("zeta")
    assert bz.mean_kappa_per_s.loc[0.5] == pytest.approx(3.0)   # b's 9.0 not in the mean
    assert bz.share_best.loc[0.5] == pytest.approx(1.0)


def test_zeta_sweep_rows_carry_the_release_peaks(monkeypatch):
    monkeypatch.setattr(B, "VS_STEP_DEG", 180.0)
    monkeypatch.setattr(B, "OLS_STEP_DEG", 180.0)
    monkeypatch.setattr(B, "LS_STEP_DEG", 360.0)
    monkeypatch.setattr(B, "LS_LAURA2_DEG", (-15.0,))
    monkeypatch.setattr(B, "VS_SYSTEMS", ("VS2",))
    df = B.zeta_results.__wrapped__()
    ok = df.kappa_per_s.notna()
    assert ok.any()
    assert (df.peak_excursion_rad[ok] > 0).all() and np.isfinite(df.peak_rate_rad_per_s[ok]).all()
    # one row checked independently: VS2 at -180 deg, zeta 0.2
    r = df[(df.system == "VS2") & (df.theta_r_deg == -180.0) & (df.zeta == 0.2)].iloc[0]
    g = recipes.vs_gains("im", "VS2", -180.0, zeta=0.2)
    m = g.plant()
    x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
    w1 = float(np.asarray(recipes.vs_gains("im", "VS2", -180.0).info["omega_tuned"])[0])
    t = np.linspace(0.0, B.ZETA_RELEASE_PERIODS * 2 * np.pi / w1, B.CSD_SAMPLES)
    exc, _ = simulate.joint_peaks(g.closed_loop().A, x0, m.index(g.joints), t)
    assert_rel_close(r.peak_excursion_rad, exc, 1e-9, "excursion")


def _rt_frame():
    return pd.DataFrame(dict(
        system=["OLS"] * 4,
        theta_s1_deg=[0.0, 0.0, 30.0, 30.0], theta_s2_deg=[0.0, 30.0, 0.0, 30.0],
        kappa_fixed_per_s=[1.0, 2.0, 3.0, 4.0],
        kappa_fixed_point_per_s=[np.nan, 2.2, 3.3, 4.4],
        fixed_point_converged=[False, True, True, True],
        kappa_oracle_scale_per_s=[2.0, 2.5, 3.5, np.nan], oracle_scale=[0.7, 0.9, 0.9, np.nan],
        kappa_designed_th_per_s=[1.0, 2.0, np.nan, 4.0],
        kappa_online_per_s=[5.0, 3.0, 1.0, 4.0],
        online_final_scale=[0.30, 1.0, 1.0, 1.44],
        online_at_limit=pd.array([True, False, False, True], dtype="boolean"),
        kappa_designed_fit_window_per_s=[1.0, 2.0, np.nan, np.nan],
        first_mode_share_release=[1.0] * 4, first_mode_share_fit_start=[1.0] * 4,
        first_mode_share_fit_end=[1.0] * 4, first_mode_share_ch6_release=[np.nan] * 4))


def test_retuning_means_are_over_one_common_set():
    s = B.retuning_summary(_rt_frame()).iloc[0]
    # rows 1 and 2 have all three kappa; 0 (no fixed point) and 3 (no oracle) are left out
    assert (s.configurations, s.common, s.left_out) == (4, 2, 2)
    assert s.mean_kappa_designed_per_s == pytest.approx(2.5)
    assert s.mean_kappa_fixed_point_per_s == pytest.approx(2.75)
    assert s.mean_kappa_oracle_scale_per_s == pytest.approx(3.0)
    assert s.mean_kappa_designed_left_out_per_s == pytest.approx(2.5)


def test_online_rows_at_a_limit_are_counted_and_left_out_of_the_judging_mean():
    s = B.online_summary(_rt_frame()).iloc[0]
    # pairs: rows 0, 1, 3 (row 2 has no reference); 0 and 3 ended at a limit
    assert (s.simulated, s.fitted, s.with_reference, s.at_limit, s.judged) == (4, 4, 3, 2, 1)
    assert s.ratio == pytest.approx(3.0 / 2.0)
    assert s.ratio_with_limit == pytest.approx((5.0 + 3.0 + 4.0) / (1.0 + 2.0 + 4.0))
    assert s.fit_window_refused == 1


def test_online_limit_flag_marks_the_scales_within_five_percent_of_a_limit(monkeypatch):
    # the flag of retuning_results on the scale the simulation ended at (stub simulation)
    monkeypatch.setattr(B, "OLS_STEP_DEG", 180.0)
    monkeypatch.setattr(B, "LS_STEP_DEG", 360.0)
    monkeypatch.setattr(B, "LS_LAURA2_DEG", (-15.0,))
    monkeypatch.setattr(B, "ONLINE_OLS_STEP_DEG", 180.0)
    monkeypatch.setattr(B, "ONLINE_LS_STEP_DEG", 360.0)
    finals = iter([0.30 * 1.049, 1.0, 1.5 / 1.049, 1.5 / 1.06, 0.5, 0.5, 0.5, 0.5])
    calls = []

    def fake_online(g, x0, *, zeta, update=True, scheme=tuning.OnlineRetuning()):
        s = next(finals) if update else 1.0
        calls.append(s)
        return tuning.OnlineResult(0.1, 0.0, 1, s)

    monkeypatch.setattr(tuning, "im_online", fake_online)
    monkeypatch.setattr(B.pf, "case_kappa", lambda *a, **k: dict(kappa_fit_per_s=0.1))
    df = B.retuning_results.__wrapped__()
    sim = df[df.online_final_scale.notna()]
    assert len(sim) >= 4
    exp = [True, False, True, False] + [False] * (len(sim) - 4)
    assert list(sim.online_at_limit.astype(bool)) == exp
    assert df.online_at_limit[df.online_final_scale.isna()].isna().all()
    assert {"kappa_oracle_scale_per_s", "oracle_scale"} <= set(df.columns)


def test_first_mode_strain_share_of_releases_along_closed_loop_modes():
    # a release along the first-mode pole's eigenvector holds all its strain energy there at
    # every time; one along another pole's holds none; a mix of the two moves towards the
    # pole that decays more slowly
    from mmlib import kappa

    g = recipes.ols_gains("im", 45.0, 90.0, 0.0)
    m = g.plant()
    cl = g.closed_loop()
    pole = kappa.kappa_from_poles(cl, m.M, m.K).pole
    s, W = np.linalg.eig(cl.A)
    up = [k for k in range(len(s)) if s[k].imag > 1e-6]
    k1 = min(up, key=lambda k: abs(s[k] - pole))
    k2 = max(up, key=lambda k: s[k].real if k != k1 else -np.inf)  # another oscillating pole
    v1, v2 = np.real(W[:, k1]), np.real(W[:, k2])
    t = [0.0, 2.0, 20.0]
    np.testing.assert_allclose(tuning.first_mode_strain_share(g, v1, t), 1.0, atol=1e-9)
    # (rounding leaves 1e-29 of the first mode in v2, which its slower decay lets grow: t <= 2 s)
    np.testing.assert_allclose(tuning.first_mode_strain_share(g, v2, t[:2]), 0.0, atol=1e-9)
    sh = tuning.first_mode_strain_share(g, v1 / np.abs(v1).max() + v2 / np.abs(v2).max(), t)
    assert 0.0 < sh[0] < 1.0
    d = np.diff(sh)
    assert np.all(d > 0) if s[k1].real > s[k2].real else np.all(d < 0)


def test_choice_names_the_best_configuration_and_scores_each_map():
    keys = ["theta_r_deg"]
    th = np.arange(10) * 10.0
    kap = pd.DataFrame(dict(theta_r_deg=th, method="im",
                            kappa_per_s=[1, 2, 3, 4, 5, 6, 7, 8, 9, 10.0]))
    mp = pd.concat([pd.DataFrame(dict(theta_r_deg=th, map="good", value=th)),
                    pd.DataFrame(dict(theta_r_deg=th, map="bad", value=-th))])
    rows = {r["map"]: r for r in B._choice(kap, mp, keys, dict(system="S"))}
    for r in rows.values():
        assert r["best_theta_r_deg"] == 90.0 and r["kappa_best_per_s"] == 10.0
        assert r["n_top"] == 1
    assert rows["good"]["pick_theta_r_deg"] == 90.0 and rows["good"]["regret"] == pytest.approx(0.0, abs=1e-12)
    assert rows["good"]["top10_overlap"] == 1.0
    assert rows["bad"]["pick_theta_r_deg"] == 0.0
    assert rows["bad"]["regret"] == pytest.approx(0.9)
    assert rows["bad"]["top10_overlap"] == pytest.approx(0.0, abs=1e-12)


def test_choice_breaks_mirror_ties_in_grid_order():
    # kappa equal at -30 and +30 up to rounding: the first in grid order is named, whichever
    # of the two the last bit favours
    th = np.array([-30.0, 0.0, 30.0])
    for eps in (1e-15, -1e-15):
        kap = pd.DataFrame(dict(theta_r_deg=th, method="im",
                                kappa_per_s=[2.0, 1.0, 2.0 * (1 + eps)]))
        mp = pd.DataFrame(dict(theta_r_deg=th, map="m", value=[1.0, 0.0, 1.0 + eps]))
        r = B._choice(kap, mp, ["theta_r_deg"], dict(system="S"))[0]
        assert r["best_theta_r_deg"] == -30.0 and r["pick_theta_r_deg"] == -30.0
