"""``advise`` (mmlib.advise, python -m mmlib advise): issue 15's "Done when".

* on ``laura_sara.toml`` the locked frequencies are Table 2.6's compliant-joint values (the
  thesis's printed numbers within the scorecard's frequency tolerance, and the design model's
  ``table_2_6`` to rounding) and the IM κ at the experiments' 45 deg grid is the design
  model's (``dominant_mode_change.kappa_eig``), P-PED the recipe's;
* on ``ols.toml`` κ is that of ``fig_5_8_to_5_10`` (P-PED_A full, P-PED_B, IM diagonal);
* on the VS files κ is that of the VS study;
* odd descriptions are flagged per configuration or warned about, never a traceback;
* the attainable bound is a hook ("bound: not available" without it); the built-in one
  (decentralised joint PD, mmlib.bounds) is never below the κ of the decentralised gains
  (IM's) at the configurations it evaluates, and its gains reach the κ it reports.

The references come from mmlib.models / mmlib.recipes / mmlib.performance, a separate code
path from the description files.
"""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np
import pandas as pd
import pytest

from mmlib import advise as av, cli, manipulator as mp, performance as pf, recipes, thesis
from mmlib.paths import TABLES
from mmlib.results.scorecard import agrees

G45 = np.arange(-180.0, 180.0 - 1e-9, 45.0)


def _derived(name):
    return pd.read_csv(TABLES / f"{name}.csv")


@lru_cache(maxsize=None)
def _laura(tL2):
    d = mp.load(mp.thesis_file("laura_sara")).with_macro(L2=tL2)
    return av.advise(d, axes=dict(S1=G45, S2=G45), progress=False)


@lru_cache(maxsize=None)
def _ols(variant="A"):
    d = mp.load(mp.thesis_file("ols"))
    if variant != "A":
        from dataclasses import replace
        d = replace(d, design=replace(d.design, pped_variant=variant))
    return av.advise(d, axes=dict(S1=G45, S2=G45), progress=False)


# --------------------------------------------------------------------------
# LAURA-SARA
# --------------------------------------------------------------------------
@pytest.mark.parametrize("cfg", sorted(thesis.IMPACT_CONFIGS))
def test_laura_sara_locked_frequencies_are_table_2_6(cfg):
    tL2, tS1 = thesis.IMPACT_CONFIGS[cfg]
    d = mp.load(mp.thesis_file("laura_sara")).with_macro(L2=tL2)
    a = av.advise(d, axes=dict(S1=[tS1], S2=[0.0]), progress=False)
    row = a.kappa.iloc[0]
    t26 = _derived("table_2_6").set_index(["config", "mode"])
    for mode in (1, 2):
        f = float(row[f"mode{mode}_hz"])
        assert agrees(thesis.TABLE_2_6[(cfg, mode)]["compliant"], f, "frequency")
        assert f == pytest.approx(t26.loc[(cfg, mode), "compliant_hz"], rel=1e-9)


def test_cli_prints_table_2_6_config_iii(capsys):
    """Configuration III (theta_L2 = 45, SARA straight): the nominal locked modes."""
    rc = cli.main(["advise", str(mp.thesis_file("laura_sara")), "--macro", "L2=45",
                   "--grid", "90", "--no-bound", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    f = [m["freq_hz"] for m in out["locked_modes"][:2]]
    for mode in (1, 2):
        assert agrees(thesis.TABLE_2_6[("III", mode)]["compliant"], f[mode - 1], "frequency")
    assert out["bound"] is None


@pytest.mark.parametrize("tL2", [-15.0, 60.0])
def test_laura_sara_im_kappa_is_the_design_models(tL2):
    a = _laura(tL2)
    ref = _derived("dominant_mode_change")
    ref = ref[ref.laura2_deg == tL2]
    k = a.kappa[a.kappa.method == "im"].merge(
        ref, left_on=["S1_deg", "S2_deg"], right_on=["theta_s1_deg", "theta_s2_deg"])
    assert len(k) == len(G45) ** 2
    ok = k.kappa_eig.notna()
    assert (k.flag[ok] == "ok").all() and (k.flag[~ok] == "im_no_real_gains").all()
    np.testing.assert_allclose(k.kappa_per_s[ok], k.kappa_eig[ok], rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("s1,s2", [(0.0, 0.0), (45.0, -135.0), (-90.0, 90.0)])
def test_laura_sara_pped_kappa_is_the_recipes(s1, s2):
    a = _laura(60.0)
    g = recipes.laura_sara_gains("pped", 60.0, s1, s2, 0.0)
    ref = pf.case_kappa(g, ["x_S0", "y_S0", "theta_S0"], time_history=False)["kappa_per_s"]
    row = a.kappa[(a.kappa.method == "pped") & (a.kappa.S1_deg == s1) & (a.kappa.S2_deg == s2)]
    assert float(row.kappa_per_s.iloc[0]) == pytest.approx(ref, rel=1e-7, abs=1e-9)


def test_laura_sara_maps_are_figures_6_7_to_6_9():
    a = _laura(-15.0)
    ref = _derived("prediction_maps")
    ref = ref[ref.laura2_deg == -15.0]
    j = a.maps.merge(ref, left_on=["S1_deg", "S2_deg"], right_on=["theta_s1_deg", "theta_s2_deg"])
    assert len(j) == 16  # the table's 30 deg grid meets the 45 deg grid at multiples of 90
    for m in ("cm", "adm", "mim"):
        np.testing.assert_allclose(j[m + "_x"], j[m + "_y"], rtol=1e-8)


def test_picks_and_regret_are_consistent():
    a = _laura(-15.0)
    for _, p in a.picks.iterrows():
        km = a.kappa[(a.kappa.method == p.method) & (a.kappa.flag == "ok")]
        assert p.kappa_best_per_s == pytest.approx(km.kappa_per_s.max())
        assert p.regret_per_s == pytest.approx(p.kappa_best_per_s - p.kappa_per_s)
        assert p.regret_per_s >= -1e-12
        best_map = a.maps[p["map"]].max()
        at = a.maps[(a.maps.S1_deg == p.S1_deg) & (a.maps.S2_deg == p.S2_deg)]
        assert float(at[p["map"]].iloc[0]) == best_map
    b = a.best[a.best.method == "im"]
    assert list(b["rank"]) == [1, 2, 3]
    assert b.kappa_per_s.is_monotonic_decreasing


# --------------------------------------------------------------------------
# OLS and VS
# --------------------------------------------------------------------------
@pytest.mark.parametrize("variant,method,ref_method", [("A", "pped", "pped_a"),
                                                       ("B", "pped", "pped_b"),
                                                       ("A", "im", "im")])
def test_ols_kappa_is_fig_5_8_to_5_10(variant, method, ref_method):
    a = _ols(variant)
    ref = _derived("fig_5_8_to_5_10")
    ref = ref[ref.method == ref_method]
    k = a.kappa[a.kappa.method == method].merge(
        ref, left_on=["S1_deg", "S2_deg"], right_on=["theta_s1_deg", "theta_s2_deg"])
    assert len(k) == len(G45) ** 2
    np.testing.assert_allclose(k.kappa_per_s_x, k.kappa_per_s_y, rtol=1e-7, atol=1e-9)


def test_ols_pped_zero_poles_are_not_instability():
    """Full P-PED on three joints with a rank-two J (eq. 3.20) leaves a zero pole pair."""
    a = _ols("A")
    assert (a.kappa.flag == "ok").all()


@pytest.mark.parametrize("system", ["VS1", "VS2", "VS3", "VS4"])
def test_vs_kappa_is_the_vs_study(system):
    th = np.arange(-180.0, 180.0, 30.0)
    a = av.advise(mp.load(mp.thesis_file(system.lower())), axes=dict(r=th), progress=False)
    ref = pf.vs_study([system], th, ("pped_a", "im"), time_history=False, progress=False)
    for m, rm in (("pped", "pped_a"), ("im", "im")):
        np.testing.assert_allclose(a.kappa[a.kappa.method == m].kappa_per_s.to_numpy(),
                                   ref[ref.method == rm].kappa_per_s.to_numpy(),
                                   rtol=1e-7, atol=1e-9)


# --------------------------------------------------------------------------
# odd descriptions (item 5), the bound seam, outputs
# --------------------------------------------------------------------------
CLOSE_MODES = """\
[manipulator]
name = "close modes"
[macro]
chain = [{ type = "link", name = "beam", length_m = 1.0, EI_Nm2 = 1000.0, EA_N = 1000.0,
           mass_per_length_kg_m = 0.0 }]
[micro]
base = { name = "B", mass_kg = 2.0, I_cg_kgm2 = 0.05 }
joint = [
  { name = "W1", length_m = 0.3, mass_kg = 1.2, r_cg_m = 0.15, I_cg_kgm2 = 0.009 },
  { name = "W2", length_m = 0.2, mass_kg = 0.6, r_cg_m = 0.10, I_cg_kgm2 = 0.002 },
]
"""


def test_no_real_im_gains_is_a_per_configuration_flag(tmp_path, capsys):
    """An axial mode as low as the bending mode: eq. 3.37 fails where the joints couple."""
    f = tmp_path / "close.toml"
    f.write_text(CLOSE_MODES.replace("EA_N = 1000.0,\n          ", "EA_N = 1000.0, "))
    rc = cli.main(["advise", str(f), "--grid", "30", "--method", "im", "--json"])
    cap = capsys.readouterr()
    assert rc == 0 and "Traceback" not in cap.err
    out = json.loads(cap.out)
    n = out["flags"]["im"]
    assert n["im_no_real_gains"] > 0 and n["ok"] > 0
    assert n["im_no_real_gains"] + n["ok"] == out["configurations"]
    a = av.advise(mp.load(f), step_deg=30, methods=["im"], progress=False)
    bad = a.kappa[a.kappa.flag == "im_no_real_gains"]
    assert bad.kappa_per_s.isna().all()
    assert len(a.gains) > 0  # gains of the usable configurations, none of the flagged ones
    assert set(zip(bad.W1_deg, bad.W2_deg)).isdisjoint(zip(a.gains.W1_deg, a.gains.W2_deg))
    # flagged configurations are never picked as best
    assert set(zip(a.best.W1_deg, a.best.W2_deg)).isdisjoint(zip(bad.W1_deg, bad.W2_deg))
    assert f"flagged {n['im_no_real_gains']} im_no_real_gains" in av.report(a)


def test_micro_heavier_than_macro_is_warned(tmp_path, capsys):
    f = tmp_path / "heavy.toml"
    f.write_text(CLOSE_MODES.replace("EA_N = 1000.0,\n          ", "EA_N = 1.0e7, ")
                 .replace("mass_kg = 1.2", "mass_kg = 12.0"))
    rc = cli.main(["advise", str(f), "--grid", "90"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "warning: micro-manipulator links (12.6 kg) are heavier than" in out
    rc = cli.main(["advise", str(f), "--grid", "90", "--json"])
    assert any("heavier" in w for w in json.loads(capsys.readouterr().out)["warnings"])


def test_bound_hook_seam():
    d = mp.load(mp.thesis_file("vs1"))
    a = av.advise(d, axes=dict(r=[0.0, 90.0]), progress=False)
    assert a.bound is None and av.report(a).splitlines()[-1] == "bound: not available"
    seen = {}

    def hook(desc, table, picks):
        seen["n"] = len(table)
        seen["maps"] = set(picks["map"])
        return dict(kappa_per_s=9.5, label="test bound")

    b = av.advise(d, axes=dict(r=[0.0, 90.0]), bound=hook, progress=False)
    assert seen["n"] == 4  # two angles x two methods
    assert seen["maps"] == {"cm", "adm", "mim"}
    assert av.report(b).splitlines()[-1] == "bound: test bound kappa 9.500 1/s"
    assert av.summary(b)["bound"]["kappa_per_s"] == 9.5


def test_out_dir_and_json_carry_the_report(tmp_path, capsys):
    out = tmp_path / "adv"
    rc = cli.main(["advise", str(mp.thesis_file("vs2")), "--grid", "30", "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 0
    for nm in ("kappa.csv", "gains.csv", "maps.csv", "picks.csv", "best.csv",
               "locked_modes.csv", "kappa.png", "maps.png"):
        assert (out / nm).stat().st_size > 0
    k = pd.read_csv(out / "kappa.csv")
    assert {"r_deg", "method", "kappa_per_s", "flag", "mode1_hz"} <= set(k.columns)
    rc = cli.main(["advise", str(mp.thesis_file("vs2")), "--grid", "30", "--json"])
    js = json.loads(capsys.readouterr().out)
    rec = js["recommendation"]
    assert f"recommendation: r {rec['r_deg']:g} deg with {rec['method']} " \
           f"(kappa {rec['kappa_per_s']:.3f} 1/s)" in text
    for m in js["locked_modes"]:
        assert f"{m['mode']}: {m['freq_hz']:.3f} Hz" in text
    def k3(x):  # the report prints a rounding-level negative kappa (a marginal pole) as 0.000
        t = f"{x:.3f}"
        return "0.000" if t == "-0.000" else t

    for m, st in js["kappa_stats"].items():
        assert (f"kappa {m}: min {k3(st['min_per_s'])}, mean {k3(st['mean_per_s'])}, "
                f"max {k3(st['max_per_s'])} 1/s") in text
    for b in js["best"]:
        assert f"r {b['r_deg']:g} deg kappa {b['kappa_per_s']:.3f}" in text


def test_cli_usage_errors(capsys):
    f = str(mp.thesis_file("vs1"))
    assert cli.main(["advise", f, "--grid", "-5"]) == 2
    assert cli.main(["advise", f, "--macro", "L2"]) == 2
    assert cli.main(["advise", f, "--macro", "Q=3"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("error: ") == 3
    assert "no macro joint 'Q'" in err


def test_three_gridded_joints_are_refused_naming_the_key(tmp_path, capsys):
    text = mp.thesis_file("laura_sara").read_text().replace("range_deg = [0.0, 0.0]",
                                                           "range_deg = [-90.0, 90.0]")
    f = tmp_path / "ls3.toml"
    f.write_text(text)
    rc = cli.main(["advise", str(f), "--grid", "90"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "ls3.toml" in err and "[micro.joint] key 'range_deg'" in err and "S1, S2, S3" in err


def test_no_gridded_joint_is_the_nominal_configuration_only():
    from dataclasses import replace
    d = mp.load(mp.thesis_file("vs3"))
    d = replace(d, joints=tuple(replace(j, range_deg=(30.0, 30.0), angle_deg=30.0)
                                for j in d.joints))
    a = av.advise(d, progress=False)
    assert len(a.maps) == 1 and a.grid_joints == []
    ref = pf.vs_study(["VS3"], [30.0], ("im",), time_history=False, progress=False)
    k = a.kappa[a.kappa.method == "im"].kappa_per_s.iloc[0]
    assert k == pytest.approx(ref.kappa_per_s.iloc[0], rel=1e-7)
    assert "recommendation: nominal with" in av.report(a)


def test_kappa_and_maps_do_not_depend_on_the_global_axes():
    """Rotating the whole arm (global X along the forearm instead of the ground frame) changes
    the base coordinates' axes, not the physics: κ of both methods and the maps are invariant
    (P-PED's virtual Jacobian must be expressed in the base coordinates' axes, eq. 3.11)."""
    from test_manipulator import ARM
    a = av.advise(mp.loads(ARM, "a.toml"), step_deg=60, progress=False)
    rot = ARM.replace('name = "arm"', 'name = "arm"\nreference_link = "fore"')
    b = av.advise(mp.loads(rot, "b.toml"), step_deg=60, progress=False)
    np.testing.assert_allclose(b.kappa.kappa_per_s, a.kappa.kappa_per_s, rtol=1e-8, atol=1e-9)
    for m in ("cm", "adm", "mim"):
        np.testing.assert_allclose(b.maps[m], a.maps[m], rtol=1e-7)


# --------------------------------------------------------------------------
# the built-in bound: decentralised joint PD (mmlib.bounds.damping_bound)
# --------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _ols_bound():
    d = mp.load(mp.thesis_file("ols"))
    return av.advise(d, axes=dict(S1=G45, S2=G45), bound=av.decentralised_pd_bound,
                     progress=False)


def _plant_kappa(plant, joints, p, d):
    from mmlib import kappa as kp
    from mmlib.gains import closed_loop
    cl = closed_loop(plant.M, plant.K, np.diag(p), np.diag(d), plant.index(joints))
    return kp.kappa_from_poles(cl, plant.M, plant.K).kappa


def test_ols_bound_is_at_least_im_where_it_is_evaluated():
    """The invariant: IM's diagonal gains (eq. 3.33-3.39, wrist locked) are a start, so the
    bound is >= IM's κ at each evaluated configuration -- IM's κ taken from mmlib.recipes,
    a separate code path -- and the bound's own gains (P, D >= 0) reach the κ it reports."""
    a = _ols_bound()
    b = a.bound
    assert b["joints"] == ["theta_S1", "theta_S2"] and b["locked"] == ["theta_S3"]
    where = {w for r in b["configurations"] for w in r["where"]}
    assert {"im best", "mim pick", "pped best"} <= where
    for r in b["configurations"]:
        g = recipes.ols_gains("im", r["S1_deg"], r["S2_deg"], 0.0)
        k_im = _plant_kappa(g.plant(), g.joints, np.diag(g.P), np.diag(g.D))
        assert r["kappa_bound_per_s"] >= k_im * (1 - 1e-12)
        assert r["methods"]["im"]["start"]
        assert r["methods"]["im"]["kappa_per_s"] == pytest.approx(k_im, rel=1e-7)
        assert 0 < r["methods"]["im"]["fraction"] <= 1 + 1e-12
        assert not r["methods"]["pped"]["start"]  # full P-PED on three joints: not decentralised
        assert min(r["P_Nm_per_rad"] + r["D_Nms_per_rad"]) >= 0
        assert _plant_kappa(g.plant(), g.joints, r["P_Nm_per_rad"], r["D_Nms_per_rad"]) == \
            pytest.approx(r["kappa_bound_per_s"], rel=1e-9)
    assert b["kappa_per_s"] == max(r["kappa_bound_per_s"] for r in b["configurations"])


def test_bound_configurations_are_the_im_best_and_the_mim_pick():
    a = _ols_bound()
    rows = {w: r for r in a.bound["configurations"] for w in r["where"]}
    im = a.best[(a.best.method == "im") & (a.best["rank"] == 1)].iloc[0]
    assert (rows["im best"]["S1_deg"], rows["im best"]["S2_deg"]) == (im.S1_deg, im.S2_deg)
    mim = a.picks[a.picks["map"] == "mim"].iloc[0]
    assert (rows["mim pick"]["S1_deg"], rows["mim pick"]["S2_deg"]) == (mim.S1_deg, mim.S2_deg)
    assert rows["im best"]["methods"]["im"]["kappa_per_s"] == pytest.approx(im.kappa_per_s)


def test_vs_bound_is_at_least_both_methods():
    """One micro joint: IM (eq. 5.3) and P-PED_A are both 1x1, hence decentralised starts."""
    a = av.advise(mp.load(mp.thesis_file("vs2")), step_deg=30, bound=av.decentralised_pd_bound,
                  progress=False)
    for r in a.bound["configurations"]:
        for m in ("im", "pped"):
            v = r["methods"][m]
            assert v["start"]
            assert r["kappa_bound_per_s"] >= v["kappa_per_s"] * (1 - 1e-12)


def test_no_bound_option(capsys):
    f = str(mp.thesis_file("ols"))
    assert cli.main(["advise", f, "--grid", "90", "--no-bound"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == "bound: not available"
    assert cli.main(["advise", f, "--grid", "90", "--no-bound", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["bound"] is None


def test_bound_json_and_text_carry_the_same_numbers(capsys):
    f = str(mp.thesis_file("ols"))
    assert cli.main(["advise", f, "--grid", "90"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert cli.main(["advise", f, "--grid", "90", "--json"]) == 0
    b = json.loads(capsys.readouterr().out)["bound"]
    assert f"bound: {b['label']} kappa {b['kappa_per_s']:.3f} 1/s" in text
    assert f"bound note: {b['note']}" in text
    lines = [ln for ln in text if ln.startswith("bound at ")]
    assert len(lines) == len(b["configurations"])
    for ln, r in zip(lines, b["configurations"]):
        assert ln.startswith(f"bound at {' = '.join(r['where'])} S1 {r['S1_deg']:g}, "
                             f"S2 {r['S2_deg']:g} deg: kappa {r['kappa_bound_per_s']:.3f} 1/s")
        for m, v in r["methods"].items():
            assert (f"{m} {v['kappa_per_s']:.3f} ({v['fraction']:.3f} of it"
                    + ("" if v["start"] else ", not a start")) in ln


def test_bound_at_is_validated():
    a = _ols("A")
    with pytest.raises(ValueError, match="at must name"):
        av.decentralised_pd_bound(a.description, a.kappa, a.picks, at=("nowhere",))


def test_slowest_strain_bound_compares_like_with_like():
    """``objective="slowest_strain"``: the methods' κ are taken by the same rule (not the
    table's first-mode κ), and the bound is never below IM's."""
    from mmlib import kappa as kp
    d = mp.load(mp.thesis_file("ols"))
    a = av.advise(d, axes=dict(S1=[-90.0, 0.0, 90.0], S2=[0.0, 90.0]), progress=False,
                  bound=lambda *x: av.decentralised_pd_bound(*x, objective="slowest_strain"))
    assert a.bound["objective"] == "slowest_strain"
    for r in a.bound["configurations"]:
        g = recipes.ols_gains("im", r["S1_deg"], r["S2_deg"], 0.0)
        m = g.plant()
        k = kp.kappa_from_poles(g.closed_loop(), m.M, m.K, dominant="slowest_strain").kappa
        assert r["methods"]["im"]["kappa_per_s"] == pytest.approx(k, rel=1e-7)
        assert r["kappa_bound_per_s"] >= k * (1 - 1e-12)
