"""Values printed in the thesis, typed once, each with its source.

These are the *reference* numbers the compendium compares against; nothing in
:mod:`mmlib` computes with them except the test bed's calibration to Table 2.5
(:mod:`mmlib.testbed.calibrate`).  Keep one entry per printed number, in the
thesis's own units and typed with the printed digits: the scorecard reads the
rounding interval from them (:func:`mmlib.results.scorecard.printed_resolution`).

References
----------
C. J. Van Vliet (1997), the tables and equations named in each constant.
"""

from __future__ import annotations

__all__ = [
    "TABLE_2_5_AVG_HZ",
    "TABLE_2_5_GAUGES_HZ",
    "TABLE_2_6",
    "TABLE_2_6_TEXT",
    "TABLE_3_1",
    "TABLE_6_2",
    "EQ_3_25",
    "EQ_6_1_6_2",
    "EQ_6_3_6_4",
    "CONDITION_NUMBERS",
    "APPENDIX_C",
    "IMPACT_CONFIGS",
    "FIGURE_2_9",
    "IMPACT_ZETA_BOUNDS",
    "MODEL_ERROR_BOUND_PCT",
    "VS_R2",
    "VS_MODE_SHAPE_ERROR",
    "OLS_KAPPA",
    "OLS_R2",
    "OLS_MODE_SHAPE_ERROR_MAX",
    "OLS_FREQ_CHANGE_MAX_PCT",
    "FIGURE_6_6_MAX_CHANGE_PCT",
    "CH6_KAPPA_RANGE",
    "CH6_IM_KAPPA",
    "CH6_R2_IM_RANGE",
    "CH6_R2_PPED_MAX",
]

#: Impact-test configurations of §2.4.1: name -> (theta_L2, theta_S1) in degrees.
IMPACT_CONFIGS = {"I": (0.0, 0.0), "II": (0.0, 180.0), "III": (45.0, 0.0), "IV": (45.0, 180.0)}

#: Table 2.5, per gauge: config -> ((mode 1 at S1..S4), (mode 2 at S1..S4)) in Hz.
TABLE_2_5_GAUGES_HZ = {
    "I": ((0.43, 0.43, 0.43, 0.43), (3.12, 3.12, 3.12, 3.12)),
    "II": ((0.50, 0.50, 0.50, 0.50), (3.50, 3.51, 3.50, 3.50)),
    "III": ((0.45, 0.45, 0.45, 0.45), (2.55, 2.55, 2.55, 2.55)),
    "IV": ((0.53, 0.53, 0.52, 0.52), (2.82, 2.81, 2.82, 2.82)),
}

#: Table 2.5, "avg" rows: config -> (mode 1, mode 2) in Hz.
TABLE_2_5_AVG_HZ = {"I": (0.43, 3.12), "II": (0.50, 3.50), "III": (0.45, 2.55), "IV": (0.52, 2.82)}

#: Table 2.6: (config, mode) -> dict of printed frequencies (Hz) and errors (%).
TABLE_2_6 = {
    ("I", 1): dict(meas=0.43, rigid=0.47, rigid_err=8.4, compliant=0.46, compliant_err=6.3),
    ("II", 1): dict(meas=0.50, rigid=0.55, rigid_err=9.0, compliant=0.53, compliant_err=6.6),
    ("III", 1): dict(meas=0.45, rigid=0.49, rigid_err=9.3, compliant=0.48, compliant_err=7.1),
    ("IV", 1): dict(meas=0.52, rigid=0.58, rigid_err=11.3, compliant=0.57, compliant_err=8.8),
    ("I", 2): dict(meas=3.12, rigid=3.57, rigid_err=14.5, compliant=3.39, compliant_err=8.6),
    ("II", 2): dict(meas=3.50, rigid=4.01, rigid_err=16.1, compliant=3.82, compliant_err=9.2),
    ("III", 2): dict(meas=2.55, rigid=2.84, rigid_err=11.5, compliant=2.70, compliant_err=5.6),
    ("IV", 2): dict(meas=2.82, rigid=3.23, rigid_err=14.6, compliant=3.04, compliant_err=7.7),
}

#: §2.4.4 text: largest and average compliant-model errors (%), mode 1 and 2.
TABLE_2_6_TEXT = dict(max_err_mode1=8.8, max_err_mode2=9.2, avg_err_mode1=7.2, avg_err_mode2=7.8)

#: Table 3.1: (laura2_deg, mode, model) -> (freq_hz, x_S0, y_S0, theta_S0).
TABLE_3_1 = {
    (-15, 1, "complete"): (0.7073, -0.0516, 0.7142, 0.6981),
    (-15, 1, "reduced"): (0.7073, -0.0516, 0.7142, 0.6981),
    (-15, 2, "complete"): (3.8734, -0.0673, 0.1782, 0.9817),
    (-15, 2, "reduced"): (3.8912, -0.0671, 0.1774, 0.9818),
    (60, 1, "complete"): (0.7744, 0.1794, 0.6519, 0.7368),
    (60, 1, "reduced"): (0.7744, 0.1794, 0.6519, 0.7368),
    (60, 2, "complete"): (3.1197, -0.2353, 0.2651, 0.9351),
    (60, 2, "reduced"): (3.1239, -0.2350, 0.2648, 0.9352),
}

#: Table 6.2: laura2_deg -> (x_S0 m, y_S0 m, theta_S0 rad), first mode, SARA locked straight.
TABLE_6_2 = {-15: (-0.049, 0.701, 0.711), 60: (0.167, 0.640, 0.750)}

#: eq. 3.25: LAURA link tip stiffness (N/m, N/rad, Nm/rad).
EQ_3_25 = dict(k_xx=4.448e7, k_yy=7.175e3, k_ytheta=-1.794e3, k_thetatheta=5.979e2)

#: eq. 6.1-6.2: reduced LAURA stiffness at the SARA base, laura2_deg -> entries.
EQ_6_1_6_2 = {
    -15: dict(k_xx=1.648e5, k_xy=2.148e4, k_xtheta=-9.960e3, k_yy=3.296e3, k_ytheta=-1.701e3,
              k_thetatheta=1.001e3),
    60: dict(k_xx=8.826e3, k_xy=-4.680e3, k_xtheta=2.077e3, k_yy=3.316e3, k_ytheta=-1.711e3,
             k_thetatheta=1.006e3),
}

#: eq. 6.3-6.4: diagonalised translational stiffness (N/m), laura2_deg -> (khat_1, khat_2).
EQ_6_3_6_4 = {-15: (22550.0, 498.0), 60: (7737.0, 658.0)}

#: §6.2.1: condition numbers of K_hat, laura2_deg -> value.
CONDITION_NUMBERS = {-15: 45.3, 60: 11.8, 0: 46320.0}

#: Appendix C (§C.2.1-C.2.2): maximum fractional errors of the Guyan-reduced
#: frequencies (%), and the range of second-mode errors at theta_L2 = 0.
APPENDIX_C = dict(
    mode1_max_err_pct={0: 0.04, 45: 0.02},
    mode2_max_err_pct={45: 0.16},
    mode2_err_range_pct_at_0=(14.0, 23.0),
)

#: §2.4.2 and Figure 2.9: the sample eq. 2.5 fit (configuration IV, gauge S3): r2 and the
#: two frequencies (Hz).
FIGURE_2_9 = dict(config="IV", gauge="S3", r2=0.985, mode1_hz=0.52, mode2_hz=2.82)

#: §2.4.2: damping ratios of the impact fits "less than 0.06 for the first mode and 0.01 for
#: the second" (upper bounds).
IMPACT_ZETA_BOUNDS = (0.06, 0.01)

#: Chapter 7 (and §2.4.4): "the average frequency errors for the first two modes ... were
#: under 8%" (upper bound, %).
MODEL_ERROR_BOUND_PCT = 8.0

#: §5.1.3: r2 of the maps over VS1-VS4: ADM against IM from 0.75 to 0.98; CM peak r2 against
#: P-PED_B 0.66 and against P-PED_A 0.23 (both at VS2).
VS_R2 = dict(adm_im_min=0.75, adm_im_max=0.98, cm_pped_b_peak=0.66, cm_pped_a_peak=0.23)

#: §5.1.3, Figure 5.6: mode-shape error under IM: "less than 0.011 for VS1 and VS3" (bounds)
#: and peaks of 0.052 (VS2) and 0.018 (VS4).
VS_MODE_SHAPE_ERROR = dict(bound=0.011, bound_systems=("VS1", "VS3"),
                           peaks={"VS2": 0.052, "VS4": 0.018})

#: §5.2.2: OLS kappa (1/s), method -> (peak, mean): P-PED_A 1.08 / 0.40, P-PED_B 1.17 / 0.41,
#: IM 0.87 / 0.46.
OLS_KAPPA = {"pped_a": (1.08, 0.40), "pped_b": (1.17, 0.41), "im": (0.87, 0.46)}

#: §5.2.3: OLS r2 against IM: MIM 0.61, ADM 0.44; CM "a maximum r2 of only 0.02".
OLS_R2 = dict(mim_im=0.61, adm_im=0.44, cm_max=0.02)

#: §5.2.3, Figure 5.16: maximum OLS mode-shape error under IM.
OLS_MODE_SHAPE_ERROR_MAX = 0.016

#: §6.2.2 (about §5.2.2): the OLS dominant frequency changed "as much as 15%" under IM (%).
OLS_FREQ_CHANGE_MAX_PCT = 15.0

#: §6.2.2, Figure 6.6: "the change in omega_e for the LAURA-SARA manipulator is less than
#: 5%" (upper bound, %).
FIGURE_6_6_MAX_CHANGE_PCT = 5.0

#: §6.2: measured kappa "ranged from a low of 0.04 1/s to a high of 1.23 1/s".
CH6_KAPPA_RANGE = (0.04, 1.23)

#: §6.2.2: measured IM kappa (1/s), laura2_deg -> (peak, mean).
CH6_IM_KAPPA = {-15.0: (1.16, 0.43), 60.0: (1.23, 0.37)}

#: §6.3.2, Figure 6.10: r2 of ADM and MIM against the measured IM kappa "ranging from 0.77 to
#: 0.90".
CH6_R2_IM_RANGE = (0.77, 0.90)

#: §6.3.2: "a peak r2 of only 0.07" of any map against P-PED (upper bound).
CH6_R2_PPED_MAX = 0.07

#: Table 2.1: SARA maximum joint torques (Nm), S1 (T-3910), S2 and S3 (T-2171).
SARA_MAX_TORQUE_NM = (1.36, 0.85, 0.85)

#: §6.1: the LAURA deployment ends at -2 s and the switch to the damping gains is at 0 s.
DEPLOY_HOLD_S = (-2.0, 0.0)
