"""Chapter 6 consistency: one stability reading, saturated records left out, per-angle
judgements, the truncation cut-off as a named option (mmlib.studies.chapter6, results.ch6/ch7).

Synthetic tables only (no study is built), plus invariants of the committed tables.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mmlib import paths
from mmlib.closedloop import VERDICTS
from mmlib.results import ch6, ch7
from mmlib.studies import chapter6 as s6

KEYS = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]


# ---------------------------------------------------------------- the stability reading

def test_the_readings_split_the_three_verdicts():
    v = np.array(VERDICTS)
    assert s6.thesis_stable(v, "not_unstable").tolist() == [True, True, False]
    assert s6.thesis_stable(v, "asymptotic").tolist() == [True, False, False]
    # the default is one of them, and every row uses it through thesis_stable
    assert s6.STABILITY_READING in s6.STABILITY_READINGS
    assert (s6.thesis_stable(v) == s6.thesis_stable(v, s6.STABILITY_READING)).all()


def test_the_reading_refuses_what_is_not_a_verdict():
    with pytest.raises(ValueError, match="not a verdict"):
        s6.thesis_stable(["stable", "nearly stable"])
    with pytest.raises(ValueError, match="reading"):
        s6.thesis_stable(["stable"], "lyapunov")


def test_verdict_counts_gives_all_three_classes():
    assert s6.verdict_counts(["marginal", "unstable", "marginal"]) == \
        "0 stable, 2 marginal, 1 unstable"


def test_full_p_ped_records_exist_exactly_where_the_reading_calls_the_loop_stable():
    """The records of §6.2.1's full-matrix experiments and the stability table agree per
    LAURA angle under the one reading (committed tables; neither is regenerated here)."""
    fms = pd.read_csv(paths.TABLES / "full_matrix_stability.csv").dropna(
        subset=["discrete_class"])
    pf = fms[(fms.method == "pped") & (fms.matrices == "full")]
    ox = pd.read_csv(paths.TABLES / "pped_other_experiments.csv")
    full = ox[ox.series == "full"]
    for a in s6.LAURA2_DEG:
        stable = pf[(pf.laura2_deg == a) & s6.thesis_stable(pf.discrete_class)]
        rec = full[full.laura2_deg == a]
        assert sorted(map(tuple, stable[KEYS].to_numpy())) == \
            sorted(map(tuple, rec[KEYS].to_numpy()))


# ---------------------------------------------------------------- per-angle judgements

def test_per_angle_takes_the_angle_least_favourable_to_the_statement():
    assert s6.per_angle({-15.0: 1.03, 60.0: 0.54}, "below") == (1.03, True)
    assert s6.per_angle({-15.0: 2.97, 60.0: 5.01}, "above") == (2.97, True)
    v, complete = s6.per_angle({-15.0: np.nan, 60.0: 0.5}, "below")
    assert v == 0.5 and not complete  # an unmeasured angle: the statement does not hold
    v, complete = s6.per_angle({-15.0: np.nan}, "above")
    assert np.isnan(v) and not complete
    with pytest.raises(ValueError):
        s6.per_angle({-15.0: 1.0}, "at")


def test_angles_text_shows_both_angles():
    assert s6.angles_text({-15.0: 0.1333, 60.0: np.nan}) == "-15 deg 0.13, 60 deg none"


# ---------------------------------------------------------------- saturated records

def _records(rng, n=12, saturate=(), refuse=()):
    rows = []
    for i in range(n):
        rows.append(dict(record=f"r{i:02d}", laura2_deg=-15.0, theta_s1_deg=float(i),
                         theta_s2_deg=0.0, method="pped", series="grid",
                         kappa_per_s=0.1 + 0.05 * i, kappa_stderr=0.001, fit_r2=0.99,
                         flag="refused: x" if i in refuse else "ok",
                         sat_before_S1_share=0.0, sat_after_share=0.9 if i in saturate else 0.0,
                         saturated=i in saturate))
    return pd.DataFrame(rows)


def test_judged_leaves_out_refused_and_saturated_records():
    k = _records(np.random.default_rng(0), saturate=(0, 3), refuse=(5,))
    j = s6.judged(k)
    assert set(j.record) == set(k.record) - {"r00", "r03", "r05"}


def test_figure_6_3_never_picks_a_saturated_record(monkeypatch):
    # the lowest kappa of all is saturated (a limit cycle at the structural damping)
    k = _records(np.random.default_rng(1), saturate=(0,))
    monkeypatch.setattr(ch6, "measured_kappa", lambda: k)
    ex = ch6.figure_6_3_examples()
    assert ex.example.tolist() == ["low", "median", "high"]
    assert not ex.saturated.any()
    assert ex.record.tolist() == ["r01", "r06", "r11"]  # lowest, lower middle, highest of 11


def test_fig_6_10_r2_leaves_out_the_saturated_records(monkeypatch):
    """A map equal to the linear kappa explains it fully; the saturated limit cycles (kappa
    unrelated to the map) only enter ``r2_with_saturated``."""
    rows, maps = [], []
    grid = [float(x) for x in range(-180, 180, 45)]
    rng = np.random.default_rng(2)
    for a in s6.LAURA2_DEG:
        for s1 in grid:
            for s2 in grid:
                v = 1.0 + np.cos(np.radians(s1)) * np.sin(np.radians(s2))
                for meth in ("pped", "im"):
                    sat = meth == "pped" and s2 == 0.0
                    rows.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2,
                                     method=meth, flag="ok", saturated=sat,
                                     kappa_per_s=0.04 + 0.1 * rng.random() if sat else 0.3 * v))
                for mp in ("cm", "adm", "mim"):
                    maps.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2, map=mp,
                                     value=v))
    monkeypatch.setattr(ch6, "measured_kappa", lambda: pd.DataFrame(rows))
    monkeypatch.setattr(ch6, "map_grid", lambda: pd.DataFrame(maps))
    f = ch6.fig_6_10()
    assert np.allclose(f.r2, 1.0, atol=1e-12)
    p = f[f.method == "pped"]
    assert (p.n_saturated == len(grid)).all() and (p.n == len(grid) ** 2 - len(grid)).all()
    assert (p.r2_with_saturated < 0.99).all()
    assert np.allclose(f[f.method == "im"].r2_with_saturated, 1.0, atol=1e-12)


# ---------------------------------------------------------------- the truncation cut-off

def test_truncation_cut_off_is_one_of_its_sensitivity_values():
    assert s6.TRUNCATION in s6.TRUNCATION_SENSITIVITY
    assert [s6.truncation_column(c) for c in s6.TRUNCATION_SENSITIVITY] == \
        ["truncated_090", "truncated_095", "truncated_099"]


@pytest.mark.parametrize("share, verdict", [(0.89, True), (0.944, None), (0.905, None),
                                            (0.995, False)])
def test_truncation_verdict_is_firm_only_if_every_cut_off_agrees(share, verdict):
    v, text = ch7.truncation_verdict(share)
    assert v is verdict
    assert "0.90" in text and "0.99" in text


def _fake_truncation_inputs(monkeypatch, centre_share):
    grid = [float(x) for x in range(-180, 181, 45)]
    rec, pred, cases = [], [], []
    for a in s6.LAURA2_DEG:
        for s1 in grid:
            for s2 in grid:
                centre = s1 == 0 and s2 == 0
                kap = centre_share[a] if centre else (1.0 if (s1, s2) == (45.0, 0.0) else 0.5)
                rec.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2, method="im",
                                flag="ok", saturated=False, kappa_per_s=kap))
                pred.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2, method="im",
                                 kappa_per_s=kap, kappa_fit_per_s=kap))
    for man, a in (("ols", np.nan), ("laura_sara", -15.0), ("laura_sara", 60.0)):
        for red in (s6.IM_REDUCTION, 0.0):
            cases.append(dict(grid_deg=45, root="rule_of_thumb", manipulator=man,
                              laura2_deg=a, theta_s1_deg=0.0, theta_s2_deg=0.0, reduction=red,
                              gains_springs_shape=0.8, ref_locked=1.0))
    ols = pd.DataFrame([dict(method="im", theta_s1_deg=0.0, theta_s2_deg=0.0, kappa_per_s=0.89),
                        dict(method="im", theta_s1_deg=45.0, theta_s2_deg=0.0, kappa_per_s=1.0)])
    monkeypatch.setattr(ch6, "measured_kappa", lambda: pd.DataFrame(rec))
    monkeypatch.setattr(s6, "predicted", lambda: pd.DataFrame(pred))
    monkeypatch.setattr(s6, "reading_cases", lambda: pd.DataFrame(cases))
    monkeypatch.setattr(ch6.chapter5, "ols_results", lambda: ols)


def test_truncated_centre_shows_every_cut_off_and_copies_no_design_value(monkeypatch):
    _fake_truncation_inputs(monkeypatch, {-15.0: 0.944, 60.0: 0.905})
    t = ch6.truncated_centre()
    r = t[t.source == "records"].set_index("laura2_deg")
    assert np.allclose(r.share, [0.944, 0.905])
    assert r.truncated_090.tolist() == [False, False]
    assert r.truncated_095.tolist() == [True, True] == r.truncated.tolist()
    assert r.truncated_099.tolist() == [True, True]
    # the records hold no SARA-locked experiment: no record-based frequency change exists
    assert r.freq_change_centre_pct.isna().all()
    p = t[t.source == "predicted_poles"]
    assert np.allclose(p.freq_change_centre_pct, 20.0)
    o = t[t.source == "ols_simulation"].iloc[0]
    assert abs(o.share - 0.89) < 1e-12
    assert o.truncated_090 and o.truncated_095 and o.truncated_099


# ---------------------------------------------------------------- the full-matrix rows

def _stability_table(full_pped):
    """A synthetic full_matrix_stability: full P-PED's class per LAURA angle as given, every
    other loop stable; full P-PED damps twice as well as diagonal where it runs."""
    rows = []
    for a in s6.LAURA2_DEG:
        for s1 in (0.0, 45.0):
            for s2 in (0.0, 45.0):
                for meth, mat, cls in (("pped", "full", full_pped[a]),
                                       ("pped", "diagonal", "stable"),
                                       ("im", "full", "stable"), ("im", "diagonal", "stable"),
                                       ("stiff", "diagonal", "stable")):
                    rows.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2,
                                     method=meth, matrices=mat, discrete_class=cls,
                                     p_rank=2 if (meth, mat) == ("pped", "full") else 3,
                                     truth_kappa_per_s=0.2 if mat == "full" else 0.1,
                                     design_stable=True, truth_stable=True,
                                     delay_margin_continuous_ms=3.0,
                                     delay_margin_discrete_ms=0.0 if cls == "unstable" else 2.0))
    return pd.DataFrame(rows)


def test_full_matrix_rows_use_one_reading_and_judge_each_angle(monkeypatch):
    from mmlib.results import testbed_budget as tb
    monkeypatch.setattr(tb, "full_matrix_stability_study",
                        lambda: _stability_table({-15.0: "unstable", 60.0: "marginal"}))
    rows = {r["claim"].split(" (")[0]: r for r in tb.full_matrix_claims()}
    unst = rows["§6.2.1: SARA unstable with the full P-PED matrices"]
    # unstable at every configuration at -15 deg, marginal (stable in the reading) at 60 deg:
    # the statement holds at one angle only, and the 60 deg share decides
    assert unst["reproduced"] == pytest.approx(0.0, abs=1e-12)
    assert "-15 deg 0 stable, 0 marginal, 4 unstable" in unst["note"]
    assert "60 deg 0 stable, 4 marginal, 0 unstable" in unst["note"]
    worse = rows["§6.2.1: where SARA was stable with the full P-PED matrices, damping worse "
                 "than with the diagonal ones"]
    # only the marginal (60 deg) loops run; there full damps twice as well
    assert abs(worse["reproduced"] - 2.0) < 1e-12
    stiff = rows["stiff PD of the deployment hold unstable in the discrete loop"]
    hz, zeta = s6.STIFF_REFERENCE
    assert f"{hz:g} Hz, zeta {zeta:g}" in stiff["note"]


def test_the_asymptotic_reading_counts_marginal_loops_as_unstable():
    assert not s6.thesis_stable(["marginal"], "asymptotic").any()
    t = _stability_table({-15.0: "marginal", 60.0: "marginal"})
    pf = t[(t.method == "pped") & (t.matrices == "full")]
    assert s6.thesis_stable(pf.discrete_class).all()
    assert not s6.thesis_stable(pf.discrete_class, "asymptotic").any()
