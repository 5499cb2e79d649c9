"""Issue 25: the wider calibration family, its plausibility and the joint identification.

Each test takes seconds: no whole-study builds (the ``calibration_band`` table is rebuilt by
``make check``); fits run on one member or on a synthetic Table 2.5.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from mmlib import thesis
from mmlib.testbed import budget, calibrate
from mmlib.testbed.truth import CALIBRATED, COUPLERS, PREVIOUS_CALIBRATED, TruthParameters


# -- the family ------------------------------------------------------------------------------
def test_family_keeps_the_alternatives_by_reference_and_the_adopted_set():
    for label, fields in calibrate.ALTERNATIVES.items():
        assert calibrate.FAMILY[label].fields is fields
        assert calibrate.FAMILY[label].family == "alternatives"
    assert calibrate.ALTERNATIVES[calibrate.PREVIOUS_ADOPTED] == calibrate.FITTED_DISTAL
    assert calibrate.FAMILY[calibrate.ADOPTED].fields == calibrate.FITTED
    assert calibrate.FAMILY[calibrate.ADOPTED].family == "wider"
    wider = [m for m in calibrate.FAMILY.values() if m.family == "wider"]
    assert len(wider) >= 8
    n_adopted = len(calibrate.FITTED)
    for m in calibrate.FAMILY.values():
        assert len(m.fields) <= n_adopted  # no more free parameters than the adopted set
        assert m.reading and "§" in m.reading  # a physical reading citing the thesis
    # the placements the issue names are there
    fields = {f for m in wider for f in m.fields}
    assert {"k_coupler_shoulder", "k_coupler_elbow_out", "kg_scale", "link_E_scale",
            "link_thickness_scale", "k_lock_sara", "sara0_cg_lateral"} <= fields
    assert not any("k_coupler_sara" in m.fields for m in wider)


@pytest.mark.parametrize("name", sorted(calibrate.FREE_PARAMETERS))
def test_fit_box_is_wider_than_the_plausible_range(name):
    p = calibrate.FREE_PARAMETERS[name]
    assert p.box[0] < p.plausible[0] < p.box[1]
    assert p.plausible[1] == np.inf or p.plausible[1] < p.box[1]
    assert p.reading
    for s in p.start_values():
        assert p.box[0] < s < p.box[1]


def test_plausible_ranges_follow_their_stated_reasoning():
    link = TruthParameters().design.link1
    assert calibrate.K_COUPLER_PLAUSIBLE_MIN == pytest.approx(link.E * link.I / 0.05)
    assert 1.4e3 < calibrate.K_COUPLER_PLAUSIBLE_MIN < 1.6e3
    E = calibrate.FREE_PARAMETERS["link_E_scale"]
    assert not E.in_range(0.85)  # a 15 % modulus deficit: below every aluminium alloy
    assert E.in_range(68.9e9 / link.E) and E.in_range(1.0)
    t = calibrate.FREE_PARAMETERS["link_thickness_scale"]
    assert t.in_range(1 - 0.19 / 6.35) and not t.in_range(1 - 0.21 / 6.35)
    kg = calibrate.FREE_PARAMETERS["kg_scale"]
    assert kg.in_range(1.0) and kg.in_range(0.5) and not kg.in_range(0.3)
    # the lock: arm inertia about the SARA shoulder times (2 pi 10 Hz)^2
    assert calibrate.K_LOCK_PLAUSIBLE_MIN == pytest.approx(
        calibrate._sara_arm_inertia() * (2 * np.pi * 10.0) ** 2)
    assert calibrate.FREE_PARAMETERS["k_lock_sara"].in_range(TruthParameters().k_lock_sara)
    for f, (lo, hi) in calibrate.OFFSET_BOUNDS.items():
        assert calibrate.FREE_PARAMETERS[f].plausible == (lo, hi)


def test_adopted_member_matches_stored_fit_and_is_plausible():
    stored = calibrate.stored_fit()
    mf = calibrate.assess_member(calibrate.ADOPTED, stored)
    np.testing.assert_allclose(mf.fit.residuals, stored.residuals, rtol=0, atol=1e-12)
    # the member's truth model (the wider base with the fitted values) has the stored
    # calibration's frequencies: they differ only in the air-bearing drag
    again = calibrate.stored_fit(mf.params)
    np.testing.assert_allclose(again.residuals, stored.residuals, rtol=0,
                               atol=calibrate.RESIDUAL_TOLERANCE / 100)
    assert mf.in_range == {f: True for f in calibrate.FITTED}
    assert mf.plausible
    assert mf.n_within == int(calibrate.within_rounding(stored.truth_hz).sum())
    for f in ("k_coupler_shoulder", "k_coupler_elbow_out"):
        assert CALIBRATED[f] > calibrate.K_COUPLER_PLAUSIBLE_MIN


# the calibration of test beds 1.1-1.3: distal couplers, without the air-bearing drag
PREVIOUS_VALUES = {k: v for k, v in PREVIOUS_CALIBRATED.items() if k != "c_air_bearing"}


def test_previous_calibration_fits_table_2_5_better_but_is_out_of_range():
    tp = replace(TruthParameters(), **PREVIOUS_VALUES)
    prev = calibrate.stored_fit(tp)
    mf = calibrate.assess_member(calibrate.PREVIOUS_ADOPTED, replace(prev, values=PREVIOUS_VALUES))
    # couplers of about 500 Nm/rad: an extra flexible length of about 0.15 m per link
    assert mf.in_range == {"k_coupler_elbow_in": False, "k_coupler_sara": False,
                           "sara0_cg_lateral": True, "sara_arm_cg_shift": True}
    assert not mf.plausible
    # the adoption rule traded Table 2.5 evidence for plausibility: the rms residual rose
    # (0.45 % -> 0.67 %) and one average fewer lies within its rounding interval
    adopted = calibrate.stored_fit()
    assert prev.rms < adopted.rms < 0.01
    assert mf.n_within == int(calibrate.within_rounding(adopted.truth_hz).sum()) + 1


# -- residuals against the rounding intervals --------------------------------------------------
def test_within_rounding_counts_the_intervals():
    lo, hi = calibrate.rounding_intervals()
    mid = 0.5 * (lo + hi)
    assert calibrate.within_rounding(mid).all()
    assert not calibrate.within_rounding(lo - 1e-6).any()
    assert not calibrate.within_rounding(hi + 1e-6).any()
    f = mid.copy()
    f[3, 0] = hi[3, 0] + 1e-4  # IV mode 1 just above 0.525 Hz
    f[0, 1] = lo[0, 1] - 1e-4  # I mode 2 just below its interval
    w = calibrate.within_rounding(f)
    assert int(w.sum()) == 6 and not w[3, 0] and not w[0, 1]


# -- fits recover a synthetic ground truth ----------------------------------------------------
@pytest.mark.parametrize("label, truth, rel", [
    ("link modulus", {"link_E_scale": 0.93}, 1e-4),
    ("gearbox k_g", {"kg_scale": 0.6}, 1e-3),
    ("SARA lock", {"k_lock_sara": 300.0}, 1e-3),
    ("link-root couplers", {"k_coupler_shoulder": 4000.0, "k_coupler_elbow_out": 2500.0}, 1e-2),
])
def test_member_fit_recovers_a_perturbed_truth(label, truth, rel):
    # perturb a known quantity of the truth model, take its frequencies as "measured", fit
    tp = calibrate.apply_values(calibrate.wider_base(), truth)
    measured = calibrate.frequency_table(tp)
    mf = calibrate.fit_member(label, measured=measured)
    assert mf.fit.rms < 1e-5
    for k, v in truth.items():
        assert mf.fit.values[k] == pytest.approx(v, rel=rel), k


def test_apply_values_changes_what_it_names():
    base = calibrate.wider_base()
    assert all(np.isinf(getattr(base, f)) for f in COUPLERS)
    assert base.sara0_cg_lateral == base.sara_arm_cg_shift == 0.0
    tp = calibrate.apply_values(base, {"kg_scale": 0.5, "link_thickness_scale": 0.9})
    assert tp.design.shoulder.k_g == pytest.approx(0.5 * base.design.shoulder.k_g)
    assert tp.design.elbow.k_g == pytest.approx(0.5 * base.design.elbow.k_g)
    assert tp.design.link2.I == pytest.approx(0.9**3 * base.design.link2.I)
    # softer everywhere: every frequency drops
    assert np.all(calibrate.frequency_table(tp) < calibrate.frequency_table(base))
    with pytest.raises(ValueError, match="no free parameter"):
        calibrate.apply_values(base, {"k_lock": 1.0})


# -- Chapter 6 numbers of a member ------------------------------------------------------------
def test_member_kappa_points_use_each_case_own_gains(monkeypatch):
    # a 2 x 2 grid instead of the 8 x 8 one: the gains computed once per process are each
    # case's own design (dg.deployment_gains) and the kappa that of the continuous truth loop
    from mmlib.testbed import diagnostics as dg
    monkeypatch.setattr(budget, "_GRID", (0.0, 90.0))
    budget._deployment_gain_cases.cache_clear()
    try:
        tp = TruthParameters.calibrated()
        a = budget.member_kappa_points(tp)
        assert len(a) > 0 and set(a.method) == {"pped", "im"}
        for r in a.itertuples():
            g = dg.deployment_gains(r.method, r.laura2_deg, r.theta_s1_deg, r.theta_s2_deg)
            k, _ = dg.first_mode_kappa(r.laura2_deg, r.theta_s1_deg, r.theta_s2_deg, g.P, g.D,
                                       params=tp)
            assert r.kappa_per_s == pytest.approx(k, rel=1e-12)
    finally:
        budget._deployment_gain_cases.cache_clear()


# -- the joint identification -----------------------------------------------------------------
def _band(rows):
    res = {f"residual_{c}_mode{m}_pct": 0.0 for c in ("I", "II", "III", "IV") for m in (1, 2)}
    out = []
    for r in rows:
        d = dict(calibration=r[0], adopted=r[0] == "A", family="wider",
                 table_2_5_rms_pct=r[1], table_2_5_max_pct=2 * r[1],
                 table_2_5_n_within_rounding=r[2], plausible=r[3], out_of_range="" if r[3]
                 else "k (plausible >= 1)", im_peak_m15_per_s=r[4], im_peak_60_per_s=r[5],
                 **res)
        d["residual_I_mode1_pct"] = r[1]
        out.append(d)
    return pd.DataFrame(out)


def test_joint_identification_applies_the_adoption_rule():
    from mmlib.results import testbed_budget as tb

    lab = thesis.CH6_IM_KAPPA
    ok = (lab[-15.0][0], lab[60.0][0])
    band = _band([("A", 0.4, 5, False, 0.69, 0.74),  # best fit, implausible
                  ("B", 0.6, 4, True, 0.71, 0.76),  # plausible: Chapter 2's choice
                  ("C", 0.61, 4, True, *ok),  # 0.01 % from B: Table 2.5 cannot tell
                  ("D", 5.0, 1, False, *ok)])
    j = tb.joint_identification(band)
    assert j["chapter_2_choice"] == "B"
    assert j["im_peaks"] == ["C", "D"] and j["both"] == [] and j["table_2_5"] == []
    assert j["tied"] == ["B", "C"]  # residuals within RESIDUAL_TOLERANCE: Chapter 6 may choose
    c = tb.joint_identification_claim(band)
    assert c["verdict"] == "finding" and int(c["reproduced"]) == 0  # a count of members
    assert "disagree" in c["note"] and "a Chapter 6 number may choose" in c["note"]
    # a plausible member inside every rounding interval and within 10 % of both peaks
    band = _band([("A", 0.4, 5, False, 0.69, 0.74),
                  ("E", 0.3, 8, True, 1.05 * ok[0], 0.95 * ok[1])])
    j = tb.joint_identification(band)
    assert j["both"] == ["E"] and j["chapter_2_choice"] == "E"
    assert tb.joint_identification_claim(band)["reproduced"] == 1.0
    # 11 % off at one angle is outside the stated uncertainty
    band = _band([("E", 0.3, 8, True, 1.11 * ok[0], ok[1])])
    assert tb.joint_identification(band)["both"] == []
