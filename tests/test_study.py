"""``study`` (mmlib.study, python -m mmlib study): a described manipulator through Chapter 5.

The references are the committed thesis tables, built by mmlib.models / mmlib.recipes (a separate
code path from the description files and mmlib.advise's gains):

* on ``ols.toml`` at the thesis's 15 deg grid the first-mode pole kappa of P-PED_A, P-PED_B and IM
  is ``fig_5_8_to_5_10``'s to 1e-9 relative (issue 21's "Done when"), and the r2 of the maps is
  ``fig_5_12``'s;
* the time-history kappa (simulated release, fitted) agrees with the table within the tolerance
  ``make check`` measured for it across machines (mmlib.results.check.TOLERANCES);
* on a VS file the study is the VS study (mmlib.performance.vs_study), fits included;
* flagged configurations take part in no statistic; bad input is one error line, exit 2.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from mmlib import cli, grids, manipulator as mp, performance as pf, study as sm
from mmlib.paths import TABLES
from mmlib.results.check import TOLERANCES

#: |kappa| of a configuration whose first mode the method leaves undamped is rounding-level
#: (below 1e-13 1/s on OLS); relative agreement is meaningless there, so 1e-12 1/s absolute.
KAPPA_ATOL = 1e-12
OLS_METHODS = ("pped_a", "pped_b", "im")


def _ols(axes=None, time_history=False):
    d = mp.load(mp.thesis_file("ols"))
    return sm.study(d, methods=OLS_METHODS, step_deg=15.0, axes=axes,
                    time_history=time_history, progress=False)


def _against_fig_5_8(st):
    ref = pd.read_csv(TABLES / "fig_5_8_to_5_10.csv")
    j = st.kappa.merge(ref, left_on=["S1_deg", "S2_deg", "method"],
                       right_on=["theta_s1_deg", "theta_s2_deg", "method"])
    assert len(j) == len(st.kappa)
    assert (j.matrices_x == j.matrices_y).all()  # P-PED full, IM diagonal (§5.2.2)
    return j


def test_ols_15deg_pole_kappa_is_fig_5_8_to_5_10():
    st = _ols()
    assert len(st.kappa) == 24 * 24 * 3  # §5.2.1: 15 deg intervals, -180..165
    assert (st.kappa.flag == "ok").all()
    j = _against_fig_5_8(st)
    np.testing.assert_allclose(j.kappa_per_s_x, j.kappa_per_s_y, rtol=1e-9, atol=KAPPA_ATOL)
    r2 = pd.read_csv(TABLES / "fig_5_12.csv").merge(st.r2, on=["map", "method"])
    assert len(r2) == 9 and (r2.n_configurations == 576).all()
    np.testing.assert_allclose(r2.r2_pole, r2.r2, rtol=1e-8, atol=1e-12)


def test_ols_time_history_kappa_is_the_tables_within_check_tolerance():
    g = grids.EXPERIMENT_DEG  # 45 deg: 64 of the table's 576 configurations
    st = _ols(axes=dict(S1=g, S2=g), time_history=True)
    j = _against_fig_5_8(st)
    tol = TOLERANCES["fig_5_8_to_5_10"]
    for col in ("kappa_fit_per_s", "kappa_fit_stderr_per_s", "fit_r2"):
        a, b = j[col + "_x"].to_numpy(), j[col + "_y"].to_numpy()
        assert (np.isnan(a) == np.isnan(b)).all(), col  # the same fits refused
        rtol, atol = tol.of(col)
        ok = ~np.isnan(b)
        np.testing.assert_allclose(a[ok], b[ok], rtol=rtol, atol=atol, err_msg=col)


def test_vs_study_is_the_vs_study():
    th = grids.circle(30.0)
    st = sm.study(mp.load(mp.thesis_file("vs2")), methods=("pped_a", "im"), axes=dict(r=th),
                  progress=False)
    ref = pf.vs_study(["VS2"], th, ("pped_a", "im"), progress=False)
    tol = TOLERANCES["fig_5_2"]
    for m in ("pped_a", "im"):
        a = st.kappa[st.kappa.method == m].reset_index(drop=True)
        b = ref[ref.method == m].reset_index(drop=True)
        np.testing.assert_allclose(a.kappa_per_s, b.kappa_per_s, rtol=1e-9, atol=KAPPA_ATOL)
        for col in ("kappa_fit_per_s", "fit_r2"):
            x, y = a[col].to_numpy(), b[col].to_numpy()
            assert (np.isnan(x) == np.isnan(y)).all()
            rtol, atol = tol.of(col)
            np.testing.assert_allclose(x[~np.isnan(y)], y[~np.isnan(y)], rtol=rtol, atol=atol)


def test_the_release_is_one_cm_of_transverse_base_deflection():
    base, q0 = sm.release_deflection(mp.load(mp.thesis_file("ols")))
    assert base == ["y_b", "theta_b"] and q0 == (0.01, 0.0)  # §5.1.2, q_b0 = [1 cm, 0]
    base, q0 = sm.release_deflection(mp.load(mp.thesis_file("laura_sara")))
    assert base == ["x_S0", "y_S0", "theta_S0"] and q0 == (0.0, 0.01, 0.0)


CLOSE_MODES = """\
[manipulator]
name = "close modes"
[macro]
chain = [{ type = "link", name = "beam", length_m = 1.0, EI_Nm2 = 1000.0, EA_N = 1000.0, mass_per_length_kg_m = 0.0 }]
[micro]
base = { name = "B", mass_kg = 2.0, I_cg_kgm2 = 0.05 }
joint = [
  { name = "W1", length_m = 0.3, mass_kg = 1.2, r_cg_m = 0.15, I_cg_kgm2 = 0.009 },
  { name = "W2", length_m = 0.2, mass_kg = 0.6, r_cg_m = 0.10, I_cg_kgm2 = 0.002 },
]
"""


def test_flagged_configurations_take_part_in_no_statistic(tmp_path):
    """An axial mode as low as the bending mode: eq. 3.37 has no real IM gains at some angles."""
    f = tmp_path / "close.toml"
    f.write_text(CLOSE_MODES)
    st = sm.study(mp.load(f), methods=("im",), step_deg=30.0, time_history=False,
                  progress=False)
    k = st.kappa
    bad = k[k.flag != "ok"]
    assert (bad.flag == "im_no_real_gains").any() and (k.flag == "ok").any()
    assert bad[list(sm.KAPPA_READINGS)].isna().all().all()
    assert bad[list(sm.RELEASE_METRICS)].isna().all().all()
    ok = set(zip(k.W1_deg[k.flag == "ok"], k.W2_deg[k.flag == "ok"]))
    assert set(zip(st.best.W1_deg, st.best.W2_deg)) <= ok
    assert (st.r2.n_configurations == len(ok)).all()
    s = sm.summary(st)
    assert s["kappa"]["im"]["flags"]["ok"] == len(ok)
    assert s["kappa"]["im"]["flags"]["im_no_real_gains"] == len(bad)
    assert f"flagged {len(bad)} im_no_real_gains" in sm.report(st)


def test_cli_json_and_text_carry_the_same_picks(tmp_path, capsys):
    f = str(mp.thesis_file("vs1"))
    rc = cli.main(["study", f, "--grid", "45", "--method", "im", "--json",
                   "--out", str(tmp_path)])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "best.csv", "kappa.csv", "maps.csv", "picks.csv", "r2.csv"]
    assert len(pd.read_csv(tmp_path / "kappa.csv")) == out["configurations"] == 8
    rc = cli.main(["study", f, "--grid", "45", "--method", "im"])
    text = capsys.readouterr().out
    assert rc == 0
    for p in out["picks"]:
        assert (f"{p['map']:<4} im       at (r {p['r_deg']:g}): kappa {p['kappa_per_s']:6.3f}, "
                f"best {p['kappa_best_per_s']:6.3f}, regret {p['regret_per_s']:6.3f}") in text
    for r in out["r2"]:
        assert f"{r['map']:<4} im       {r['r2_pole']:7.3f} {r['r2_fit']:7.3f}" in text
    rel = out["kappa"]["im"]["release"]
    assert (f"torque {rel['peak_torque_Nm']['median']:.3g} / {rel['peak_torque_Nm']['max']:.3g} Nm"
            in text)


def test_release_metrics_are_those_of_the_fitted_release():
    """Peak torque of the study's release = bounds.pd_peak_torque on the same window (the same
    expm response, sampled 200 000 times instead of 40 points per cycle of the fastest pole)."""
    from mmlib import bounds

    d = mp.load(mp.thesis_file("ols"))
    st = sm.study(d, methods=("im",), axes=dict(S1=[45.0], S2=[-90.0]), progress=False)
    row = st.kappa.iloc[0]
    gs = sm.advise.design_gains(d, "im", dict(S1=45.0, S2=-90.0))
    m = gs.plant()
    base, q0 = sm.release_deflection(d)
    x0 = sm.performance.simulate.base_deflection_state(m, base, q0, rigid=gs.joints)
    ref = bounds.pd_peak_torque(m, gs.joints, gs.P, gs.D, x0, t_end=row.release_t_end_s,
                                samples=200_000)  # 5e-5 s: the peak to 1e-5
    # sampled at 40 points per cycle of the fastest pole: within 1 - cos(pi/40) = 0.31 % below
    assert ref * (1 - 3.1e-3) <= row.peak_torque_Nm <= ref * (1 + 1e-9)
    assert row.peak_excursion_rad > 0 and row.peak_rate_rad_per_s > 0


@pytest.mark.parametrize("args,msg", [
    (["--method", "pped_a"], "variants A and B are for an axially rigid link"),
    (["--method", "lqr"], "method must be one of"),
    (["--grid", "-15"], "grid step must be a positive"),
    (["--macro", "L2"], "expected JOINT=DEG"),
])
def test_cli_refuses_bad_input_in_one_line(args, msg, capsys):
    rc = cli.main(["study", str(mp.thesis_file("laura_sara")), "--no-time-history"] + args)
    err = capsys.readouterr().err
    assert rc == 2
    assert msg in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
