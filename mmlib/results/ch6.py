"""Chapter 6 tables: the SARA base stiffness, the IM frequency change, and the experiments.

κ is measured on the deployment records in ``data/raw/deployment`` (read through
:mod:`mmlib.data`; these records come from the virtual test bed, see their
sidecars) with :func:`mmlib.experiment.kappa_table`; the prediction maps come
from the design model (:func:`mmlib.recipes.laura_sara_grid`).

Registered tables
-----------------
``table_6_2``, ``stiffness_6_1_to_6_4``
    The first mode at the SARA base (Table 6.2); eq. 6.1-6.4 and the condition
    numbers of §6.2.1.
``dominant_mode_change``
    Figure 6.6: the dominant frequency and mode shape with diagonal IM gains
    against SARA locked, 45 deg grid.
``fig_6_4_6_5``, ``fig_6_7_to_6_9``, ``fig_6_10``
    Measured κ per record (with the share of saturated samples); the normalised
    maps on the 15 deg grid; r2 of each map against each method's measured κ.
``fig_6_6_readings``, ``fig_6_6_absorber``
    Why Figure 6.6 differs: every reading of the frequency change the text
    allows, and the share of the first mode's modal mass SARA carries.
``ch6_predicted``, ``ch6_surface_comparison``, ``truncated_centre``
    The design model's prediction of the experiments, and the §6.2.2 / §6.3.2
    numbers on it beside the records' and the thesis's; the central region.

Scorecard groups ``ch6.stiffness``, ``ch6.figure_6_6``, ``ch6.experiments`` and
``ch6.predicted``; the test-bed diagnostics are in
:mod:`mmlib.results.testbed_budget` (``testbed.full_matrices``, ``testbed.budget``).

References
----------
Van Vliet (1997), Chapter 6 (§6.2.1-6.3.2, eq. 6.1-6.4, Table 6.2, Figures 6.4-6.10).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import grids, thesis
from ..stats import r2
from ..studies import chapter5, chapter6 as s6
from ..studies.chapter6 import (EXPERIMENT_GRID_DEG, LAURA2_DEG, MAP_GRID_DEG, PREDICTED_RELEASE,
                                STIFF_REFERENCE, TRUNCATION, TRUNCATION_SENSITIVITY,
                                all_measured_kappa, angles_text, judged, map_grid,
                                measured_kappa, per_angle, surface_claims, truncation_column)
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["EXPERIMENT_GRID_DEG", "LAURA2_DEG", "MAP_GRID_DEG", "measured_kappa",
           "all_measured_kappa", "OTHER_SERIES", "pped_other_experiments",
           "other_experiment_claims", "map_grid",
           "table_6_2", "stiffness_6_1_to_6_4", "dominant_mode_change", "fig_6_4_6_5",
           "fig_6_7_to_6_9", "fig_6_10", "fig_6_6_readings", "fig_6_6_absorber",
           "fig_6_6_cases", "ch6_predicted", "ch6_surface_comparison", "surface_claims",
           "truncated_centre", "TRUNCATION", "TRUNCATION_SENSITIVITY", "STIFF_REFERENCE",
           "PREDICTED_RELEASE", "judged", "figure_6_3_examples"]


@register("table_6_2", description="Table 6.2: first mode shape at the SARA base, SARA "
          "locked straight out")
def table_6_2() -> pd.DataFrame:
    """Table 6.2: first mode, full manipulator with SARA locked at zero."""
    return s6.first_mode_at_sara_base()


@register("stiffness_6_1_to_6_4", description="eq. 6.1-6.4: Guyan-reduced LAURA stiffness "
          "at the SARA base, decoupled translational stiffness, condition number")
def stiffness_6_1_to_6_4() -> pd.DataFrame:
    """eq. 6.1-6.4 (units N/m, N/rad, Nm/rad; compliant joints, LAURA + SARA base)."""
    return s6.base_stiffness().copy()


@register("dominant_mode_change", description="Figure 6.6: dominant frequency and mode-shape "
          "change with diagonal IM gains vs SARA locked (45 deg grid)")
def dominant_mode_change() -> pd.DataFrame:
    """Columns ``laura2_deg, theta_s1_deg, theta_s2_deg, omega_locked, omega_gains`` (rad/s),
    ``frac_change`` (P as joint springs), ``frac_change_pd`` (|s| of the first-mode closed-loop
    pole with P and D), ``shape_error`` (sine of the angle, all elastic coordinates),
    ``kappa_eig`` (1/s).  NaN where eq. 3.37 has no real solution."""
    return s6.im_mode_change().copy()


@register("fig_6_4_6_5", description="Figures 6.4-6.5: measured kappa over the 45 deg grid, "
          "P-PED and IM, both LAURA angles (from the deployment records)")
def fig_6_4_6_5() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method, kappa_per_s, kappa_stderr, fit_r2, flag``,
    and beside each κ the share of samples with a SARA torque at its Table 2.1 limit
    (``sat_before_S1_share`` in the stiff-PD hold, ``sat_after_share`` after the switch) and
    ``saturated`` (a saturated decay is not the linear κ the maps predict,
    :func:`mmlib.experiment.saturation_share`)."""
    d = measured_kappa()
    return d[["laura2_deg", "theta_s1_deg", "theta_s2_deg", "method", "kappa_per_s",
              "kappa_stderr", "fit_r2", "flag", "sat_before_S1_share", "sat_after_share",
              "saturated"]].copy()


@register("fig_6_7_to_6_9", description="Figures 6.7-6.9: normalised CM, ADM, MIM of LAURA-SARA, "
          "15 deg grid, both LAURA angles")
def fig_6_7_to_6_9() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, map, value``."""
    return map_grid().copy()


@register("fig_6_10", description="Figure 6.10: r2 of each map against each method's measured "
          "kappa, both LAURA angles")
def fig_6_10() -> pd.DataFrame:
    """``laura2_deg, map, method``, ``r2`` over the records that judge claims (accepted fit, not
    saturated: :func:`mmlib.studies.chapter6.judged`) and their number ``n``,
    ``n_saturated`` (accepted records left out as saturated) and ``r2_with_saturated`` (over
    every accepted record, the saturated limit cycles included)."""
    k = measured_kappa()
    k = k[k.flag == "ok"]
    m = map_grid()
    keys = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    rows = []
    for a in LAURA2_DEG:
        for meth in ("pped", "im"):
            ks = k[(k.laura2_deg == a) & (k.method == meth)]
            for mp in ("cm", "adm", "mim"):
                mm = m[(m.laura2_deg == a) & (m["map"] == mp)]
                j = judged(ks).merge(mm, on=keys)
                ja = ks.merge(mm, on=keys)
                rows.append(dict(laura2_deg=a, map=mp, method=meth,
                                 r2=r2(j.value, j.kappa_per_s), n=len(j),
                                 n_saturated=int(ks.saturated.sum()),
                                 r2_with_saturated=r2(ja.value, ja.kappa_per_s)))
    return pd.DataFrame(rows)


def figure_6_3_examples() -> pd.DataFrame:
    """The three records of Figure 6.3 ("low to high damping"), picked by a stated rule.

    Among the grid records that judge claims (accepted fit, not saturated:
    :func:`mmlib.studies.chapter6.judged`), the lowest, the median (lower middle) and the
    highest κ; a saturated record's decay is a torque-limited limit cycle, not the damping
    the figure illustrates.  Columns as :func:`measured_kappa`, with ``example`` (``low``,
    ``median``, ``high``).
    """
    ok = judged(measured_kappa()).sort_values("kappa_per_s", kind="stable")
    picks = ok.iloc[[0, (len(ok) - 1) // 2, len(ok) - 1]].copy()
    picks.insert(0, "example", ["low", "median", "high"])
    return picks.reset_index(drop=True)


@claims_group("ch6.stiffness")
def stiffness_claims() -> list[dict]:
    """Scorecard rows of Table 6.2, eq. 6.1-6.4 and the condition numbers of §6.2.1."""
    out = []
    t62 = table_6_2().set_index("laura2_deg")
    for a, ref in thesis.TABLE_6_2.items():
        for j, (c, u) in enumerate((("x_S0", "m"), ("y_S0", "m"), ("theta_S0", "rad"))):
            out.append(claim(f"Table 6.2 {a} deg {c}", "Table 6.2", u, ref[j],
                             float(t62.loc[a, c]), quantity="mode_shape",
                             note="printed to 3 decimals", key="Table 6.2"))
    st = s6.base_stiffness().set_index("laura2_deg")
    units = dict(k_xx="N/m", k_xy="N/m", k_xtheta="N/rad", k_yy="N/m", k_ytheta="N/rad",
                 k_thetatheta="Nm/rad")
    for a, ref in thesis.EQ_6_1_6_2.items():
        eq = "eq. 6.1" if a == -15 else "eq. 6.2"
        for c, v in ref.items():
            out.append(claim(f"{eq} K_b {c} ({a} deg)", eq, units[c], v, float(st.loc[a, c]),
                             quantity="stiffness", key=eq))
    for a, (k1, k2) in thesis.EQ_6_3_6_4.items():
        eq = "eq. 6.3" if a == -15 else "eq. 6.4"
        out.append(claim(f"{eq} khat_1 ({a} deg)", eq, "N/m", k1, float(st.loc[a, "khat_1"]),
                         quantity="stiffness", key=eq))
        out.append(claim(f"{eq} khat_2 ({a} deg)", eq, "N/m", k2, float(st.loc[a, "khat_2"]),
                         quantity="stiffness", key=eq))
    for a, ref in thesis.CONDITION_NUMBERS.items():
        out.append(claim(f"condition number of K_hat ({a} deg)", "§6.2.1", "-", ref,
                         float(st.loc[a, "condition_number"]), quantity="stiffness_ratio"))
    return out


def _fig_6_6_cause() -> str:
    """The measured cause of the Figure 6.6 difference, from the ledger and the absorber table."""
    led = fig_6_6_readings()
    ab = fig_6_6_absorber().set_index("manipulator")
    ls = led[["laura_sara_m15_max_change_pct", "laura_sara_60_max_change_pct"]].max(axis=1)
    ols_ma = float(ab.loc["ols", "m_a_max"])
    ls_ma = float(ab.loc["laura_sara", "m_a_max"].max())
    return (f"cause: none of the {len(led)} readings of fig_6_6_readings (reference locked or "
            f"stiff PD, |s|, Im s or springs, by shape or order, 7 % on or off, either root of "
            f"eq. 3.37, 45 or 15 deg grid) gets the larger of the two LAURA-SARA angles below "
            f"{ls.min():.1f} %; the change is "
            f"the tuned-absorber split of the first mode, about sqrt(m_a)/2, and the share m_a of "
            f"its modal mass that SARA carries is as large on LAURA-SARA (up to {ls_ma:.2f}) as on "
            f"OLS ({ols_ma:.2f}), so the 'extra mass in the flexible structure' does not shrink it on "
            f"the design model (fig_6_6_absorber)")


@claims_group("ch6.figure_6_6")
def figure_6_6_claims() -> list[dict]:
    """Scorecard rows: thesis numbers these tables address.

    * Figure 6.6 / §6.2.2: "the change in omega_e for the LAURA-SARA manipulator is less
      than 5 %" -- compared as the largest |frac_change| over the 45 deg grid;
    * whether any reading of the text gives both "as much as 15 %" on OLS and "less
      than 5 %" on LAURA-SARA (``fig_6_6_readings``);
    * "the lesser change ... is likely due to the extra mass in the flexible
      structure": the share of the first mode's modal mass SARA carries (``fig_6_6_absorber``).
    """
    d = s6.im_mode_change()
    cause = _fig_6_6_cause()
    out = []
    for tL2 in LAURA2_DEG:
        for col, how in (("frac_change", "P as joint springs"),
                         ("frac_change_pd", "|s| of the closed-loop first-mode pole, P and D")):
            v = float(100 * d.loc[d.laura2_deg == tL2, col].abs().max())
            out.append(claim(f"max |change of dominant frequency| with IM gains, "
                             f"theta_L2 = {tL2:g} deg ({col})", "§6.2.2, Figure 6.6", "%",
                             thesis.FIGURE_6_6_MAX_CHANGE_PCT, v, kind="bound",
                             note=f"thesis: 'less than 5%' (a bound); {how}; 45 deg grid; "
                             + cause,
                             key=f"max |change of dominant frequency| with IM gains, "
                             f"theta_L2 = {tL2:g} deg: 'less than 5%', both readings"))
    led = fig_6_6_readings()
    n_ok = int(led.thesis_pattern.sum())
    out.append(claim("some reading of Figure 6.6 gives OLS 'as much as 15 %' and LAURA-SARA "
                     "'less than 5 %' (readings that do)", "§6.2.2, Figure 6.6", "-", np.nan,
                     float(n_ok), kind="qualitative", holds=n_ok > 0,
                     note=f"{len(led)} readings; " + cause))
    ab = fig_6_6_absorber().set_index("manipulator")
    ratio = float(ab.loc["laura_sara", "split_max_pct"].max() / ab.loc["ols", "split_max_pct"])
    out.append(claim("the dominant frequency of LAURA-SARA changes less than OLS's because of "
                     "the extra structural mass (ratio of the absorber splits sqrt(m_a)/2)",
                     "§6.2.2", "-", np.nan, ratio, kind="qualitative", holds=ratio <= 0.5,
                     note="largest sqrt(m_a)/2 over the 45 deg grid, LAURA-SARA over OLS; "
                     "'lesser change' (5 % against 15 %) read as at most half", why=""))
    return out


_SYNTH = "measured on the virtual test bed's records (synthetic); "
_BUDGET = ("the loss from the design model to the records is the test bed's: mostly the "
           "calibrated coupler compliances and SARA mass corrections (testbed.budget rows, "
           "testbed_loss_budget)")


def _saturated_note(k: pd.DataFrame) -> str:
    """``"n saturated records left out (-15 deg a, 60 deg b)"`` of the accepted records in ``k``."""
    acc = k[k.flag == "ok"]
    per = {a: int(acc[acc.laura2_deg == a].saturated.sum()) for a in LAURA2_DEG}
    return (f"{sum(per.values())} saturated records left out ("
            + angles_text(per, "{:.0f}") + f"; a SARA torque at its Table 2.1 limit in more "
            f"than {100 * s6.SATURATED_SHARE:g} % of the samples after the switch)")


def _predicted_claims() -> dict:
    """``surface_claims`` of the design-model prediction (first-mode poles)."""
    return surface_claims(s6.predicted(), "kappa_per_s")


@claims_group("ch6.experiments", evidence="test bed")
def experiment_claims() -> list[dict]:
    """The numbers and statements of §6.2-6.3 on the recorded data.

    Each note names the measured cause where the records differ: the design
    model's prediction of the same number (``ch6_predicted``), the share of
    saturated records, or the test bed's loss budget (``testbed.budget``).
    """
    k = measured_kappa()
    acc = k[k.flag == "ok"]
    ok = judged(k)
    sat = _saturated_note(k)
    pr = _predicted_claims()
    lo, hi = thesis.CH6_KAPPA_RANGE
    pk_pred = max(pr["peak"][(a, "im")] for a in LAURA2_DEG)
    out = [
        claim("kappa range: lowest measured", "§6.2", "1/s", lo, float(ok.kappa_per_s.min()),
              quantity="kappa", evidence="by construction",
              note=_SYNTH + "the test bed's structural damping was calibrated "
              f"to about 0.04 1/s with SARA locked; {sat}; with them the lowest is "
              f"{acc.kappa_per_s.min():.3f} 1/s"),
        claim("kappa range: highest measured", "§6.2", "1/s", hi, float(ok.kappa_per_s.max()),
              quantity="kappa", note=_SYNTH + f"cause: the design model predicts {pk_pred:.2f} "
              f"(ch6_predicted, IM); {sat}; " + _BUDGET),
    ]
    im = ok[ok.method == "im"]
    sat_im = _saturated_note(k[k.method == "im"])
    for a, (pk, mn) in thesis.CH6_IM_KAPPA.items():
        s = im[im.laura2_deg == a].kappa_per_s
        pp, pm = pr["peak"][(a, "im")], pr["mean"][(a, "im")]
        out.append(claim(f"IM peak kappa, theta_L2 = {a:g} deg", "§6.2.2", "1/s", pk,
                         float(s.max()), quantity="kappa",
                         note=_SYNTH + f"cause: the design model predicts {pp:.2f} "
                         f"(ch6_predicted); {sat_im}; " + _BUDGET))
        out.append(claim(f"IM mean kappa, theta_L2 = {a:g} deg", "§6.2.2", "1/s", mn,
                         float(s.mean()), quantity="kappa",
                         note=_SYNTH + f"mean over accepted fits; {sat_im}; the design model "
                         f"predicts {pm:.2f} (ch6_predicted); " + _BUDGET))
    means = ok.groupby(["laura2_deg", "method"]).kappa_per_s.mean().unstack()
    ratios = {a: float(means.loc[a, "pped"] / means.loc[a, "im"]) for a in LAURA2_DEG}
    worst, complete = per_angle(ratios, "below")
    out.append(claim("P-PED 'in general very poor' (mean P-PED kappa below half of IM's at "
                     "both LAURA angles)", "§6.2.1", "-", 1.0, worst, kind="qualitative",
                     holds=complete and worst < 0.5,
                     note=_SYNTH + "reproduced value: the larger of the two LAURA angles' "
                     "ratios of mean P-PED to mean IM kappa (" + angles_text(ratios)
                     + "; means P-PED / IM " + ", ".join(
                         f"{a:g} deg {means.loc[a, 'pped']:.3f} / {means.loc[a, 'im']:.3f} 1/s"
                         for a in LAURA2_DEG) + f"); {_saturated_note(k[k.method == 'pped'])}",
                     why="'very poor' read as below half of IM's mean"))
    piv = im.pivot_table(index=["theta_s1_deg", "theta_s2_deg"], columns="laura2_deg",
                         values="kappa_per_s").dropna()
    same = r2(piv[-15.0], piv[60.0])
    out.append(claim("IM surfaces for the two LAURA angles nearly identical (r2 between "
                     "them)", "§6.2.2", "-", 1.0, float(same), kind="qualitative",
                     holds=same >= 0.8,
                     note=_SYNTH + f"cause: the design model's own IM surfaces differ as much "
                     f"(r2 {pr['same_r2']:.2f}, ch6_predicted): not a test-bed effect",
                     why="'nearly identical' read as r2 >= 0.8"))
    f = fig_6_10()
    fim = f[(f.method == "im") & f["map"].isin(["adm", "mim"])].r2
    pim = [pr["r2"][(a, mp, "im")] for a in LAURA2_DEG for mp in ("adm", "mim")]
    r_cause = (f"cause: the maps explain the design model's own IM kappa no better (r2 "
               f"{min(pim):.2f}-{max(pim):.2f}, ch6_predicted): the reconstructed model, not the "
               "test bed")
    r_lo, r_hi = thesis.CH6_R2_IM_RANGE
    r_key = "r2 of ADM and MIM against IM: 'ranging from 0.77 to 0.90'"
    out.append(claim("r2 of ADM and MIM against IM: lowest", "§6.3.2", "-", r_lo,
                     float(fim.min()), quantity="map_r2", note=_SYNTH + r_cause, key=r_key))
    out.append(claim("r2 of ADM and MIM against IM: highest", "§6.3.2", "-", r_hi,
                     float(fim.max()), quantity="map_r2", note=_SYNTH + r_cause, key=r_key))
    fp = f[f.method == "pped"].r2
    ppp = max(pr["r2"][(a, mp, "pped")] for a in LAURA2_DEG for mp in ("cm", "adm", "mim"))
    out.append(claim("r2 of any map against P-PED at most 0.07", "§6.3.2", "-",
                     thesis.CH6_R2_PPED_MAX, float(fp.max()), kind="bound",
                     note=_SYNTH + "a bound: the printed 0.07 and its rounding, no model "
                     f"tolerance; cause: the design model's own P-PED kappa gives up to "
                     f"{ppp:.2f} (ch6_predicted); "
                     f"{_saturated_note(k[k.method == 'pped'])}, with them the largest r2 is "
                     f"{f[f.method == 'pped'].r2_with_saturated.max():.2f} (fig_6_10)"))
    fi = f[f.method == "im"].set_index(["laura2_deg", "map"]).r2
    gap = {a: float(fi.loc[(a, "mim")] - fi.loc[(a, "adm")]) for a in LAURA2_DEG}
    g_min, complete = per_angle(gap, "above")
    mim_better = complete and g_min > 0
    out.append(claim("MIM a slightly better predictor of IM than ADM (at both LAURA angles)",
                     "§6.3.2", "-", 1.0, float(mim_better), kind="qualitative",
                     holds=bool(mim_better),
                     note=_SYNTH + "r2 of MIM less r2 of ADM against IM: " + angles_text(gap)))
    cm_poor = f[f["map"] == "cm"].r2.max()
    out.append(claim("CM a very poor predictor for both methods (largest CM r2)", "§6.3.2", "-",
                     np.nan, float(cm_poor), kind="qualitative", holds=cm_poor <= 0.3,
                     note=_SYNTH.rstrip("; "), why="'very poor' read as CM r2 <= 0.3"))
    for a in LAURA2_DEG:
        for meth in ("pped", "im"):
            kk = k[(k.laura2_deg == a) & (k.method == meth)]
            out.append(claim(f"{meth} records saturated after the switch, theta_L2 = {a:g} deg "
                             "(share of records)", "Table 2.1, §6.1", "-", np.nan,
                             float(kk.saturated.mean()), kind="finding",
                             note=f"a record is saturated when a SARA torque sits at its "
                             f"Table 2.1 limit in more than {100 * s6.SATURATED_SHARE:g} % "
                             f"of the samples after the switch; median share of the stiff-PD "
                             f"hold with tau_S1 at its limit {kk.sat_before_S1_share.median():.2f}"
                             " (the hold's stability in the discrete loop: "
                             "full_matrix_stability, method stiff)"))
    return out


# --------------------------------------------------------------------------
# §6.2.1's other experiments, recorded (issue 13, item 7)
# --------------------------------------------------------------------------
#: The series of §6.2.1 beside the grid (the records' ``configuration.series``).
OTHER_SERIES = ("special", "full", "undecoupled")


@register("pped_other_experiments", description="§6.2.1's other P-PED experiments from the "
          "records: special configurations, full matrices, gains without decoupling; "
          "beside the grid's diagonal P-PED kappa")
def pped_other_experiments() -> pd.DataFrame:
    """One row per record of the series ``special``, ``full`` and ``undecoupled``:
    ``record, series, laura2_deg, theta_s1_deg, theta_s2_deg, kappa_per_s, fit_r2, flag,
    saturated``, and ``kappa_grid_per_s`` (the diagonal P-PED grid record at the same
    configuration, NaN off the 45 deg grid) with its ``flag_grid`` and ``saturated_grid``,
    ``grid_mean_kappa_per_s`` (mean grid P-PED κ at that LAURA angle over the records that
    judge claims, accepted and not saturated: :func:`mmlib.studies.chapter6.judged`) and
    ``grid_n_saturated`` (the accepted grid P-PED records at that angle left out of it as
    saturated).  Only accepted, unsaturated records (and grid records) enter the claims."""
    k = all_measured_kappa()
    grid = k[(k.series == "grid") & (k.method == "pped")]
    gok = judged(grid)
    keys = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    o = k[k.series.isin(OTHER_SERIES)][["record", "series", *keys, "kappa_per_s", "fit_r2",
                                        "flag", "saturated"]]
    g = grid[keys + ["kappa_per_s", "flag", "saturated"]].rename(
        columns={"kappa_per_s": "kappa_grid_per_s", "flag": "flag_grid",
                 "saturated": "saturated_grid"})
    o = o.merge(g, on=keys, how="left")
    o["grid_mean_kappa_per_s"] = o.laura2_deg.map(gok.groupby("laura2_deg").kappa_per_s.mean())
    o["grid_n_saturated"] = o.laura2_deg.map(
        grid[grid.flag == "ok"].groupby("laura2_deg").saturated.sum()).astype(int)
    order = {s: i for i, s in enumerate(OTHER_SERIES)}
    return o.sort_values(["series", *keys], key=lambda c: c.map(order) if c.name == "series"
                         else c).reset_index(drop=True)


@claims_group("ch6.other_experiments", evidence="test bed")
def other_experiment_claims() -> list[dict]:
    """Each sentence of §6.2.1 and §6.4 about the experiments beside the grid, on the records.

    The special configurations and the series are the test bed's reading of
    §6.2.1 (:mod:`mmlib.testbed.campaign`); the design-model prediction of the
    same sentences is the ``testbed.pped_special`` group.
    """
    d = pped_other_experiments()
    ok = d[(d.flag == "ok") & ~d.saturated]
    out = []
    sp = ok[ok.series == "special"]
    gm = d.groupby("laura2_deg").grid_mean_kappa_per_s.first()
    gsat = d.groupby("laura2_deg").grid_n_saturated.first()
    ratios = {a: float(sp[sp.laura2_deg == a].kappa_per_s.mean() / gm[a]) for a in LAURA2_DEG}
    ratio, complete = per_angle(ratios, "above")
    n_sp = int((d.series == "special").sum())
    out.append(claim(
        "§6.2.1, §6.4: P-PED much improved at the special configurations (mean kappa of the "
        "special records / mean of the grid's diagonal P-PED, the smaller of the two LAURA "
        "angles)", "§6.2.1, §6.4", "-", np.nan,
        ratio, kind="qualitative", holds=complete and ratio >= 2.0,
        note=_SYNTH + f"{len(sp)} of {n_sp} special records accepted (fit ok, not saturated); "
        "per LAURA angle " + angles_text(ratios, "{:.2f}x") + "; the grid mean leaves out the "
        "saturated grid records (" + angles_text(gsat.to_dict(), "{:.0f}") + ", torque-limited "
        "limit cycles); the configurations are chosen on the gain design alone (smallest share "
        "of the stiff direction, mmlib.testbed.campaign); §6.4 takes this as evidence for the "
        "poor condition of the LAURA stiffness matrix",
        why="'much improved' read as at least twice the grid mean at both LAURA angles"))
    full = d[d.series == "full"]
    n_cfg = len(grids.EXPERIMENT_DEG) ** 2
    if s6.STABILITY_READING == "not_unstable":
        # the campaign records full P-PED where its discrete loop is not unstable: the
        # configurations this reading calls stable
        shares = {a: int((full.laura2_deg == a).sum()) / n_cfg for a in LAURA2_DEG}
    else:  # the records do not carry their loop's verdict
        shares = {a: np.nan for a in LAURA2_DEG}
    share, complete = per_angle(shares, "below")
    out.append(claim(
        "§6.2.1: SARA stable with the full P-PED matrices 'in a few configurations' (share of "
        "the grid with a full P-PED record, whose discrete loop is not unstable; the larger of "
        "the two LAURA angles)", "§6.2.1", "-",
        np.nan, share, kind="qualitative", holds=complete and share <= 0.25,
        note=_SYNTH + "full P-PED records per LAURA angle: " + ", ".join(
            f"{a:g} deg {int((full.laura2_deg == a).sum())} of {n_cfg}" for a in LAURA2_DEG)
        + "; the test bed records them where its discrete loop is not unstable, which "
        "STABILITY_READING calls stable; none is asymptotically stable (marginal: eq. 3.24's "
        "P and D have rank 2 of 3, testbed.full_matrices); cause: the thesis's loop was "
        "unstable where the test bed's is only marginal, which needs an effect the test bed "
        "does not model (as for the full IM rows)",
        why="'a few' read as at most a quarter of the grid at both LAURA angles"))
    pair = (ok.flag_grid == "ok") & (ok.saturated_grid == False)  # noqa: E712 (NaN off-grid)

    def left_out(series):
        on = d[(d.series == series) & d.flag_grid.notna()]
        kept = ((on.flag == "ok") & ~on.saturated.astype(bool) & (on.flag_grid == "ok")
                & (on.saturated_grid == False))  # noqa: E712
        return int((~kept).sum())

    def by_angle(g, f):
        return {a: f(g[g.laura2_deg == a]) if (g.laura2_deg == a).any() else np.nan
                for a in LAURA2_DEG}

    fk = ok[(ok.series == "full") & pair]
    worse = by_angle(fk, lambda g: float((g.kappa_per_s < g.kappa_grid_per_s).mean()))
    fr = by_angle(fk, lambda g: float(g.kappa_per_s.mean() / g.kappa_grid_per_s.mean()))
    d_worse = by_angle(fk, lambda g: float(np.mean([
        f < dg for dg, f in (s6.design_pped_kappa(r.laura2_deg, r.theta_s1_deg, r.theta_s2_deg)
                             for r in g.itertuples())])))
    n_fk = {a: int((fk.laura2_deg == a).sum()) for a in LAURA2_DEG}
    w_min, complete = per_angle(worse, "above")
    out.append(claim(
        "§6.2.1: where stable, damping with the full P-PED matrices worse than with the "
        "diagonal ones (share of those configurations where full kappa < diagonal kappa, the "
        "smaller of the two LAURA angles)",
        "§6.2.1", "-", np.nan, w_min, kind="qualitative", holds=complete and w_min > 0.5,
        note=_SYNTH + "configurations with both records accepted and unsaturated: "
        + angles_text(n_fk, "{:.0f}") + f" ({left_out('full')} pairs left out, a record "
        "refused or saturated); full worse at " + angles_text(worse, "{:.0%}")
        + "; mean kappa full / diagonal " + angles_text(fr) + "; cause: the design model's "
        "first-mode poles agree (full worse at " + angles_text(d_worse, "{:.0%}")
        + " of these configurations): full P-PED damps the first mode better wherever its "
        "loop is not unstable, so the thesis's 'worse' needs an effect neither model has",
        why="'worse' read as worse at most of the configurations at both LAURA angles"))
    un = ok[(ok.series == "undecoupled") & pair]
    ur = by_angle(un, lambda g: float(g.kappa_per_s.mean() / g.kappa_grid_per_s.mean()))
    uw = by_angle(un, lambda g: float((g.kappa_per_s < g.kappa_grid_per_s).mean()))
    n_un = {a: int((un.laura2_deg == a).sum()) for a in LAURA2_DEG}
    u_max, complete = per_angle(ur, "below")
    out.append(claim(
        "§6.2.1: gains from K_b without decoupling the base translations worse than the "
        "decoupled ones (mean kappa undecoupled / decoupled, same configurations, the larger "
        "of the two LAURA angles)", "§6.2.1",
        "-", np.nan, u_max, kind="qualitative", holds=complete and u_max < 1.0,
        note=_SYNTH + "§6.2.1 reports experiments from K_b,-15 and from K_b,60; per LAURA "
        "angle: mean kappa undecoupled / decoupled " + angles_text(ur) + ", undecoupled "
        "worse at " + angles_text(uw, "{:.0%}") + " of the configurations, over "
        + angles_text(n_un, "{:.0f}") + " configurations of the 45 deg grid with both records "
        f"accepted and unsaturated ({left_out('undecoupled')} pairs left out, a record refused "
        "or saturated: the saturated grid records are limit cycles)",
        why="'worse' read as a lower mean kappa at both LAURA angles"))
    return out


@claims_group("ch6.predicted", evidence="laboratory")
def predicted_claims() -> list[dict]:
    """The §6.2.2 and §6.3.2 numbers on the design model's prediction (``ch6_predicted``).

    Not a measurement: what the compendium's design model, with the experiments'
    diagonal gains (IM with the 7 % reduction), predicts the experiments would show.
    """
    pr = _predicted_claims()
    note = ("design model, first-mode closed-loop poles, diagonal gains as recorded, 45 deg "
            "grid (ch6_predicted); the test bed's records are in ch6.experiments")
    out = []
    for a, (pk, mn) in thesis.CH6_IM_KAPPA.items():
        out.append(claim(f"predicted IM peak kappa, theta_L2 = {a:g} deg", "§6.2.2", "1/s", pk,
                         pr["peak"][(a, "im")], quantity="kappa", note=note))
        out.append(claim(f"predicted IM mean kappa, theta_L2 = {a:g} deg", "§6.2.2", "1/s", mn,
                         pr["mean"][(a, "im")], quantity="kappa",
                         note=note + "; the design model has no structural damping and the "
                         "records' IM surfaces are flatter"))
    out.append(claim("predicted IM surfaces for the two LAURA angles nearly identical (r2)",
                     "§6.2.2", "-", 1.0, pr["same_r2"], kind="qualitative",
                     holds=pr["same_r2"] >= 0.8, note=note,
                     why="'nearly identical' read as r2 >= 0.8"))
    pim = [pr["r2"][(a, mp, "im")] for a in LAURA2_DEG for mp in ("adm", "mim")]
    r_lo, r_hi = thesis.CH6_R2_IM_RANGE
    r_key = "predicted r2 of ADM and MIM against IM: 'ranging from 0.77 to 0.90'"
    out.append(claim("predicted r2 of ADM and MIM against IM: lowest", "§6.3.2", "-", r_lo,
                     min(pim), quantity="map_r2", note=note, key=r_key))
    out.append(claim("predicted r2 of ADM and MIM against IM: highest", "§6.3.2", "-", r_hi,
                     max(pim), quantity="map_r2", note=note, key=r_key))
    return out


# --------------------------------------------------------------------------
# Figure 6.6: every reading of "the change in omega_e" (issue 13, item 1)
# --------------------------------------------------------------------------


def fig_6_6_cases() -> pd.DataFrame:
    """Per configuration, every frequency reading (rad/s) and ``mu`` (see ``fig_6_6_readings``)."""
    return s6.reading_cases().copy()


@register("fig_6_6_readings", description="Figure 6.6 ledger: largest change of the dominant "
          "frequency under diagonal IM for every reading the text allows, OLS and LAURA-SARA")
def fig_6_6_readings() -> pd.DataFrame:
    """One row per reading of "the change in omega_e when IM compliance is introduced".

    Columns ``reading`` (a label), ``ols_max_change_pct``,
    ``laura_sara_m15_max_change_pct``, ``laura_sara_60_max_change_pct`` (largest
    |change| over the grid, %), and the reading spelled out: ``reference``
    (``locked``: SARA joints removed; ``stiff``: held by the 5 Hz stiff PD of
    §6.1), ``frequency`` (``springs``: P as joint springs; ``abs_pole``: |s| of the
    closed-loop pole with P and D; ``damped``: Im s), ``tracking`` (``shape`` or
    ``order``), ``reduction`` (0.07 or 0, §3.4.2), ``root`` (eq. 3.37),
    ``grid_deg`` (45: the experiments, every root; 15: Figures 5.11 / 6.7-6.9, the
    default root); and
    ``thesis_pattern`` (OLS >= 15 % and both LAURA-SARA < 5 %, each within the
    printed rounding), ``n_missing`` (configurations where eq. 3.37 has no root),
    ``ols_centre_change_pct``, ``laura_sara_centre_change_pct`` (|change| at the
    straight-out configuration (0, 0), where §5.2.2 finds the truncation).
    """
    d = s6.reading_cases()
    rows = []
    for (grid, red, root), g in d.groupby(["grid_deg", "reduction", "root"], sort=False):
        for ref in s6.REFERENCES:
            for freq in s6.FREQUENCIES:
                for track in s6.TRACKING:
                    num = g[f"gains_{freq}_{track}"]
                    den = g["ref_locked"] if ref == "locked" else g[f"ref_stiff_{freq}"]
                    ch = 100 * (num / den - 1.0)
                    row = dict(reading=f"{ref}/{freq}/{track}/red{red:g}/{root}/{grid}deg",
                               reference=ref, frequency=freq, tracking=track, reduction=red,
                               root=root, grid_deg=grid)
                    for man, tL2, col in (("ols", None, "ols_max_change_pct"),
                                          ("laura_sara", -15.0, "laura_sara_m15_max_change_pct"),
                                          ("laura_sara", 60.0, "laura_sara_60_max_change_pct")):
                        sel = g.manipulator == man
                        if tL2 is not None:
                            sel &= g.laura2_deg == tL2
                        row[col] = float(ch[sel].abs().max())
                    row["n_missing"] = int(g[f"gains_{freq}_{track}"].isna().sum())
                    centre = (g.theta_s1_deg == 0) & (g.theta_s2_deg == 0)
                    row["ols_centre_change_pct"] = float(ch[centre & (g.manipulator == "ols")]
                                                         .abs().max())
                    row["laura_sara_centre_change_pct"] = float(
                        ch[centre & (g.manipulator == "laura_sara")].abs().max())
                    rows.append(row)
    out = pd.DataFrame(rows)
    out["thesis_pattern"] = ((out.ols_max_change_pct >= thesis.OLS_FREQ_CHANGE_MAX_PCT - 0.5)
                             & (out.laura_sara_m15_max_change_pct
                                <= thesis.FIGURE_6_6_MAX_CHANGE_PCT + 0.5)
                             & (out.laura_sara_60_max_change_pct
                                <= thesis.FIGURE_6_6_MAX_CHANGE_PCT + 0.5))
    return out


@register("fig_6_6_absorber", description="Figure 6.6: the share m_a of the locked first mode's "
          "modal mass that SARA carries and the tuned-absorber split sqrt(m_a)/2, OLS and "
          "LAURA-SARA")
def fig_6_6_absorber() -> pd.DataFrame:
    """``manipulator, laura2_deg, m_a_min, m_a_mean, m_a_max`` (the share of the locked first
    mode's modal mass SARA carries, :func:`mmlib.modal.absorber_mass_fraction`; Den Hartog's
    mass ratio is ``m_a / (1 - m_a)``), ``split_max_pct`` (100 sqrt(m_a_max)/2)
    and ``change_max_pct`` (the default reading: locked, springs, shape, 7 %, rule of thumb),
    45 deg grid."""
    d = s6.reading_cases()
    d = d[(d.grid_deg == 45) & (d.reduction == s6.IM_REDUCTION)
          & (d.root == "rule_of_thumb")]
    rows = []
    for (man, tL2), g in d.groupby(["manipulator", "laura2_deg"], dropna=False, sort=False):
        ch = 100 * (g.gains_springs_shape / g.ref_locked - 1.0)
        rows.append(dict(manipulator=man, laura2_deg=tL2, m_a_min=g.m_a.min(),
                         m_a_mean=g.m_a.mean(), m_a_max=g.m_a.max(),
                         split_max_pct=100 * np.sqrt(g.m_a.max()) / 2,
                         change_max_pct=float(ch.abs().max()),
                         r_change_vs_split=float(np.corrcoef(ch.abs().fillna(0),
                                                             np.sqrt(g.m_a))[0, 1])))
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------
# the design model's prediction of the experiments (issue 13, item 2)
# --------------------------------------------------------------------------


@register("ch6_predicted", description="The design model's prediction of the experiments: "
          "kappa of diagonal P-PED and IM (7 %) from the closed-loop poles and a simulated "
          "release, 45 deg grid, both LAURA angles")
def ch6_predicted() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method, kappa_per_s`` (first-mode pole),
    ``kappa_fit_per_s`` (fit of a simulated release from 1 cm of ``y_S0``), ``fit_r2``,
    ``stable``.  NaN where diagonal IM has no gains (eq. 3.37)."""
    return s6.predicted().copy()


@register("ch6_surface_comparison", description="Peak, mean, IM surface r2 and map r2: thesis, "
          "test-bed records, design-model prediction (poles and simulated release)")
def ch6_surface_comparison() -> pd.DataFrame:
    """``quantity, laura2_deg, method, map, thesis, records, predicted_poles, predicted_fit``;
    ``records`` over the records that judge claims (accepted, not saturated:
    :func:`mmlib.studies.chapter6.judged`)."""
    k = measured_kappa()
    rec = surface_claims(judged(k))
    p = s6.predicted()
    pp = surface_claims(p, "kappa_per_s")
    pf = surface_claims(p, "kappa_fit_per_s")
    rows = []
    for a in LAURA2_DEG:
        pk, mn = thesis.CH6_IM_KAPPA[a]
        for meth in ("pped", "im"):
            rows.append(dict(quantity="peak_kappa_per_s", laura2_deg=a, method=meth, map="",
                             thesis=pk if meth == "im" else np.nan,
                             records=rec["peak"][(a, meth)], predicted_poles=pp["peak"][(a, meth)],
                             predicted_fit=pf["peak"][(a, meth)]))
            rows.append(dict(quantity="mean_kappa_per_s", laura2_deg=a, method=meth, map="",
                             thesis=mn if meth == "im" else np.nan,
                             records=rec["mean"][(a, meth)], predicted_poles=pp["mean"][(a, meth)],
                             predicted_fit=pf["mean"][(a, meth)]))
            for mp in ("cm", "adm", "mim"):
                rows.append(dict(quantity="map_r2", laura2_deg=a, method=meth, map=mp,
                                 thesis=np.nan, records=rec["r2"][(a, mp, meth)],
                                 predicted_poles=pp["r2"][(a, mp, meth)],
                                 predicted_fit=pf["r2"][(a, mp, meth)]))
    rows.append(dict(quantity="im_surfaces_r2", laura2_deg=np.nan, method="im", map="",
                     thesis=np.nan, records=rec["same_r2"], predicted_poles=pp["same_r2"],
                     predicted_fit=pf["same_r2"]))
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------
# the truncated central region (issue 13, item 6)
# --------------------------------------------------------------------------


def _truncated(share: float) -> dict:
    """``truncated`` at :data:`TRUNCATION` and at each cut-off of :data:`TRUNCATION_SENSITIVITY`."""
    return dict(truncated=bool(share < TRUNCATION),
                **{truncation_column(c): bool(share < c) for c in TRUNCATION_SENSITIVITY})


@register("truncated_centre", description="The truncated central region: IM kappa at (0, 0) "
          "relative to the peak in the records, the design-model prediction and OLS")
def truncated_centre() -> pd.DataFrame:
    """``source, laura2_deg, kappa_centre_per_s, kappa_peak_per_s, share``, ``truncated``
    (``share`` below :data:`TRUNCATION`) and the same at each cut-off of
    :data:`TRUNCATION_SENSITIVITY` (``truncated_090``, ``truncated_095``, ``truncated_099``),
    ``freq_change_centre_pct`` (the default Figure 6.6 reading at (0, 0) on the design model:
    locked, springs, by shape, 7 % for LAURA-SARA, 0 for OLS as simulated; NaN for the
    records, which hold no SARA-locked experiment to measure a change against).  The records'
    κ are those that judge claims (accepted, not saturated)."""
    rows = []
    cases = s6.reading_cases()
    cases = cases[(cases.grid_deg == 45) & (cases.root == "rule_of_thumb")
                  & (cases.theta_s1_deg == 0) & (cases.theta_s2_deg == 0)]

    def fc(man, a, red):
        c = cases[(cases.manipulator == man) & (cases.reduction == red)]
        if man != "ols":
            c = c[c.laura2_deg == a]
        return float(100 * (c.gains_springs_shape / c.ref_locked - 1.0).abs().iloc[0])

    k = judged(measured_kappa())
    k = k[k.method == "im"]
    p = s6.predicted()
    p = p[p.method == "im"]
    for src, d, col in (("records", k, "kappa_per_s"), ("predicted_poles", p, "kappa_per_s"),
                        ("predicted_fit", p, "kappa_fit_per_s")):
        for a in LAURA2_DEG:
            s = d[d.laura2_deg == a]
            c0 = float(s[(s.theta_s1_deg == 0) & (s.theta_s2_deg == 0)][col].iloc[0])
            pk = float(s[col].max())
            rows.append(dict(source=src, laura2_deg=a, kappa_centre_per_s=c0,
                             kappa_peak_per_s=pk, share=c0 / pk, **_truncated(c0 / pk),
                             freq_change_centre_pct=(np.nan if src == "records" else
                                                     fc("laura_sara", a, s6.IM_REDUCTION))))
    o = chapter5.ols_results()
    o = o[o.method == "im"]
    c0 = float(o[(o.theta_s1_deg == 0) & (o.theta_s2_deg == 0)].kappa_per_s.iloc[0])
    pk = float(o.kappa_per_s.max())
    rows.append(dict(source="ols_simulation", laura2_deg=np.nan, kappa_centre_per_s=c0,
                     kappa_peak_per_s=pk, share=c0 / pk, **_truncated(c0 / pk),
                     freq_change_centre_pct=fc("ols", None, 0.0)))
    return pd.DataFrame(rows)
