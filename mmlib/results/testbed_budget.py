"""Why Chapter 6 differs, measured on the test bed: full-matrix stability, loss budget, calibration band.

This is the one results module allowed to import the test bed, and of it only the test bed's
studies, :mod:`mmlib.testbed.budget`, where every computation of these tables lives
(``tests/test_structure.py``, layer ``results_testbed``).  The other chapter
modules compare the thesis with what the *records* show, as they would with
laboratory records; the questions of issue 13 -- is the loop the test bed
runs stable with the full gain matrices, which truth-model addition costs the
IM κ, and do the calibrations that Table 2.5 cannot tell apart predict
different Chapter 6 numbers -- are about the test bed itself and need its
truth model (:mod:`mmlib.testbed.diagnostics`).  No other results module may
import this one, so the analysis tables stay free of the test bed.

Registered tables
-----------------
``full_matrix_stability``
    Diagonal and full P-PED and IM, and the stiff PD of the deployment hold,
    on the design model, the truth model in continuous time and the test bed's
    discrete 4000 Hz loop, 45 deg grid, both LAURA angles: stable or not,
    spectral radius, delay margins, rank of P.
``testbed_loss_budget``
    κ (first-mode pole) peak, mean and r2 against ADM / MIM with each truth-model
    addition switched off alone and on alone over the design model.
``pped_special_configurations``
    §6.2.1's other experiments predicted on the design model: the configurations
    where the stiff direction contributes least to the P-PED gains, and full
    and undecoupled P-PED against diagonal (design-model poles).  The test bed
    records the same experiments (:mod:`mmlib.testbed.campaign`); their κ is
    ``pped_other_experiments`` of :mod:`mmlib.results.ch6`.
``calibration_band``
    Each calibration of :data:`mmlib.testbed.calibrate.ALTERNATIVES` and of issue 25's
    wider family (:data:`mmlib.testbed.calibrate.FAMILY`): Table 2.5 residuals, the
    plausibility of the fitted values, and the IM peak / mean κ, P-PED mean and r2 it
    implies (continuous truth poles); the joint-identification row of ``testbed.budget``.
``regeneration_ensemble``, ``regeneration_sensitivity``
    How far another machine's rounding moves a record (:mod:`mmlib.testbed.sensitivity`):
    a sample of every series regenerated with its inputs jittered by 1e-12, each
    channel's, κ's and the impact fits' largest difference, the tolerance that
    ``python -m mmlib testbed --check`` applies, and what a 1 % gain error does.

Scorecard groups ``testbed.full_matrices`` (§6.2.1-6.2.2 "unstable with the full
matrices", §3.3.4, Chapter 7) and ``testbed.budget`` (the band and the budget).  They
are not part of ``results.claims("ch6")``, so that notebook 06 builds its Chapter 6
rows without the test bed's studies; it reads these from the written scorecard.

References
----------
Van Vliet (1997), §2.4.4, §3.3.4, §3.4.1-3.4.2, §6.2.1-6.2.2, Chapter 7.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import thesis
from ..studies import chapter6 as ch6
from ..testbed.budget import (BUDGET_ITEMS, BUDGET_RECORD_ONLY, MATRICES, N_SPECIAL,
                              RESIDUAL_TOLERANCE,
                              RECONSTRUCTION_CASES, RECONSTRUCTION_T0_S, calibration_band_study,
                              full_matrix_stability_study, pole_budget, pped_special_study,
                              reconstruction_study, record_budget, record_summary,
                              regeneration_ensemble_study, regeneration_tolerances)
from .registry import register
from .scorecard import QUANTITIES, claim, claims_group

__all__ = ["full_matrix_stability", "testbed_loss_budget", "calibration_band",
           "regeneration_ensemble", "regeneration_sensitivity",
           "pped_special_configurations", "BUDGET_RECORD_ONLY", "N_SPECIAL",
           "RECONSTRUCTION_CASES", "RECONSTRUCTION_T0_S"]


@register("full_matrix_stability", description="Diagonal and full P-PED and IM (and the "
          "stiff PD hold) on the design model, the continuous truth model and the discrete "
          "4000 Hz loop: stability, spectral radius, delay margins (45 deg grid)")
def full_matrix_stability() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method`` (``pped``, ``im``, ``stiff``),
    ``matrices`` (``diagonal``, ``full``), ``design_stable``, ``truth_stable``,
    ``truth_kappa_per_s``, ``discrete_spectral_radius``, ``discrete_stable``, ``discrete_class`` (``stable``,
    ``marginal``: an eigenvalue on the unit circle, the drift of a joint direction
    without gains; ``unstable``), ``p_rank``
    (rank of P: 2 of 3 for full P-PED, whose P = J^T K J has a null direction),
    ``delay_margin_continuous_ms`` (extra delay on the SARA torques that destabilises the
    continuous truth loop), ``delay_margin_discrete_ms`` (the same beyond the FIR rate
    filter and ZOH; 0 where the discrete loop is already unstable)."""
    return full_matrix_stability_study().copy()


def budget_points() -> pd.DataFrame:
    """Per configuration κ of every loss-budget case (``testbed_loss_budget`` summarises)."""
    return pole_budget().copy()


def budget_records() -> pd.DataFrame:
    """Per record κ of the record-budget cases over the 45 deg grid, P-PED and IM: as
    recorded (``none``, the committed records) and with each of :data:`BUDGET_RECORD_ONLY`
    switched off alone, simulated, written to a scratch folder and fitted like the records
    (``gauge_noise``: the committed records minus their noise,
    :func:`mmlib.testbed.budget.noise_free_record`, the same loop without a second run)
    (``flag`` ``diverged`` where the simulated loop overflowed; on alone is not simulated:
    :func:`record_variant`)."""
    return record_budget().copy()


@register("testbed_loss_budget", description="Loss budget of the test bed's kappa: each "
          "truth-model addition switched off alone and on alone over the design model, "
          "first-mode pole kappa, 45 deg grid")
def testbed_loss_budget() -> pd.DataFrame:
    """``item, switched, laura2_deg, method, peak_kappa_per_s, mean_kappa_per_s, r2_adm,
    r2_mim, n_accepted, source``.

    ``item`` ``none`` with ``off`` is the calibrated test bed (continuous poles), with
    ``on`` the design-equivalent plant (the design model with the LAURA gains as
    springs); ``discrete_loop`` ``off`` is the calibrated truth in continuous time
    and ``on`` the design plant in the discrete 4000 Hz loop (ZOH, FIR rate).
    ``source`` is ``poles`` (κ of the first-mode pole) or ``records``: the items of
    :data:`BUDGET_RECORD_ONLY` from simulated records of the whole grid, P-PED and IM
    (:func:`budget_records`; ``none`` is the committed records), switched off alone only:
    ``not simulated`` rows (NaN) for on alone, whose design-equivalent plant diverges in
    the discrete loop (:func:`record_variant`).  ``n_accepted``: configurations with a κ
    (records: accepted fits; a diverged or refused record has none).
    """
    d = pole_budget()
    rows = []
    for (item, sw), g in d.groupby(["item", "switched"], sort=False):
        sc = ch6.surface_claims(g)
        for a in ch6.LAURA2_DEG:
            for meth in ("pped", "im"):
                rows.append(dict(item=item, switched=sw, laura2_deg=a, method=meth,
                                 peak_kappa_per_s=sc["peak"][(a, meth)],
                                 mean_kappa_per_s=sc["mean"][(a, meth)],
                                 r2_adm=sc["r2"][(a, "adm", meth)],
                                 r2_mim=sc["r2"][(a, "mim", meth)],
                                 n_accepted=int(g[(g.laura2_deg == a) & (g.method == meth)]
                                                .kappa_per_s.notna().sum()),
                                 source="poles"))
    rb = record_budget()
    for (item, sw), g in rb.groupby(["item", "switched"], sort=False):
        for meth in ("pped", "im"):
            summ = record_summary(g, meth)
            for a in ch6.LAURA2_DEG:
                rows.append(dict(item=item, switched=sw, laura2_deg=a, method=meth, **summ[a],
                                 source="records"))
    nan = dict(peak_kappa_per_s=np.nan, mean_kappa_per_s=np.nan, r2_adm=np.nan, r2_mim=np.nan,
               n_accepted=0)
    for item in BUDGET_RECORD_ONLY:
        for a in ch6.LAURA2_DEG:
            for meth in ("pped", "im"):
                rows.append(dict(item=item, switched="on", laura2_deg=a, method=meth, **nan,
                                 source="not simulated"))
    return pd.DataFrame(rows)


@register("calibration_band", description="Calibrations that fit Table 2.5 comparably, and "
          "the wider family of other placements: their residuals, plausibility and the Chapter "
          "6 IM peak / mean kappa and r2 each implies")
def calibration_band() -> pd.DataFrame:
    """One row per calibration of :data:`mmlib.testbed.calibrate.FAMILY` (the members of
    :data:`~mmlib.testbed.calibrate.ALTERNATIVES` first), each with its air-bearing drag
    refitted to the 0.04 1/s of §6.2: Table 2.5 residuals (%), and from the continuous
    truth poles the IM peak / mean κ, r2 of ADM / MIM against IM and r2 between the two IM
    surfaces.

    Issue 25's columns, after those: ``family`` (``alternatives``, ``wider``), ``n_free``,
    ``fields`` (the fitted quantities, ``; ``-separated), ``table_2_5_n_within_rounding``
    (of the 8 averages, inside :func:`~mmlib.testbed.calibrate.rounding_intervals`),
    ``plausible`` (every fitted quantity inside its plausible range of
    :data:`~mmlib.testbed.calibrate.FREE_PARAMETERS`), ``out_of_range`` (those that are not,
    with the range), ``at_box_edge`` (those stopped by the fit's box),
    ``pped_mean_m15_per_s``, ``pped_mean_60_per_s`` (diagonal P-PED mean κ) and one
    ``fit_<quantity>`` column per fitted quantity (NaN where a member does not fit it;
    stiffnesses Nm/rad, offsets m, scale factors of the design value)."""
    return calibration_band_study().copy()


def _share(mask) -> float:
    return float(np.mean(mask)) if len(mask) else float("nan")


@claims_group("testbed.full_matrices", evidence="test bed")
def full_matrix_claims() -> list[dict]:
    """§6.2.1-6.2.2 and Chapter 7: "SARA was unstable when using the full gain matrices"."""
    d = full_matrix_stability_study()
    d = d[d.discrete_class.notna()]
    sel = {(m, x): d[(d.method == m) & (d.matrices == x)] for m in ("pped", "im")
           for x in MATRICES}
    stiff = d[d.method == "stiff"]
    pf, pd_ = sel[("pped", "full")], sel[("pped", "diagonal")]
    imf, imd = sel[("im", "full")], sel[("im", "diagonal")]
    angles = ch6.LAURA2_DEG

    def unstable_share(t):
        """Per LAURA angle, the share of the grid that STABILITY_READING calls unstable."""
        return {a: _share(~ch6.thesis_stable(t[t.laura2_deg == a].discrete_class))
                for a in angles}

    def counts(t):
        return "; ".join(f"{a:g} deg {ch6.verdict_counts(t[t.laura2_deg == a].discrete_class)}"
                         for a in angles)

    both = pf.merge(pd_, on=["laura2_deg", "theta_s1_deg", "theta_s2_deg"],
                    suffixes=("_full", "_diag"))
    also_diag = int(((both.discrete_class_full == "unstable")
                     & (both.discrete_class_diag == "unstable")).sum())
    why = ch6.stability_words()
    out = []
    pu = unstable_share(pf)
    pu_min, pu_all = ch6.per_angle(pu, "above")
    out.append(claim(
        "§6.2.1: SARA unstable with the full P-PED matrices (share of the 45 deg grid where "
        "the test bed's discrete loop is unstable, the smaller of the two LAURA angles)",
        "§6.2.1, §3.3.4", "-", np.nan, pu_min, kind="qualitative",
        holds=pu_all and pu_min >= 0.5,
        note=f"unstable share per LAURA angle {ch6.angles_text(pu)}; discrete loop under the "
        f"full matrices: {counts(pf)} (unstable: spectral radius > 1, the diagonal matrices "
        f"unstable at {also_diag} of those configurations too, large gains against the FIR "
        "rate filter's delay; marginal: P = J^T K J and D = J^T C J have rank "
        f"{int(pf.p_rank.max())} of 3, eq. 3.24 with a 2 x 3 Jacobian, so one SARA joint "
        "direction has neither stiffness nor damping and drifts); continuous design and truth "
        "loops: no pole in the right half plane",
        why=why + "; unstable at most configurations at both LAURA angles"))
    ok = both[ch6.thesis_stable(both.discrete_class_full)
              & ch6.thesis_stable(both.discrete_class_diag)]
    kf = {a: float(ok[ok.laura2_deg == a].truth_kappa_per_s_full.mean()) for a in angles}
    kd = {a: float(ok[ok.laura2_deg == a].truth_kappa_per_s_diag.mean()) for a in angles}
    kr = {a: kf[a] / kd[a] for a in angles}
    kr_max, kr_all = ch6.per_angle(kr, "below")
    out.append(claim(
        "§6.2.1: where SARA was stable with the full P-PED matrices, damping worse than with "
        "the diagonal ones (mean kappa full / diagonal, the larger of the two LAURA angles)",
        "§6.2.1", "-", np.nan, kr_max,
        kind="qualitative", holds=kr_all and kr_max < 1.0,
        note="continuous truth first-mode poles at the configurations where neither discrete "
        "loop is unstable (" + ch6.angles_text(
            {a: (ok.laura2_deg == a).sum() for a in angles}, "{:.0f}")
        + f"; the full ones {ch6.verdict_counts(ok.discrete_class_full)}): mean kappa full / "
        "diagonal " + ", ".join(f"{a:g} deg {kf[a]:.3f} / {kd[a]:.3f} 1/s" for a in angles)
        + "; the null-direction drift is not damping",
        why="'worse' read as a lower mean kappa at both LAURA angles"))
    iu = unstable_share(imf)
    iu_min, iu_all = ch6.per_angle(iu, "above")
    mf = imf.delay_margin_discrete_ms
    md = imd.delay_margin_discrete_ms
    out.append(claim(
        "§6.2.2: SARA unstable with the full IM matrices of eq. 3.32 (share of the 45 deg grid "
        "where the discrete loop is unstable, the smaller of the two LAURA angles)",
        "§6.2.2, §3.4.1", "-", np.nan, iu_min, kind="qualitative",
        holds=iu_all and iu_min >= 0.5,
        note=f"discrete loop under the full IM matrices: {counts(imf)}; cause: full IM is "
        f"stable at {int((imf.discrete_class == 'stable').sum())} of {len(imf)} "
        "configurations in the discrete loop (the design model and the continuous truth "
        f"model: {int(imf.design_stable.astype(bool).sum())} and "
        f"{int(imf.truth_stable.astype(bool).sum())} not unstable); extra loop delay that "
        f"destabilises it {mf.min():.1f}-{mf.median():.1f} "
        f"ms (min-median) beyond the FIR and ZOH, against {md.min():.1f}-{md.median():.1f} ms "
        "for the diagonal IM that was used: nothing modelled (actuators of kHz bandwidth, "
        "friction, 8 beam elements, quantisation) comes near; the thesis's instability needs "
        "an unmodelled effect such as a delay of that size or joint dynamics that the "
        "'joint torque feedback' of §3.4.1 would address",
        why=why + "; unstable at most configurations at both LAURA angles"))
    both_hold = bool(pu_all and pu_min >= 0.5 and iu_all and iu_min >= 0.5)
    out.append(claim(
        "Chapter 7: SARA was unstable with the full matrices of both methods", "Chapter 7", "-",
        np.nan, float(both_hold), kind="qualitative", holds=both_hold,
        note=f"P-PED: unstable share {ch6.angles_text(pu)}; IM: {ch6.angles_text(iu)} (the "
        "§6.2.1 and §6.2.2 rows)", why=why))
    hz, zeta = ch6.STIFF_REFERENCE
    su = unstable_share(stiff)
    cm, dm = stiff.delay_margin_continuous_ms, stiff.delay_margin_discrete_ms
    n_bad = int((~ch6.thesis_stable(stiff.discrete_class)).sum())
    out.append(claim(
        "stiff PD of the deployment hold unstable in the discrete loop (share of the grid, "
        "the larger of the two LAURA angles)",
        "§6.1", "-", np.nan, ch6.per_angle(su, "below")[0], kind="finding",
        note=f"the test bed's stiff PD ({hz:g} Hz, zeta {zeta:g}; the thesis prints no values) "
        f"with the FIR rate filter: {counts(stiff)}; extra loop delay that destabilises it "
        f"{cm.min():.1f}-{cm.max():.1f} ms in continuous time, {dm.min():.1f}-{dm.max():.1f} ms "
        "beyond the FIR and ZOH in the discrete loop"
        + ("" if n_bad == 0 else f"; unstable at {n_bad} configurations, where tau_S1 is "
           "driven to its limit in the hold")))
    for a in angles:
        s = pd_[pd_.laura2_deg == a]
        out.append(claim(
            f"diagonal P-PED unstable in the discrete loop, theta_L2 = {a:g} deg (share of the "
            "grid)", "§6.2.1", "-", np.nan, _share(~ch6.thesis_stable(s.discrete_class)),
            kind="finding",
            note=f"{ch6.verdict_counts(s.discrete_class)}; the recorded decays there are "
            "torque-limited limit cycles (flag saturated in fig_6_4_6_5, left out of every "
            "Chapter 6 mean); the thesis recorded these configurations, so its loop had more "
            "margin"))
    return out


@claims_group("testbed.budget", evidence="test bed")
def testbed_claims() -> list[dict]:
    """The loss budget and the calibration band as scorecard findings."""
    full = testbed_loss_budget()
    b = full[(full.method == "im") & (full.source == "poles")]
    br = full[(full.method == "im") & (full.source == "records")]
    out = []

    def val(item, sw, a, col="peak_kappa_per_s", t=b):
        r = t[(t["item"] == item) & (t.switched == sw) & (t.laura2_deg == a)]
        return float(r[col].iloc[0])

    for a in ch6.LAURA2_DEG:
        cal, des = val("none", "off", a), val("none", "on", a)
        offs = {it: val(it, "off", a) for it in list(BUDGET_ITEMS) + ["discrete_loop"]}
        parts = ", ".join(f"{it} {v:.2f}" for it, v in offs.items())
        rec = ", ".join(f"{it} {val(it, 'off', a, t=br):.2f}" for it in BUDGET_RECORD_ONLY)
        parts += (f"; IM peak of the records, whole grid: as recorded "
                  f"{val('none', 'off', a, t=br):.2f}, simulated with one instrument effect "
                  f"off alone: {rec}")
        out.append(claim(
            f"IM peak kappa of the test bed's continuous truth poles, theta_L2 = {a:g} deg",
            "§6.2.2", "1/s", thesis.CH6_IM_KAPPA[a][0], cal, quantity="kappa",
            note=f"loss budget (testbed_loss_budget): design-equivalent plant {des:.2f}; each "
            f"addition switched off alone: {parts} (discrete_loop off = continuous); the "
            "records' fit gives about the calibrated value"))
    pr = full[(full.method == "pped") & (full.source == "records")]
    kk = ch6.measured_kappa()
    n_sat = {a: int(kk[(kk.laura2_deg == a) & (kk.method == "pped")].saturated.sum())
             for a in ch6.LAURA2_DEG}
    rb = budget_records()
    for a in ch6.LAURA2_DEG:
        n0 = int(val("none", "off", a, "n_accepted", pr))
        n1 = int(val("torque_limits", "off", a, "n_accepted", pr))
        nd = int(((rb["item"] == "torque_limits") & (rb.method == "pped") & (rb.laura2_deg == a)
                  & (rb.flag == "diverged")).sum())
        out.append(claim(
            f"P-PED grid records without the Table 2.1 torque limits, theta_L2 = {a:g} deg "
            "(share of the grid's configurations whose record no longer decays)",
            "Table 2.1, §6.2.1", "-", np.nan, (n0 - n1) / max(n0, 1), kind="finding",
            note=f"simulated records (budget_records): {nd} of {n0} overflow and {n0 - n1 - nd} "
            f"more are refused (not decaying); {n1} give a kappa, against {n_sat[a]} saturated "
            "records with the limits (fig_6_4_6_5): the torque limits are what holds the "
            "linearly unstable diagonal P-PED loops in the bounded limit cycles of the records"))
    band = calibration_band()
    adopted = band[band.adopted].iloc[0]
    # the members of ALTERNATIVES, as before issue 25 widened the band, and the adopted set
    alternatives = band[(band.family == "alternatives") | band.adopted.astype(bool)]
    comparable = alternatives[alternatives.table_2_5_max_pct <= 2.0]
    for tag, a in (("m15", -15.0), ("60", 60.0)):
        col = f"im_peak_{tag}_per_s"
        lo, hi = float(comparable[col].min()), float(comparable[col].max())
        out.append(claim(
            f"spread of the IM peak kappa over the calibrations that fit Table 2.5 within 2 %, "
            f"theta_L2 = {a:g} deg (max / min)", "§2.4.4, §6.2.2", "-", np.nan, hi / lo,
            kind="qualitative", holds=hi / lo <= 1.1,
            note=f"{len(comparable)} calibrations (calibration_band): peak {lo:.2f}-{hi:.2f} 1/s, "
            f"adopted {adopted[col]:.2f}; Table 2.5 "
            + ("pins the Chapter 6 kappa down" if hi / lo <= 1.1 else
               "cannot tell apart calibrations that predict different Chapter 6 kappa")
            + "; the adopted set is chosen on the Chapter 2 residuals, §2.4.4's suspects and "
            "the plausibility of the fitted values (joint identification), never on kappa",
            why="'determined by Chapter 2' read as a spread of at most 10 %"))
    out.append(joint_identification_claim(band))
    return out


#: Uncertainty assumed for the laboratory's IM peaks of §6.2.2 in the joint identification:
#: the scorecard's tolerance of every κ comparison (``QUANTITIES["kappa"]``, relative).
IM_PEAK_TOLERANCE = QUANTITIES["kappa"].value


def joint_identification(band: pd.DataFrame) -> dict:
    """The evidence of :func:`joint_identification_claim` from a ``calibration_band`` table.

    Returns ``table_2_5`` (members reproducing all 8 Table 2.5 averages within their
    rounding intervals), ``im_peaks`` (IM peak κ within :data:`IM_PEAK_TOLERANCE` of
    ``thesis.CH6_IM_KAPPA`` at both LAURA angles), ``plausible``, ``both`` (plausible and
    both fits), ``chapter_2_choice``: the member the adoption rule picks on Chapter 2
    evidence -- among the plausible members, the most averages within rounding, then the
    smallest rms residual (None if no member is plausible) -- and ``tied``: the plausible
    members Table 2.5 cannot tell apart from it (every residual within
    :data:`mmlib.testbed.calibrate.RESIDUAL_TOLERANCE`, the choice included), the only ones a
    Chapter 6 number may then choose among.
    """
    lab = thesis.CH6_IM_KAPPA
    tags = {a: ("m15" if a < 0 else "60") for a in ch6.LAURA2_DEG}
    im_ok = np.ones(len(band), bool)
    for a, tag in tags.items():
        im_ok &= (np.abs(band[f"im_peak_{tag}_per_s"] / lab[a][0] - 1)
                  <= IM_PEAK_TOLERANCE).to_numpy()
    t25 = (band.table_2_5_n_within_rounding == 8).to_numpy()
    plaus = band.plausible.astype(bool).to_numpy()
    names = band.calibration.to_numpy()
    cand = band[plaus].sort_values(["table_2_5_n_within_rounding", "table_2_5_rms_pct"],
                                   ascending=[False, True], kind="stable")
    choice = cand.calibration.iloc[0] if len(cand) else None
    res = [c for c in band.columns if c.startswith("residual_")]
    tied = []
    if choice is not None:
        r0 = band[band.calibration == choice][res].to_numpy()[0]
        tied = [n for n, r in zip(cand.calibration, cand[res].to_numpy())
                if np.abs(r - r0).max() <= 100 * RESIDUAL_TOLERANCE]
    return dict(table_2_5=list(names[t25]), im_peaks=list(names[im_ok]),
                plausible=list(names[plaus]), both=list(names[plaus & t25 & im_ok]),
                chapter_2_choice=choice, tied=tied)


def joint_identification_claim(band: pd.DataFrame) -> dict:
    """Issue 25: does a plausible calibration fit Table 2.5 and the laboratory's IM peaks both?

    Joint identification, stated as such: Table 2.5 within its rounding intervals
    (:func:`mmlib.testbed.calibrate.rounding_intervals`, all 8 averages) and the IM peak κ
    of §6.2.2 (``thesis.CH6_IM_KAPPA``) within :data:`IM_PEAK_TOLERANCE` at both LAURA
    angles, by a member whose fitted quantities all lie in their plausible ranges
    (:data:`mmlib.testbed.calibrate.FREE_PARAMETERS`).  The adoption rule: Chapter 2
    evidence and plausibility first; a Chapter 6 number may only choose among members that
    Chapter 2 cannot tell apart.  A finding; test bed 1.4 adopted the rule's choice
    (:data:`mmlib.testbed.calibrate.ADOPTED`), so the note says whether it still is the
    adopted set.
    """
    j = joint_identification(band)
    lab = thesis.CH6_IM_KAPPA
    tags = {a: ("m15" if a < 0 else "60") for a in ch6.LAURA2_DEG}
    row = band.set_index("calibration")

    def peaks(name):
        r = row.loc[name]
        return " / ".join(f"{r[f'im_peak_{t}_per_s']:.2f}" for t in tags.values())

    def brief(name):
        r = row.loc[name]
        return (f"{name}: Table 2.5 rms {r.table_2_5_rms_pct:.2f} %, largest "
                f"{r.table_2_5_max_pct:.2f} %, {int(r.table_2_5_n_within_rounding)} of 8 within "
                f"rounding, IM peak {peaks(name)} 1/s"
                + ("" if r.plausible else f", outside the plausible range: {r.out_of_range}"))

    adopted = band[band.adopted].calibration.iloc[0]
    best_t25 = band.sort_values("table_2_5_n_within_rounding", ascending=False,
                                kind="stable").iloc[0]
    fits_2 = band[band.table_2_5_max_pct <= 1.1]
    lo = {t: fits_2[f"im_peak_{t}_per_s"].min() for t in tags.values()}
    hi = {t: fits_2[f"im_peak_{t}_per_s"].max() for t in tags.values()}
    choice = j["chapter_2_choice"]
    note = (f"{len(band)} members (calibration_band, {int((band.family == 'wider').sum())} of "
            "the wider family); Table 2.5 within all 8 rounding intervals: "
            + (", ".join(j["table_2_5"]) or "none (at most "
               f"{int(best_t25.table_2_5_n_within_rounding)} of 8, {best_t25.calibration})")
            + "; IM peak within " + f"{IM_PEAK_TOLERANCE:.0%} of the laboratory's "
            + " / ".join(f"{lab[a][0]:.2f}" for a in tags) + " 1/s: "
            + ("; ".join(brief(n) for n in j["im_peaks"]) or "none")
            + f"; every member with a largest residual of at most 1.1 % ({len(fits_2)}) gives "
            + " and ".join(f"{lo[t]:.2f}-{hi[t]:.2f}" for t in tags.values())
            + " 1/s at -15 / 60 deg; plausible members: "
            + ("; ".join(brief(n) for n in j["plausible"]) or "none")
            + f". Adopted ({brief(adopted)}). Adoption rule, Chapter 2 and plausibility first: "
            + (f"{choice}" if choice else "no plausible member")
            + (" (the adopted set)" if choice == adopted else "" if choice is None else
               " would be chosen, not the adopted set (its Chapter 6 IM peaks differ from the "
               "adopted ones by "
               + " / ".join(f"{row.loc[choice, f'im_peak_{t}_per_s'] / row.loc[adopted, f'im_peak_{t}_per_s'] - 1:+.0%}"
                            for t in tags.values()) + ")")
            + "; other plausible members Table 2.5 cannot tell apart from it (every residual "
            f"within {100 * RESIDUAL_TOLERANCE:.2f} %): {len(j['tied']) - 1 if choice else 0}"
            + (", so no Chapter 6 number chooses. " if len(j["tied"]) <= 1 else
               ": a Chapter 6 number may choose among them. ")
            + "Plausibility rests on the stated readings of each quantity's range "
            "(calibrate.FREE_PARAMETERS; a coupler stiffer than E I / 0.05 m, say). "
            + ("Under every plausible placement of the missing compliance in this family, "
               "Table 2.5 and the laboratory's IM kappa disagree" if not j["both"] else
               "A plausible member fits both: " + ", ".join(j["both"])))
    return claim(
        "joint identification: calibrations in the plausible range that fit Table "
        "2.5 within its rounding intervals and the laboratory's IM peak kappa at both LAURA "
        "angles (number of members)", "§2.4.4, Table 2.5, §6.2.2", "-", np.nan,
        float(len(j["both"])), kind="finding", note=note,
        why=f"IM peak uncertainty {IM_PEAK_TOLERANCE:.0%}: the scorecard's tolerance of every "
        "kappa comparison (QUANTITIES['kappa']: decay rates of a reconstructed system whose "
        "geometry and gains are not all printed), the laboratory's peak being the largest of "
        "64 fitted records printed to two digits; Table 2.5 read to its printed 0.01 Hz "
        "(rounding_intervals)")


# --------------------------------------------------------------------------
# §6.2.1's other experiments, predicted (issue 13, item 7; no new records)
# --------------------------------------------------------------------------


@register("pped_special_configurations", description="§6.2.1's other experiments, predicted: "
          "share of the stiff direction in the diagonal P-PED gains, and kappa of diagonal, "
          "full and undecoupled P-PED on the design model (15 deg grid)")
def pped_special_configurations() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, stiff_share`` (share of the trace of the
    diagonal P that the stiff principal direction contributes), ``kappa_diagonal_per_s``,
    ``kappa_full_per_s``, ``kappa_undecoupled_per_s`` (gains from the diagonal of K_b and M_b,
    eq. 6.1-6.2, without decoupling; all design-model first-mode poles), ``special`` (the
    :data:`N_SPECIAL` smallest shares per LAURA angle) and for those the test bed's
    ``truth_kappa_per_s`` (continuous) and ``discrete_spectral_radius``.  A prediction; the
    test bed's records of these experiments are ``pped_other_experiments``."""
    return pped_special_study().copy()


@claims_group("testbed.pped_special")
def pped_special_claims() -> list[dict]:
    """§6.2.1 and §6.4 predicted on the design model (the records: ``ch6.other_experiments``)."""
    d = pped_special_study()
    out = []
    sp, al = d[d.special], d
    ratios = {a: float(sp[sp.laura2_deg == a].kappa_diagonal_per_s.mean()
                       / al[al.laura2_deg == a].kappa_diagonal_per_s.mean())
              for a in ch6.LAURA2_DEG}
    ratio, complete = ch6.per_angle(ratios, "above")
    sp_cls = ch6.discrete_verdicts(sp.discrete_spectral_radius)
    out.append(claim(
        "§6.2.1, §6.4: P-PED much improved where the base reaction lies along the soft "
        "directions (predicted mean kappa at the special configurations / grid mean, the "
        "smaller of the two LAURA angles)",
        "§6.2.1, §6.4", "-", np.nan, ratio, kind="qualitative",
        holds=complete and ratio >= 2.0,
        evidence="laboratory",
        note=f"design model, diagonal P-PED; per LAURA angle {ch6.angles_text(ratios, '{:.2f}x')}; "
        f"the {N_SPECIAL} configurations per LAURA angle "
        "where the stiff principal direction contributes least to the trace of P "
        f"(pped_special_configurations, stiff share {sp.stiff_share.min():.2f}-"
        f"{sp.stiff_share.max():.2f}); test bed there: continuous kappa "
        f"{sp.truth_kappa_per_s.min():.2f}-{sp.truth_kappa_per_s.max():.2f} 1/s, discrete loop "
        f"{ch6.verdict_counts(sp_cls)}; the records: ch6.other_experiments",
        why="'much improved' read as at least twice the grid mean at both LAURA angles"))
    mins = al.groupby("laura2_deg").stiff_share.min()
    out.append(claim(
        "§6.2.1: in certain SARA configurations the base reaction forces are primarily aligned "
        "with the 'soft' translational direction (smallest share of the stiff direction in the "
        "diagonal P-PED gains, the larger over the two LAURA angles)", "§6.2.1", "-", np.nan,
        float(mins.max()), kind="qualitative", holds=bool(mins.max() < 0.5),
        note="design model, 15 deg grid (pped_special_configurations): smallest stiff share "
        + ", ".join(f"{a:g} deg {v:.2f}" for a, v in mins.items())
        + f"; over the whole grid the median is {al.stiff_share.median():.2f}",
        why="'primarily aligned with the soft directions' read as a stiff share below one half"))
    rus = {a: float(g.kappa_undecoupled_per_s.mean() / g.kappa_diagonal_per_s.mean())
           for a, g in al.groupby("laura2_deg")}
    uworse = {a: float((g.kappa_undecoupled_per_s < g.kappa_diagonal_per_s).mean())
              for a, g in al.groupby("laura2_deg")}
    ru, complete = ch6.per_angle(rus, "below")
    out.append(claim(
        "§6.2.1: gains from K_b without decoupling the base translations worse than the "
        "decoupled ones (predicted mean kappa undecoupled / decoupled, the larger of the two "
        "LAURA angles)", "§6.2.1", "-", np.nan,
        ru, kind="qualitative", holds=complete and ru < 1.0, evidence="laboratory",
        note="design model, diagonal P-PED from the diagonals of the Guyan-reduced M_b and K_b "
        "(eq. 6.1-6.2) as if x and y were principal, 15 deg grid; mean kappa undecoupled / "
        "decoupled: " + ", ".join(
            f"{a:g} deg {g.kappa_undecoupled_per_s.mean():.3f} / "
            f"{g.kappa_diagonal_per_s.mean():.3f} 1/s" for a, g in al.groupby("laura2_deg"))
        + "; undecoupled worse at " + ch6.angles_text(uworse, "{:.0%}")
        + " of the configurations; §6.2.1 reports experiments from K_b,-15 and from K_b,60; "
        "the records: ch6.other_experiments",
        why="'worse' read as a lower mean kappa at both LAURA angles"))
    return out


# --------------------------------------------------------------------------
# the two-gauge strain-energy reconstruction against the truth model
# --------------------------------------------------------------------------


@register("strain_energy_reconstruction", description="the two-gauge strain energy of the "
          "Chapter 6 analysis against the truth model's link strain energy (error in V and "
          "in kappa) on simulated deployment responses")
def strain_energy_reconstruction() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method, V_err_median_pct, V_err_max_pct,
    kappa_truth_per_s, kappa_gauges_per_s, kappa_err_pct``.

    :func:`mmlib.testbed.experiments.strain_energy_check` at each of
    :data:`RECONSTRUCTION_CASES`: ``V_gauges / V_truth - 1`` from
    :data:`RECONSTRUCTION_T0_S` after the switch (median and largest absolute value), and κ
    fitted to each energy with the compendium's window.
    """
    return reconstruction_study().copy()


# --------------------------------------------------------------------------
# how far another machine's rounding moves a record (the regeneration tolerances)
# --------------------------------------------------------------------------


@register("regeneration_ensemble", description="records of every series regenerated with "
          "their inputs jittered by 1e-12 (another machine's rounding, emulated) and with a "
          "1 % gain error: largest difference of every channel, kappa and impact fit")
def regeneration_ensemble() -> pd.DataFrame:
    """:func:`mmlib.testbed.sensitivity.sensitivity_ensemble` on its default sample.

    ``record, kind, series, method, laura2_deg, member, perturbation, rel, quantity,
    unit, value, difference, flag_changed``.
    """
    return regeneration_ensemble_study().copy()


@register("regeneration_sensitivity", description="per regime and quantity: the "
          "largest spread of the jitter ensemble, the tolerance of `python -m mmlib "
          "testbed --check`, and the difference a 1 % gain error makes")
def regeneration_sensitivity() -> pd.DataFrame:
    """:func:`mmlib.testbed.sensitivity.tolerance_table` of :func:`regeneration_ensemble`.

    ``kind, quantity, unit, records, members, spread, spread_median, resolution,
    derived_tolerance, tolerance, gain_error_min, gain_error_max,
    gain_error_detected_share``.
    """
    return regeneration_tolerances()
