"""Beyond the thesis: the open questions of Chapter 7, answered with the validated model.

Registered tables
-----------------
``zeta_sweep``
    IM eigenvalue κ for the damping ratios of :data:`mmlib.ZETAS` on
    VS1-VS4 (5 deg), OLS (15 deg) and LAURA-SARA (45 deg, design model, both
    LAURA angles of the experiments), and IM with Den Hartog's absorber
    tuning (frequency ``1/(1+mu)``, ``zeta_DH(mu)``, ``mu`` per configuration,
    :func:`mmlib.tuning.effective_mass_ratio`), each with the peak joint
    excursion and rate of the release of §5.1.2 (the joint motion §5.1.2
    trades against κ; :func:`mmlib.studies.beyond.zeta_pareto` gives the
    Pareto front per system).
``im_retuning``
    IM as designed (locked tuning), retuned to its own closed-loop dominant
    frequency (the fixed point, :func:`mmlib.tuning.im_fixed_point_batch`),
    at the oracle tuning scale (:func:`mmlib.tuning.im_best_scale`, searched
    on the κ it is judged by: an upper reference, not a scheme), and
    retuned online from the joint encoder (:func:`mmlib.tuning.im_online`,
    time-history κ beside the same simulation with fixed gains, flagged
    where the estimate ended at a limit of the tuning scale, with the share
    of the strain energy the first-mode pole holds in the fit window), OLS
    and LAURA-SARA; means are compared over common sets
    (:func:`mmlib.studies.beyond.retuning_summary`,
    :func:`mmlib.studies.beyond.online_summary`).
``damping_bound``
    The best decentralised joint PD found (:func:`mmlib.bounds.damping_bound_batch`,
    a lower bound on the optimum): the slowest strain-carrying pole's κ within IM's
    peak joint torque, with the first-mode κ of the same gains, the search's quality,
    IM and P-PED as fractions of it, VS1-VS4, OLS, LAURA-SARA; a coupled
    output-feedback reference (full P, D on the same encoders, same torque) on a
    coarse OLS subset.
``configuration_choice``
    Per manipulator and method the best configuration of the grid (angles
    and κ), and beside it the configuration each prediction map picks, its
    true κ, the regret against the best and the overlap of the top 10 %.
``den_hartog_check``
    Appendix B's frequency ratio against Den Hartog's ``1/(1+mu)`` over a
    range of mass ratios (analytic identity, eq. B.5-B.8).

The online retuning (item 2b) is simulated on a coarser subset
(:data:`ONLINE_OLS_STEP_DEG`, :data:`ONLINE_LS_STEP_DEG`) with
:func:`mmlib.tuning.im_online`.

``csd_methods``, ``csd_methods_r2``
    Inertial damping (after Lew and Trudnowski) and Sharf's method
    (:mod:`mmlib.methods`) at IM's total peak joint torque (every joint, the same
    samples), with each release's peak joint excursion and rate, beside IM, on OLS and
    LAURA-SARA, in two informations (``information``): ``ideal``, the feedback of the exact
    state, and ``measured``, the same feedback of the state a Kalman filter estimates from
    the joint encoders and the links' strain gauges (:mod:`mmlib.observers`, started at
    zero at the release), scaled again to the same torque; IM needs no estimator (its
    measured rows repeat the ideal ones).  ``common``: the configurations where every
    method has a result in that information; ``common_all``: in both (the set over which
    the means of the claims are taken).  The r² of CM, ADM and MIM against each, per
    information.
``csd_observer_sensitivity``
    The measured information of ``csd_methods`` (inertial damping, Sharf's method) for
    each process-noise intensity of the Kalman filter in
    :data:`mmlib.studies.beyond.CSD_ACCEL_NOISES` (the
    filter's allowance for model error, :data:`mmlib.observers.ACCEL_NOISE`, not given by
    the thesis), on OLS where both angles are multiples of 90 deg and LAURA-SARA at the
    LAURA elbow at -15 deg, the SARA shoulder at -180 and 0 deg; the ideal κ beside.

Scorecard group ``beyond`` (kind ``finding``).

References
----------
Van Vliet (1997), Chapter 1, §3.4, §5.1-5.2, §6.3, Chapter 7, Appendix B.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..studies.beyond import (BOUND_LS_STEP_DEG, BOUND_OLS_STEP_DEG, BOUND_VS_STEP_DEG,
                              CSD_LS_STEP_DEG, CSD_OLS_STEP_DEG, IM_ZETA, LQR_STEP_DEG,
                              LS_LAURA2_DEG, LS_STEP_DEG, OLS_STEP_DEG, ONLINE_LS_STEP_DEG,
                              ONLINE_OLS_STEP_DEG, TOP_SHARE, VS_STEP_DEG, VS_SYSTEMS, ZETAS,
                              best_zeta, bound_results, choice_results,
                              csd_observer_sensitivity, csd_observer_summary, csd_r2_results,
                              csd_results, den_hartog_rows, online_summary, retuning_results,
                              retuning_summary, zeta_pareto, zeta_results)
from ..studies.chapter6 import TRUNCATION
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["VS_STEP_DEG", "OLS_STEP_DEG", "LS_STEP_DEG", "LS_LAURA2_DEG", "BOUND_VS_STEP_DEG",
           "BOUND_OLS_STEP_DEG", "BOUND_LS_STEP_DEG", "LQR_STEP_DEG", "ONLINE_OLS_STEP_DEG",
           "ONLINE_LS_STEP_DEG", "CSD_OLS_STEP_DEG", "CSD_LS_STEP_DEG", "TOP_SHARE", "zeta_results", "retuning_results",
           "bound_results", "choice_results", "zeta_pareto", "retuning_summary", "online_summary"]


@register("zeta_sweep", description="IM kappa over the damping ratio zeta (VS1-VS4, OLS, "
          "LAURA-SARA) and IM with Den Hartog's absorber tuning")
def zeta_sweep() -> pd.DataFrame:
    """``system, theta_r_deg | laura2_deg, theta_s1_deg, theta_s2_deg, tuning, zeta, mu_eff,
    zeta_den_hartog, peak_excursion_rad, peak_rate_rad_per_s, kappa_per_s``."""
    return zeta_results().copy()


@register("den_hartog_check", description="Appendix B (eq. B.5-B.8) frequency ratio and damping "
          "against Den Hartog's absorber optimum")
def den_hartog_check() -> pd.DataFrame:
    """``mu, ratio_appendix_b, ratio_den_hartog, zeta_appendix_b, zeta_den_hartog``."""
    return den_hartog_rows()


# --------------------------------------------------------------------------
# retuning
# --------------------------------------------------------------------------


@register("im_retuning", description="IM kappa as designed, retuned to its closed-loop dominant "
          "frequency (fixed point), at the oracle tuning scale and retuned online, OLS and "
          "LAURA-SARA")
def im_retuning() -> pd.DataFrame:
    """``system, [laura2_deg,] theta_s1_deg, theta_s2_deg, kappa_fixed_per_s,
    kappa_fixed_point_per_s, fixed_point_scale, fixed_point_converged,
    kappa_oracle_scale_per_s, oracle_scale, kappa_designed_th_per_s, kappa_online_per_s,
    online_final_scale, kappa_designed_fit_window_per_s, first_mode_share_release,
    first_mode_share_fit_start, first_mode_share_fit_end, first_mode_share_ch6_release,
    online_updates, online_at_limit``."""
    return retuning_results().copy()


# --------------------------------------------------------------------------
# the bound
# --------------------------------------------------------------------------


@register("damping_bound", description="The best decentralised joint PD found at IM's peak joint "
          "torque (slowest strain-carrying pole; a lower bound on the optimum), with the search's "
          "quality, IM and P-PED as fractions of it, and a coupled output-feedback reference on "
          "the same encoders (OLS 90 deg)")
def damping_bound() -> pd.DataFrame:
    """``system, configuration columns, kappa_best_per_s`` (slowest strain-carrying pole of
    the best gains found), ``kappa_best_first_mode_per_s`` (first-mode pole of the same gains),
    ``best_from_start, best_plant`` (whose plant's search won: IM's joints or P-PED's),
    ``plant_margin`` (the winner's κ over the other plant's best, minus 1; NaN with one plant),
    ``torque_budget_Nm`` (IM's peak torque), ``best_torque_ratio,
    best_at_torque_limit, search_starts, search_starts_dropped, search_spread`` (relative
    spread of the starts' compass end points), ``polish_gain, kappa_im_per_s,
    kappa_im_slowest_per_s, kappa_<pped>[_slowest]_per_s, <method>_fraction`` (slowest-strain
    kappa over the best found), ``<pped>_torque_ratio, kappa_coupled_per_s,
    kappa_coupled_first_mode_per_s, coupled_torque_ratio, decentralised_fraction``."""
    return bound_results().copy()


# --------------------------------------------------------------------------
# where to put the micro-manipulator
# --------------------------------------------------------------------------


@register("configuration_choice", description="The configuration each prediction map picks, "
          "its true kappa, the regret against the best and the top-10 % overlap")
def configuration_choice() -> pd.DataFrame:
    """``system, [laura2_deg,] method, map, pick_*, kappa_pick_per_s, best_*, kappa_best_per_s,
    regret, n_top, top10_overlap``."""
    return choice_results().copy()


# --------------------------------------------------------------------------
# the Chapter 1 methods
# --------------------------------------------------------------------------


@register("csd_methods", description="Chapter 1 methods (inertial damping, Sharf's method) at "
          "IM's total peak joint torque beside IM, with peak joint excursion and rate, OLS and "
          "LAURA-SARA, with the exact state (ideal) and with the state estimated from the "
          "encoders and strain gauges (measured) (eigenvalue kappa; common: every method has "
          "a result there)")
def csd_methods() -> pd.DataFrame:
    """``system, theta_s1_deg, theta_s2_deg, method, kappa_per_s, gain, scale,
    peak_torque_Nm, torque_budget_Nm, peak_excursion_rad, peak_rate_rad_per_s, matched,
    stable, laura2_deg, information, common, common_all``."""
    return csd_results().copy()


@register("csd_methods_r2", description="r2 of CM, ADM and MIM against IM, inertial damping and "
          "Sharf's method, OLS and LAURA-SARA, ideal and measured information")
def csd_methods_r2() -> pd.DataFrame:
    """``system, [laura2_deg,] map, method, r2, information``."""
    return csd_r2_results().copy()


@register("csd_observer_sensitivity", description="Chapter 1 methods from the encoders and "
          "strain gauges (measured information of csd_methods) for each process-noise "
          "intensity of the Kalman filter (not given by the thesis), OLS and LAURA-SARA "
          "subsets, with the ideal kappa beside")
def csd_observer_sensitivity_table() -> pd.DataFrame:
    """``system, laura2_deg, theta_s1_deg, theta_s2_deg, method, accel_noise, kappa_per_s,
    scale, matched, stable, kappa_ideal_per_s``."""
    return csd_observer_sensitivity().copy()


# --------------------------------------------------------------------------
# claims
# --------------------------------------------------------------------------
@claims_group("beyond")
def beyond_claims() -> list[dict]:
    """Findings of notebook 08 (no printed thesis value: kind ``finding``)."""
    out = []
    dh = den_hartog_check()
    err = float(np.abs(dh.ratio_appendix_b / dh.ratio_den_hartog - 1).max())
    out.append(claim("Appendix B frequency tuning equals Den Hartog's 1/(1+mu) (largest relative "
                     "difference over mu = 0.01-4)", "App. B eq. B.5-B.8", "-", np.nan, err,
                     kind="finding", note="analytic identity; the damping differs: "
                     "zeta_B = sqrt(mu/(1+mu)) > Den Hartog's"))
    z = zeta_results()
    bz = best_zeta(z)
    zp = zeta_pareto(z)
    systems = tuple(VS_SYSTEMS) + ("OLS", "LAURA-SARA")
    best_at, low_share, falls = {}, {}, {}
    for s in systems:
        sub = bz[bz.system == s].set_index("zeta")
        best = float(sub.mean_kappa_per_s.idxmax())
        best_at[s] = best
        low_share[s] = float(sub.mean_kappa_per_s.loc[min(ZETAS)] / sub.mean_kappa_per_s.max())
        ratio = float(sub.mean_kappa_per_s.loc[IM_ZETA] / sub.mean_kappa_per_s.max())
        pz = zp[zp.system == s].sort_values("zeta")
        falls[s] = bool((np.diff(pz.mean_peak_excursion_rad.to_numpy()) < 0).all())
        front = ", ".join(f"{x:g}" for x in pz.zeta[pz.pareto])
        exc = pz.set_index("zeta").mean_peak_excursion_rad
        out.append(claim(f"{s}: mean IM kappa at zeta = 0.5 as a share of the best zeta's "
                         f"(best zeta {best:g})", "§5.1.2, Ch. 7", "-", np.nan, ratio,
                         kind="finding", note=(
                             "zeta in " + ", ".join(f"{x:g}" for x in ZETAS) + f"; means over "
                             f"the {int(sub.configurations.iloc[0])} of "
                             f"{int(sub.configurations_all.iloc[0])} configurations where every "
                             f"zeta has a kappa; Pareto-efficient zeta (mean kappa up, mean peak "
                             f"joint excursion of the release down): {front}; mean peak joint "
                             f"excursion {exc.loc[min(ZETAS)]:.3f} rad at zeta "
                             f"{min(ZETAS):g}, {exc.loc[IM_ZETA]:.3f} rad at 0.5")))
    n_low = sum(best_at[s] == min(ZETAS) for s in systems)
    out.append(claim("§5.1.2: 'the best damping is expected as zeta -> 0' (the best mean IM kappa "
                     "of the sweep at its smallest zeta, every system)", "§5.1.2, §3.4.1", "-",
                     np.nan, n_low, kind="qualitative", holds=n_low == len(systems),
                     note="the thesis used zeta = 0.5 on every system (§5.1.2 for VS1-VS4, "
                     "§6.2.2 for OLS and the experiments); reproduced value: systems (of "
                     f"{len(systems)}) whose best mean eigenvalue kappa is at zeta = "
                     f"{min(ZETAS):g}; best zeta " + ", ".join(
                         f"{s} {best_at[s]:g}" for s in systems) + f"; at zeta {min(ZETAS):g} "
                     "the mean kappa is " + ", ".join(f"{low_share[s]:.0%}" for s in systems) +
                     " of the best; cause: the expectation comes from g(mu, zeta) of eq. 3.30, "
                     "the power absorbed from a base held in steady oscillation at amplitude Y, "
                     "which grows without bound as zeta -> 0 at mu = 1; in a free decay the base "
                     "is not held, and a lightly damped absorber splits the mode into two lightly "
                     "damped poles, so the first-mode kappa falls with zeta below its best"))
    n_falls = sum(falls.values())
    out.append(claim("§5.1.2: 'larger values of zeta are required to limit the magnitude of "
                     "micro-manipulator joint motions' (mean peak joint excursion of the release "
                     "falls as zeta rises, every system)", "§5.1.2, §3.4.1", "-", np.nan,
                     n_falls, kind="qualitative", holds=n_falls == len(systems),
                     note=f"reproduced value: systems (of {len(systems)}) where it falls at "
                     "every step of the sweep; release of §5.1.2 (1 cm), peaks over "
                     "the first 10 locked periods; below the best-kappa zeta a smaller zeta "
                     "costs both kappa and joint motion (off the Pareto front)"))
    im = z[z.tuning == "im"]
    d = z[z.tuning == "den_hartog"]
    for s in ("OLS", "LAURA-SARA"):
        r = float(d[d.system == s].kappa_per_s.mean() /
                  im[(im.system == s) & (im.zeta == IM_ZETA)].kappa_per_s.mean())
        out.append(claim(f"{s}: mean kappa of Den Hartog tuning / IM (zeta 0.5)", "Ch. 7", "-",
                         np.nan, r, kind="finding",
                         note="mu per configuration from the locked first mode"))
    rt = retuning_results()
    o = rt[rt.system == "OLS"]
    c = o[(o.theta_s1_deg == 0) & (o.theta_s2_deg == 0)].iloc[0]
    out.append(claim("OLS IM at (0, 0): kappa at the oracle tuning scale / as designed",
                     "§5.2.2, Ch. 7", "-", np.nan,
                     float(c.kappa_oracle_scale_per_s / c.kappa_fixed_per_s), kind="finding",
                     note=f"oracle scale {c.oracle_scale:g} of the locked frequency, the best of "
                     "0.30-1.50 found by searching the kappa it is judged by (no scheme on the "
                     "manipulator can measure it)"))
    for col, lab in (("kappa_fixed_per_s", "as designed"),
                     ("kappa_fixed_point_per_s", "at the fixed point"),
                     ("kappa_oracle_scale_per_s", "at the oracle tuning scale")):
        out.append(claim(f"OLS IM {lab}: kappa at (0, 0) as a share of the grid's peak",
                         "§5.2.2, Ch. 7", "-", np.nan, float(c[col] / o[col].max()),
                         kind="finding", note=f"truncated below {TRUNCATION:.0%} "
                         "(mmlib.results.ch7.TRUNCATION)" + (
                             "; no fixed point at (0, 0): retuning drifts and did not converge"
                             if not np.isfinite(c[col]) else "")))
    rs = retuning_summary(rt.assign(laura2_deg=np.nan))  # pooled over the LAURA angles
    for _, r in rs.iterrows():
        note = (f"means over the {r.common} of {r.configurations} configurations where the fixed "
                f"point converged (and every variant has a kappa); left out {r.left_out}, where "
                f"IM as designed has mean kappa {r.mean_kappa_designed_left_out_per_s:.3f} 1/s "
                f"against {r.mean_kappa_designed_per_s:.3f} 1/s on the common set")
        out.append(claim(f"{r.system}: mean kappa at the fixed point of retuning / as designed "
                         "(common set)", "§5.2.2, Ch. 7", "-", np.nan,
                         float(r.mean_kappa_fixed_point_per_s / r.mean_kappa_designed_per_s),
                         kind="finding", note=note))
        out.append(claim(f"{r.system}: mean kappa at the oracle tuning scale / as designed "
                         "(common set)", "§5.2.2, Ch. 7", "-", np.nan,
                         float(r.mean_kappa_oracle_scale_per_s / r.mean_kappa_designed_per_s),
                         kind="finding", note=note + "; the oracle scale is searched on the "
                         "kappa it is judged by, an upper reference, not a scheme"))
    osum = online_summary(rt, by=["system"])
    for _, r in osum.iterrows():
        out.append(claim(f"{r.system}: mean time-history kappa with online retuning / with the "
                         "gains as designed (pairs where the estimate stayed off its limits)",
                         "§5.2.2, Ch. 7", "-", np.nan, float(r.ratio), kind="finding",
                         note=f"{r.judged} of the {r.with_reference} configurations with both "
                         f"time-history kappa ({r.simulated} simulated; the fit refused the "
                         f"online record at {r.simulated - r.fitted}); left out: "
                         f"{r.at_limit} where the estimate ended within 5 % of a limit of the "
                         f"tuning scale (the limit, not the estimator, set the gains); with them "
                         f"the ratio would be {r.ratio_with_limit:.2f}" + (
                             "; this window's kappa measures the lightly damped higher modes, "
                             "not the first-mode pole (next row)" if r.system == "LAURA-SARA"
                             else "")))
    ls = osum[osum.system == "LAURA-SARA"].iloc[0]
    out.append(claim("LAURA-SARA: designed time-history kappa of the online window / kappa of "
                     "the first-mode pole (median)", "§5.2.2, §6.2.2, §4.4", "-", np.nan,
                     float(ls.median_th_over_first_mode), kind="finding",
                     note=f"{ls.with_reference} configurations; the first-mode pole holds a "
                     f"median {ls.median_first_mode_share_release:.0%} of the strain energy at "
                     f"this release (1 cm of y_S0 with x_S0 and theta_S0 held at zero), "
                     f"{ls.median_first_mode_share_fit_start:.0%} at the start of the online "
                     f"window (4 locked periods) and {ls.median_first_mode_share_fit_end:.0%} at "
                     f"its end (30), against {ls.median_first_mode_share_ch6_release:.0%} at the "
                     "release of ch6_predicted (y_S0 alone); the Chapter 5 window refuses "
                     f"{ls.fit_window_refused} of the {ls.with_reference} records (a lightly "
                     "damped mode never dies out); so the online time-history kappa measures the "
                     "lightly damped higher modes IM leaves, not the first-mode pole of the "
                     "simulated release kappa of 06: the gap is the release and the window"))
    out.append(claim("OLS: share of configurations where retuning to the closed-loop frequency "
                     "converges to a fixed point", "§5.2.2, Ch. 7", "-", np.nan,
                     float(o.fixed_point_converged.mean()), kind="finding"))
    from ..studies.beyond import OUTPUT_FEEDBACK_STEP_DEG, bound_appendix_b_check

    b = bound_results()
    for s in ("VS1", "VS2", "VS3", "VS4", "OLS", "LAURA-SARA"):
        sb = b[b.system == s]
        fin = sb.search_spread.dropna()
        out.append(claim(
            f"{s}: mean IM slowest-strain kappa as a fraction of the best decentralised PD "
            "found at IM's peak joint torque", "Ch. 7", "-", np.nan,
            float(sb.im_fraction.mean()), kind="finding",
            note=f"the best found is a lower bound on the optimum, so the fraction is an upper "
            f"bound on IM's share; IM within 90 % of it at {(sb.im_fraction >= 0.9).mean():.0%} "
            f"of the {len(sb)} configurations; the best found at the torque limit at "
            f"{sb.best_at_torque_limit.mean():.0%}, mean peak torque "
            f"{sb.best_torque_ratio.mean():.2f} of IM's; {int(sb.search_starts.median())} "
            f"starts per configuration, median spread of their end points {fin.median():.0%}; "
            f"mean best found {sb.kappa_best_per_s.mean():.3g} 1/s (first-mode pole of the same "
            f"gains {sb.kappa_best_first_mode_per_s.mean():.3g} 1/s)"))
    oc = b[b.kappa_coupled_per_s.notna()]
    if len(oc):
        out.append(claim(
            "OLS: mean best decentralised PD found as a fraction of coupled output feedback of "
            "the same encoders (full P, D) at the same torque", "Ch. 7", "-", np.nan,
            float(oc.decentralised_fraction.mean()), kind="finding",
            note=f"{len(oc)} configurations (both angles multiples of "
            f"{OUTPUT_FEEDBACK_STEP_DEG:g} deg); the coupled search starts from the decentralised "
            f"best, so the fraction is at most 1; at 1 (coupling gains nothing found) at "
            f"{(oc.decentralised_fraction >= 1 - 1e-6).mean():.0%}"))
    ab = bound_appendix_b_check()
    out.append(claim(
        "the search of the decentralised-PD table reaches the analytic optimum of Appendix B "
        "on the 2-DOF absorber (the smallest ratio found / analytic)", "Appendix B, eq. B.5-B.8",
        "-", np.nan, float(ab.ratio.min()), kind="qualitative",
        holds=bool(((ab.ratio >= 0.999) & (ab.ratio <= 1 + 1e-6)).all()),
        note="mass ratios " + ", ".join(f"{m:g}" for m in ab.mu) + "; the compass search alone "
        "stops at " + ", ".join(f"{r:.0%}" for r in ab.kappa_compass_per_s
                                / ab.kappa_analytic_per_s) + " (the optimum is a kink where "
        "the poles coalesce); the Nelder-Mead polish reaches it"))
    csa = csd_results()
    cs = csa[csa.information == "ideal"]
    for sname in ("OLS", "LAURA-SARA"):
        sc = cs[cs.system == sname]
        common = sc[sc.common]
        means = common.groupby("method").kappa_per_s.mean()
        n_common = len(common.drop_duplicates(["laura2_deg", "theta_s1_deg", "theta_s2_deg"]))
        n_all = len(sc.drop_duplicates(["laura2_deg", "theta_s1_deg", "theta_s2_deg"]))
        for meth in ("inertial", "sharf"):
            ok = sc[sc.method == meth]
            out.append(claim(f"{sname}: mean kappa of {meth} at IM's total peak joint torque / "
                             "IM's", "Ch. 1, Ch. 7", "-", np.nan,
                             float(means[meth] / means["im"]), kind="finding",
                             note=f"design rule of mmlib.methods; budget met and stable at "
                             f"{(ok.matched & ok.stable).mean():.0%} of the configurations "
                             f"(others withheld); means over the {n_common} of {n_all} "
                             "configurations where every method has a result"))
    keys = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    for sname in ("OLS", "LAURA-SARA"):
        sc = csa[(csa.system == sname) & csa.common_all]
        n_common = len(sc.drop_duplicates(keys))
        n_all = len(csa[csa.system == sname].drop_duplicates(keys))
        mean = sc.groupby(["information", "method"]).kappa_per_s.mean()
        for meth in ("inertial", "sharf"):
            ok = csa[(csa.system == sname) & (csa.information == "measured") &
                     (csa.method == meth)]
            out.append(claim(f"{sname}: mean kappa of {meth} from the encoders and strain "
                             "gauges (Kalman filter) / with the exact state, both at IM's total "
                             "peak joint torque", "Ch. 1, §2.5, Ch. 7", "-", np.nan,
                             float(mean[("measured", meth)] / mean[("ideal", meth)]),
                             kind="finding",
                             note=f"mmlib.observers, started at zero at the release; budget met "
                             f"and stable at {(ok.matched & ok.stable).mean():.0%} of the "
                             f"configurations (others withheld); means over the {n_common} of "
                             f"{n_all} configurations where every method has a result with "
                             "both informations"))
            out.append(claim(f"{sname}: mean kappa of {meth} from the encoders and strain "
                             "gauges at IM's total peak joint torque / IM's", "Ch. 1, §2.5, Ch. 7",
                             "-", np.nan,
                             float(mean[("measured", meth)] / mean[("measured", "im")]),
                             kind="finding", note=f"IM needs no estimator; means over the "
                             f"{n_common} of {n_all} configurations where every method has a "
                             "result with both informations"))
    from ..studies.beyond import CSD_ACCEL_NOISE as ACCEL_NOISE
    for (sname, meth), sm in csd_observer_summary().groupby(["system", "method"], sort=False):
        n_cfg = int(sm.compared.iloc[0])
        if n_cfg == 0:
            continue
        ratio = sm.set_index("accel_noise").ratio
        out.append(claim(f"{sname}: range over the Kalman filter's process noise of the mean "
                         f"kappa of {meth} from the encoders and strain gauges / with the exact "
                         "state (largest - smallest)", "Ch. 1, §2.5, Ch. 7", "-", np.nan,
                         float(ratio.max() - ratio.min()), kind="finding",
                         note="process noise not given by the thesis (mmlib.observers."
                         "ACCEL_NOISE, default " + f"{ACCEL_NOISE:g}" + "); ratio "
                         + ", ".join(f"{r:.3g} at {a:g}" + (" (default)" if a == ACCEL_NOISE
                                                            else "")
                                     for a, r in ratio.items())
                         + f"; means over the {n_cfg} configurations of the subset ("
                         + ("both angles multiples of 90 deg" if sname == "OLS" else
                            "theta_L2 -15 deg, theta_S1 -180 and 0 deg, theta_S2 on the 90 deg "
                            "grid") + ") with a result at every noise and with the exact state"))
    cr = csd_r2_results()
    cr = cr[cr.information == "ideal"]
    for sname in ("OLS", "LAURA-SARA"):
        for meth in ("inertial", "sharf"):
            best = cr[(cr.system == sname) & (cr.method == meth)].sort_values("r2").iloc[-1]
            out.append(claim(f"{sname}: best map r2 against {meth} ({best['map']})",
                             "Ch. 1, Ch. 7", "-", np.nan, float(best.r2), kind="finding",
                             note="LAURA-SARA: the better of the two LAURA angles"
                             if sname == "LAURA-SARA" else ""))
    ch = choice_results()
    for s, meth in [(x, "im") for x in tuple(VS_SYSTEMS) + ("OLS", "LAURA-SARA")] + [
            ("OLS", "pped_a")]:
        sc = ch[(ch.system == s) & (ch.method == meth)]
        mim = sc[sc["map"] == "mim"].sort_values("regret").iloc[-1]
        cm = sc[(sc["map"] == "cm") & (sc.laura2_deg.isna() if s != "LAURA-SARA"
                                       else sc.laura2_deg == mim.laura2_deg)].iloc[0]
        keys = ["theta_r_deg"] if s.startswith("VS") else ["theta_s1_deg", "theta_s2_deg"]
        at = (lambda r, p: f"theta_r = {r[p + keys[0]]:g} deg" if len(keys) == 1 else
              "(theta_S1, theta_S2) = (" + ", ".join(f"{r[p + k]:g}" for k in keys) + ") deg")
        worst = (f" (worst LAURA angle, theta_L2 = {mim.laura2_deg:g} deg)"
                 if s == "LAURA-SARA" else "")
        out.append(claim(f"{s} {meth}: regret of the MIM's pick{worst}",
                         "§5.1.3, §6.3.2, Ch. 7", "-", np.nan, float(mim.regret),
                         kind="finding", note=(
                             f"best configuration {at(mim, 'best_')} with kappa "
                             f"{mim.kappa_best_per_s:.3f} 1/s; the MIM picks {at(mim, 'pick_')} "
                             f"(kappa {mim.kappa_pick_per_s:.3f} 1/s), top-10 % overlap "
                             f"{mim.top10_overlap:.0%} of {int(mim.n_top)}; the CM's pick loses "
                             f"{cm.regret:.0%}")))
    return out
