"""The thesis's printed numbers, reproduced within stated tolerances.

These tolerances are this file's own, set independently of the scorecard's
policy (:mod:`mmlib.results.scorecard`), so that a change of the policy cannot
hide a change of the numbers.  Tolerances: Table 2.6 1.5 %; Table 3.1 frequencies 0.6 %, mode shapes 0.002;
eq. 6.1-6.4 0.3 %; condition numbers 1 %; Appendix C second-mode errors of
14-23 % at theta_L2 = 0 and small elsewhere.  Two printed values are treated
as misprints, each with its own independent check.
"""

import numpy as np
import pandas as pd
import pytest

from mmlib import paths, thesis
from mmlib.results import appc, ch2, ch3, ch6, scorecard
from mmlib.testing import assert_abs_close, assert_rel_close


@pytest.fixture(scope="module")
def t26():
    return ch2.table_2_6().set_index(["config", "mode"])


@pytest.mark.parametrize("key", list(thesis.TABLE_2_6))
def test_table_2_6(t26, key):
    ref = thesis.TABLE_2_6[key]
    row = t26.loc[key]
    assert_rel_close(row.compliant_hz, ref["compliant"], 0.015, f"Table 2.6 {key} compliant")
    if key == ("II", 2):
        # printed 4.01 Hz; the printed 16.1 % error over 3.50 Hz implies 4.06-4.07 Hz
        lo = ref["meas"] * (1 + (ref["rigid_err"] - 0.05) / 100)
        hi = ref["meas"] * (1 + (ref["rigid_err"] + 0.05) / 100)
        assert lo * 0.995 <= row.rigid_hz <= hi * 1.005
        assert abs(row.rigid_hz / ref["rigid"] - 1) > 0.01  # and so not the printed value
    else:
        assert_rel_close(row.rigid_hz, ref["rigid"], 0.015, f"Table 2.6 {key} rigid")


def test_table_2_6_error_statements(t26):
    # section 2.4.4: compliant model over-estimates everywhere
    assert (t26.compliant_error_vs_thesis_pct > 0).all() and (t26.rigid_error_vs_thesis_pct > 0).all()


@pytest.mark.parametrize("key", list(thesis.TABLE_3_1))
def test_table_3_1(key):
    t = ch3.table_3_1().set_index(["laura2_deg", "mode", "model"])
    ref = thesis.TABLE_3_1[key]
    row = t.loc[key]
    assert_rel_close(row.freq_hz, ref[0], 0.006, f"Table 3.1 {key} freq")
    shape = np.array([row.x_S0, row.y_S0, row.theta_S0])
    expect = np.array(ref[1:])
    if key[:2] == (-15, 2):
        expect[0] = -expect[0]  # sign misprint of x_S0, see test below
    assert_abs_close(shape, expect, 0.002, f"Table 3.1 {key} shape")


def test_table_3_1_sign_misprint_evidence():
    # With the thesis's own K_b (eq. 6.1) the printed reduced modes 1 and 2 at -15 deg
    # must be K-orthogonal; as printed they are not, with x_S0 of mode 2 flipped they are.
    k = thesis.EQ_6_1_6_2[-15]
    K = np.array([[k["k_xx"], k["k_xy"], k["k_xtheta"]], [k["k_xy"], k["k_yy"], k["k_ytheta"]],
                  [k["k_xtheta"], k["k_ytheta"], k["k_thetatheta"]]])
    p1 = np.array(thesis.TABLE_3_1[(-15, 1, "reduced")][1:])
    p2 = np.array(thesis.TABLE_3_1[(-15, 2, "reduced")][1:])
    cos = lambda a, b: a @ K @ b / np.sqrt((a @ K @ a) * (b @ K @ b))
    flipped = p2 * [-1, 1, 1]
    assert abs(cos(p1, p2)) > 10 * abs(cos(p1, flipped))
    assert abs(cos(p1, flipped)) < 0.01


def test_table_6_2():
    t = ch6.table_6_2().set_index("laura2_deg")
    for a, ref in thesis.TABLE_6_2.items():
        assert_abs_close(t.loc[a, ["x_S0", "y_S0", "theta_S0"]].to_numpy(float), ref, 0.002,
                         f"Table 6.2 {a}")


def test_eq_6_1_to_6_4_and_condition_numbers():
    t = ch6.stiffness_6_1_to_6_4().set_index("laura2_deg")
    for a, ref in thesis.EQ_6_1_6_2.items():
        for c, v in ref.items():
            assert_rel_close(t.loc[a, c], v, 0.003, f"K_b {c} at {a} deg")
    for a, (k1, k2) in thesis.EQ_6_3_6_4.items():
        assert_rel_close(t.loc[a, ["khat_1", "khat_2"]].to_numpy(float), [k1, k2], 0.003,
                         f"K_hat at {a} deg")
    for a, ref in thesis.CONDITION_NUMBERS.items():
        assert_rel_close(t.loc[a, "condition_number"], ref, 0.01, f"condition at {a} deg")


def test_appendix_c_error_ranges():
    t = appc.appendix_c()
    e2_0 = 100 * t[(t.laura2_deg == 0) & (t["mode"] == 2)].rel_error
    assert 13.0 <= e2_0.min() and e2_0.max() <= 24.0          # "between 14% and 23%"
    e2_45 = 100 * t[(t.laura2_deg == 45) & (t["mode"] == 2)].rel_error
    assert e2_45.max() < 0.3                                    # "only 0.16%"
    e1 = 100 * t[t["mode"] == 1].rel_error
    assert e1.max() < 0.1 and (t.rel_error >= -1e-12).all()     # tiny over-estimates


def test_appendix_c_sweep_error_peaks_at_zero():
    s = appc.appendix_c_sweep()
    i = int(np.argmax(s.rel_error.to_numpy()))
    assert s.laura2_deg.iloc[i] == 0.0
    assert s[s.laura2_deg.abs() >= 30].rel_error.max() < 0.01


def test_scorecard_all_reproduced_or_explained():
    # The committed scorecard: `make check` rebuilds it and compares it with this file
    # (text columns exact), so these assertions hold of the regenerated one too.
    sc = pd.read_csv(paths.DATA_DERIVED / "scorecard.csv")
    assert list(sc.columns) == ["claim", "source", "unit", "thesis", "reproduced", "rel_diff",
                                "verdict", "note", "claim_key"]
    assert set(sc.verdict) <= set(scorecard.VERDICTS)
    # Findings that differ from the thesis, each explained in a notebook; a change that makes
    # another claim differ (or one of these agree) must be looked at, so the list is exact.
    known = {
        # notebook 04 / 05: the dominant frequency changes far more under IM than printed
        "max |change of dominant frequency| with IM gains, theta_L2 = -15 deg (frac_change)",
        "max |change of dominant frequency| with IM gains, theta_L2 = -15 deg (frac_change_pd)",
        "max |change of dominant frequency| with IM gains, theta_L2 = 60 deg (frac_change)",
        "max |change of dominant frequency| with IM gains, theta_L2 = 60 deg (frac_change_pd)",
        "OLS: change of the dominant frequency under IM, as much as",
        # notebook 05: full and diagonal IM are not 'very similar' on OLS
        "OLS: full and diagonal IM results 'very similar' (mean kappa ratio)",
        # notebook 05: VS mode-shape errors depend on the unstated Figure 5.1 geometry
        "VS1: mode-shape error below 0.011",
        "VS2: peak mode-shape error",
        # notebook 05: P-PED_A peak on OLS 13 % above the printed 1.08 1/s
        "OLS pped_a: peak kappa (full matrices)",
        # notebook 06, "Why Chapter 6 differs" (design model): no reading of Figure 6.6 gives the thesis's
        # pattern, and the share m_a of the first mode's modal mass that SARA carries is as large on
        # LAURA-SARA as on OLS
        "some reading of Figure 6.6 gives OLS 'as much as 15 %' and LAURA-SARA 'less than 5 %' "
        "(readings that do)",
        "the dominant frequency of LAURA-SARA changes less than OLS's because of the extra "
        "structural mass (ratio of the absorber splits sqrt(m_a)/2)",
        # notebook 08: after a free release the best mean IM kappa is at zeta 0.3-0.5, not at the
        # sweep's smallest zeta (eq. 3.30's expectation holds for a base held in oscillation)
        "§5.1.2: 'the best damping is expected as zeta -> 0' (the best mean IM kappa of the "
        "sweep at its smallest zeta, every system)",
    }
    assert set(sc.loc[sc.verdict == "differs", "claim"]) == known
    # The design model's prediction beside the laboratory's Chapter 6 numbers (not a
    # reproduction of the thesis's computation): peaks agree, means higher, the maps explain
    # its own IM surfaces no better than the records' (exact list, as above).
    laboratory = {
        "predicted IM mean kappa, theta_L2 = -15 deg",
        "predicted IM mean kappa, theta_L2 = 60 deg",
        "predicted IM surfaces for the two LAURA angles nearly identical (r2)",
        "predicted r2 of ADM and MIM against IM: lowest",
        "predicted r2 of ADM and MIM against IM: highest",
        # notebook 06: on the design model the undecoupled gains are better at -15 deg
        "§6.2.1: gains from K_b without decoupling the base translations worse than the "
        "decoupled ones (predicted mean kappa undecoupled / decoupled, the larger of the two "
        "LAURA angles)",
    }
    assert set(sc.loc[sc.verdict == "model vs laboratory differs", "claim"]) == laboratory
    # a printed table is one claim of its entries
    for table, n in (("Table 2.6", 16), ("Table 3.1", 32), ("Table 6.2", 6)):
        assert (sc.claim_key == table).sum() == n == (sc.source == table).sum(), table
    # Measured on the synthetic records of the virtual test bed: differences from the
    # laboratory's numbers, each explained in a notebook (exact list, as above).
    test_bed = {
        # notebook 02: the synthetic gauges are cleaner than the laboratory's (r2 ~0.997)
        "r2 of the eq. 2.5 fit, Figure 2.9 (IV, S3)",
        "median r2 of the eq. 2.5 fits, all configurations and gauges",
        # notebook 06: the test bed's IM peaks are lower, its surfaces differ more between the
        # LAURA angles, and the maps explain less of them than the thesis's experiments
        "kappa range: highest measured",
        "IM peak kappa, theta_L2 = -15 deg",
        "IM peak kappa, theta_L2 = 60 deg",
        "IM mean kappa, theta_L2 = -15 deg",
        "IM surfaces for the two LAURA angles nearly identical (r2 between them)",
        "r2 of ADM and MIM against IM: lowest",
        "r2 of ADM and MIM against IM: highest",
        # the bound 'a peak r2 of only 0.07' against the test bed's P-PED records
        "r2 of any map against P-PED at most 0.07",
        # the test bed, judged at each LAURA angle (one stability reading: marginal is not
        # unstable): full IM is stable on everything modelled; full P-PED is unstable at -15 deg
        # only, runs (marginally) at most configurations and damps better than diagonal there;
        # the undecoupled gains are worse at one angle only (notebook 06, parts 5 and 7)
        "Chapter 7: SARA was unstable with the full matrices of both methods",
        "§6.2.1: SARA stable with the full P-PED matrices 'in a few configurations' (share of "
        "the grid with a full P-PED record, whose discrete loop is not unstable; the larger of "
        "the two LAURA angles)",
        "§6.2.1: SARA unstable with the full P-PED matrices (share of the 45 deg grid where the "
        "test bed's discrete loop is unstable, the smaller of the two LAURA angles)",
        "§6.2.1: gains from K_b without decoupling the base translations worse than the "
        "decoupled ones (mean kappa undecoupled / decoupled, same configurations, the larger of "
        "the two LAURA angles)",
        "§6.2.1: where SARA was stable with the full P-PED matrices, damping worse than with the "
        "diagonal ones (mean kappa full / diagonal, the larger of the two LAURA angles)",
        "§6.2.1: where stable, damping with the full P-PED matrices worse than with the "
        "diagonal ones (share of those configurations where full kappa < diagonal kappa, the "
        "smaller of the two LAURA angles)",
        "§6.2.2: SARA unstable with the full IM matrices of eq. 3.32 (share of the 45 deg grid "
        "where the discrete loop is unstable, the smaller of the two LAURA angles)",
        "IM peak kappa of the test bed's continuous truth poles, theta_L2 = -15 deg",
        "IM peak kappa of the test bed's continuous truth poles, theta_L2 = 60 deg",
        "spread of the IM peak kappa over the calibrations that fit Table 2.5 within 2 %, "
        "theta_L2 = -15 deg (max / min)",
        "spread of the IM peak kappa over the calibrations that fit Table 2.5 within 2 %, "
        "theta_L2 = 60 deg (max / min)",
    }
    assert set(sc.loc[sc.verdict == "test bed differs", "claim"]) == test_bed
    # Agreement by construction: the Table 2.5 / Figure 2.9 fits of records from a test bed
    # calibrated to Table 2.5, eq. 5.2 evaluated by the code that implements it, and the
    # kappa floor the test bed's damping was calibrated to (exact list of sources).
    bc = sc[sc.verdict == "by construction"]
    assert sorted(bc.source.value_counts().items()) == sorted([
        ("eq. 5.2", 8), ("§2.4.2", 2), ("§6.2", 1), ("Table 2.5", 8)])
    # every claim whose note says it was measured on synthetic records is marked as such
    synthetic = sc[sc.note.fillna("").str.contains("synthetic|virtual test bed")]
    assert len(synthetic) >= 20
    assert not synthetic.verdict.isin(["reproduced", "differs"]).any()
    # Table 2.6 II mode 2 rigid; x_S0 of Table 3.1 mode 2 at -15 deg (complete and reduced);
    # the signs of eq. B.2
    assert sorted(sc.loc[sc.verdict == "thesis misprint", "source"]) == [
        "Table 2.6", "Table 3.1", "Table 3.1", "eq. B.2"]
    # the repeated-pole optimum of Appendix B does not extend to m_r > 4 m_b
    assert list(sc.loc[sc.verdict == "thesis error", "source"]) == ["App. B.1/B.3"]
