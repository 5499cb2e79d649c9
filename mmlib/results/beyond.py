"""Beyond the thesis: the open questions of Chapter 7, answered with the validated model.

Registered tables
-----------------
``zeta_sweep``
    IM eigenvalue κ for the damping ratios of :data:`mmlib.ZETAS` on
    VS1-VS4 (5 deg), OLS (15 deg) and LAURA-SARA (45 deg, design model, both
    LAURA angles of the experiments), and IM with Den Hartog's absorber
    tuning (frequency ``1/(1+mu)``, ``zeta_DH(mu)``, ``mu`` per configuration,
    :func:`mmlib.tuning.effective_mass_ratio`).
``im_retuning``
    IM as designed (locked tuning), retuned to its own closed-loop dominant
    frequency (the fixed point, :func:`mmlib.tuning.im_fixed_point_batch`),
    at the best tuning scale (:func:`mmlib.tuning.im_best_scale`), and
    retuned online from the joint encoder (:func:`mmlib.tuning.im_online`,
    time-history κ beside the same simulation with fixed gains), OLS and
    LAURA-SARA.
``damping_bound``
    The largest eigenvalue κ of decentralised joint PD
    (:func:`mmlib.bounds.damping_bound_batch`) with IM and P-PED as
    fractions of it, VS1-VS4, OLS, LAURA-SARA; a full-state LQR reference
    with IM's peak torque on a coarse OLS subset.
``configuration_choice``
    The configuration each prediction map picks, its true κ, the regret
    against the best configuration and the overlap of the top 10 %.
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
    LAURA-SARA (``common``: the configurations where every method has a result, over
    which the means of the claims are taken), and the r² of CM, ADM and MIM against each.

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
                              best_zeta, bound_results, choice_results, csd_r2_results,
                              csd_results, den_hartog_rows, retuning_results, zeta_results)
from ..studies.chapter6 import TRUNCATION
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["VS_STEP_DEG", "OLS_STEP_DEG", "LS_STEP_DEG", "LS_LAURA2_DEG", "BOUND_VS_STEP_DEG",
           "BOUND_OLS_STEP_DEG", "BOUND_LS_STEP_DEG", "LQR_STEP_DEG", "ONLINE_OLS_STEP_DEG",
           "ONLINE_LS_STEP_DEG", "CSD_OLS_STEP_DEG", "CSD_LS_STEP_DEG", "TOP_SHARE", "zeta_results", "retuning_results",
           "bound_results", "choice_results"]


@register("zeta_sweep", description="IM kappa over the damping ratio zeta (VS1-VS4, OLS, "
          "LAURA-SARA) and IM with Den Hartog's absorber tuning")
def zeta_sweep() -> pd.DataFrame:
    """``system, theta_r_deg | laura2_deg, theta_s1_deg, theta_s2_deg, tuning, zeta, mu_eff,
    zeta_den_hartog, kappa_per_s``."""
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
          "frequency (fixed point) and at the best tuning scale, OLS and LAURA-SARA")
def im_retuning() -> pd.DataFrame:
    """``system, [laura2_deg,] theta_s1_deg, theta_s2_deg, kappa_fixed_per_s,
    kappa_fixed_point_per_s, fixed_point_scale, fixed_point_converged,
    kappa_best_scale_per_s, best_scale``."""
    return retuning_results().copy()


# --------------------------------------------------------------------------
# the bound
# --------------------------------------------------------------------------


@register("damping_bound", description="Largest eigenvalue kappa of decentralised joint PD, IM "
          "and P-PED as fractions of it, and a full-state LQR reference (same torque as IM)")
def damping_bound() -> pd.DataFrame:
    """``system, configuration columns, kappa_bound_per_s, kappa_bound_slowest_per_s,
    kappa_im_per_s, kappa_pped*_per_s, *_fraction, kappa_lqr_per_s, lqr_matched``."""
    return bound_results().copy()


# --------------------------------------------------------------------------
# where to put the micro-manipulator
# --------------------------------------------------------------------------


@register("configuration_choice", description="The configuration each prediction map picks, "
          "its true kappa, the regret against the best and the top-10 % overlap")
def configuration_choice() -> pd.DataFrame:
    """``system, [laura2_deg,] method, map, pick_*, kappa_pick_per_s, kappa_best_per_s, regret,
    top10_overlap``."""
    return choice_results().copy()


# --------------------------------------------------------------------------
# the Chapter 1 methods
# --------------------------------------------------------------------------


@register("csd_methods", description="Chapter 1 methods (inertial damping, Sharf's method) at "
          "IM's total peak joint torque beside IM, with peak joint excursion and rate, OLS and "
          "LAURA-SARA (eigenvalue kappa; common: every method has a result there)")
def csd_methods() -> pd.DataFrame:
    """``system, theta_s1_deg, theta_s2_deg, method, kappa_per_s, gain, scale,
    peak_torque_Nm, torque_budget_Nm, peak_excursion_rad, peak_rate_rad_per_s, matched,
    stable, laura2_deg, common``."""
    return csd_results().copy()


@register("csd_methods_r2", description="r2 of CM, ADM and MIM against IM, inertial damping and "
          "Sharf's method, OLS and LAURA-SARA")
def csd_methods_r2() -> pd.DataFrame:
    """``system, [laura2_deg,] map, method, r2``."""
    return csd_r2_results().copy()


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
    for s in tuple(VS_SYSTEMS) + ("OLS", "LAURA-SARA"):
        sub = bz[bz.system == s].set_index("zeta")
        best = float(sub.mean_kappa_per_s.idxmax())
        ratio = float(sub.mean_kappa_per_s.loc[IM_ZETA] / sub.mean_kappa_per_s.max())
        out.append(claim(f"{s}: mean IM kappa at zeta = 0.5 as a share of the best zeta's "
                         f"(best zeta {best:g})", "§5.1.2, Ch. 7", "-", np.nan, ratio,
                         kind="finding", note="zeta in " + ", ".join(f"{x:g}" for x in
                                                                      ZETAS)))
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
    out.append(claim("OLS IM at (0, 0): kappa at the best tuning scale / as designed",
                     "§5.2.2, Ch. 7", "-", np.nan,
                     float(c.kappa_best_scale_per_s / c.kappa_fixed_per_s), kind="finding",
                     note=f"best scale {c.best_scale:g} of the locked frequency"))
    for col, lab in (("kappa_fixed_per_s", "as designed"),
                     ("kappa_fixed_point_per_s", "at the fixed point"),
                     ("kappa_best_scale_per_s", "at the best tuning scale")):
        out.append(claim(f"OLS IM {lab}: kappa at (0, 0) as a share of the grid's peak",
                         "§5.2.2, Ch. 7", "-", np.nan, float(c[col] / o[col].max()),
                         kind="finding", note=f"truncated below {TRUNCATION:.0%} "
                         "(mmlib.results.ch7.TRUNCATION)" + (
                             "; no fixed point at (0, 0): retuning drifts and did not converge"
                             if not np.isfinite(c[col]) else "")))
    on = rt[rt.kappa_online_per_s.notna() & rt.kappa_designed_th_per_s.notna()]
    for sname in ("OLS", "LAURA-SARA"):
        so = on[on.system == sname]
        out.append(claim(f"{sname}: mean time-history kappa with online retuning / with the gains "
                         "as designed", "§5.2.2, Ch. 7", "-", np.nan,
                         float(so.kappa_online_per_s.mean() / so.kappa_designed_th_per_s.mean()),
                         kind="finding", note=f"{len(so)} configurations; the tuning reached its "
                         f"limit at {so.online_at_limit.mean():.0%} of them"))
    out.append(claim("OLS: share of configurations where retuning to the closed-loop frequency "
                     "converges to a fixed point", "§5.2.2, Ch. 7", "-", np.nan,
                     float(o.fixed_point_converged.mean()), kind="finding"))
    b = bound_results()
    for s in ("VS2", "OLS", "LAURA-SARA"):
        sb = b[b.system == s]
        out.append(claim(f"{s}: mean IM kappa as a fraction of the decentralised-PD bound",
                         "Ch. 7", "-", np.nan, float(sb.im_fraction.mean()), kind="finding",
                         note=f"IM within 90 % of the bound at "
                         f"{(sb.im_fraction >= 0.9).mean():.0%} of the configurations"))
        if sb.im_slowest_fraction.notna().any():
            out.append(claim(f"{s}: mean IM slowest-strain kappa as a fraction of the "
                             "slowest-strain bound", "Ch. 7", "-", np.nan,
                             float(sb.im_slowest_fraction.mean()), kind="finding",
                             note="bound maximising the slowest strain-carrying pole"))
    cs = csd_results()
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
    cr = csd_r2_results()
    for sname in ("OLS", "LAURA-SARA"):
        for meth in ("inertial", "sharf"):
            best = cr[(cr.system == sname) & (cr.method == meth)].sort_values("r2").iloc[-1]
            out.append(claim(f"{sname}: best map r2 against {meth} ({best['map']})",
                             "Ch. 1, Ch. 7", "-", np.nan, float(best.r2), kind="finding",
                             note="LAURA-SARA: the better of the two LAURA angles"
                             if sname == "LAURA-SARA" else ""))
    ch = choice_results()
    for s, meth in (("OLS", "im"), ("OLS", "pped_a"), ("LAURA-SARA", "im")):
        sc = ch[(ch.system == s) & (ch.method == meth) & (ch["map"] == "mim")]
        worst = " (worst LAURA angle)" if s == "LAURA-SARA" else ""
        out.append(claim(f"{s} {meth}: regret of the MIM's pick{worst}",
                         "§5.1.3, §6.3.2", "-", np.nan, float(sc.regret.max()), kind="finding"))
    return out
