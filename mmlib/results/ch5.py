"""Chapter 5 tables: the VS1-VS4 and OLS simulations.

Every table is tidy; method names ``pped_a``, ``pped_b``, ``im``; map names
``cm``, ``adm``, ``mim``.  ``kappa_per_s`` is the eigenvalue κ (the pole that
carries the locked first mode, :func:`mmlib.kappa.kappa_from_poles`);
``kappa_fit_per_s`` the time-history fit of the simulated release from
``[1 cm, 0]`` (as the thesis measured), NaN where the fit refuses the record
(κ indistinguishable from zero).

Scorecard group ``ch5``.

References
----------
Van Vliet (1997), Chapter 5, Figures 5.2-5.16.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import thesis
from ..studies.chapter5 import (ols_alternatives, ols_map_r2, ols_map_results, ols_results,
                                vs_map_r2, vs_map_results, vs_results)
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["vs_results", "ols_results", "ols_alternatives", "chapter5_claims"]

_KAPPA_COLS = ["kappa_per_s", "kappa_fit_per_s", "kappa_fit_stderr_per_s", "fit_r2"]


@register("fig_5_2", description="Figure 5.2: kappa of VS1-VS4 over theta_r, P-PED_A, P-PED_B, IM")
def fig_5_2() -> pd.DataFrame:
    """``system, theta_r_deg, method, kappa_per_s`` (+ fit columns)."""
    return vs_results()[["system", "theta_r_deg", "method"] + _KAPPA_COLS].copy()


@register("fig_5_3", description="Figure 5.3: change of the VS dominant frequency under IM compliance")
def fig_5_3() -> pd.DataFrame:
    """``system, theta_r_deg, freq_change`` (fraction)."""
    d = vs_results()
    return d.loc[d.method == "im", ["system", "theta_r_deg", "freq_change"]].reset_index(drop=True)


@register("fig_5_4", description="Figure 5.4: normalised CM, ADM, MIM of VS1-VS4 over theta_r")
def fig_5_4() -> pd.DataFrame:
    """``system, theta_r_deg, map, value``."""
    return vs_map_results().copy()


@register("fig_5_5", description="Figure 5.5: r2 of each map against each method, VS1-VS4")
def fig_5_5() -> pd.DataFrame:
    """``system, map, method, r2`` against the eigenvalue κ."""
    return vs_map_r2()


@register("fig_5_6", description="Figure 5.6: mode-shape error of the VS dominant mode under IM")
def fig_5_6() -> pd.DataFrame:
    """``system, theta_r_deg, mode_shape_error``."""
    d = vs_results()
    return d.loc[d.method == "im", ["system", "theta_r_deg", "mode_shape_error"]].reset_index(
        drop=True)


_OLS_KEYS = ["theta_s1_deg", "theta_s2_deg"]


@register("fig_5_8_to_5_10", description="Figures 5.8-5.10: kappa of OLS over (theta_S1, theta_S2)")
def fig_5_8_to_5_10() -> pd.DataFrame:
    """``theta_s1_deg, theta_s2_deg, method, matrices, kappa_per_s`` (+ fit columns)."""
    return ols_results()[_OLS_KEYS + ["method", "matrices"] + _KAPPA_COLS].copy()


@register("fig_5_11", description="Figure 5.11: change of the OLS dominant frequency under IM")
def fig_5_11() -> pd.DataFrame:
    """``theta_s1_deg, theta_s2_deg, freq_change`` (fraction)."""
    d = ols_results()
    return d.loc[d.method == "im", _OLS_KEYS + ["freq_change"]].reset_index(drop=True)


@register("fig_5_12", description="Figure 5.12: r2 of each map against each method, OLS")
def fig_5_12() -> pd.DataFrame:
    """``map, method, r2`` against the eigenvalue κ."""
    return ols_map_r2()


@register("fig_5_13_to_5_15", description="Figures 5.13-5.15: normalised CM, ADM, MIM of OLS")
def fig_5_13_to_5_15() -> pd.DataFrame:
    """``theta_s1_deg, theta_s2_deg, map, value``."""
    return ols_map_results().copy()


@register("fig_5_16", description="Figure 5.16: mode-shape error of the OLS dominant mode under IM")
def fig_5_16() -> pd.DataFrame:
    """``theta_s1_deg, theta_s2_deg, mode_shape_error``."""
    d = ols_results()
    return d.loc[d.method == "im", _OLS_KEYS + ["mode_shape_error"]].reset_index(drop=True)


@register("ols_alternatives", description="OLS kappa with the other gain-matrix structures and "
          "with the 7 % IM reduction (eigenvalue kappa)")
def ols_alternatives_table() -> pd.DataFrame:
    """``theta_s1_deg, theta_s2_deg, method, matrices, kappa_per_s``."""
    return ols_alternatives()[_OLS_KEYS + ["method", "matrices", "kappa_per_s"]].copy()


# --------------------------------------------------------------------------
# claims
# --------------------------------------------------------------------------
def _curve(d, system, method, col="kappa_per_s"):
    s = d[(d.system == system) & (d.method == method)].sort_values("theta_r_deg")
    return s.theta_r_deg.to_numpy(), s[col].to_numpy()


@claims_group("ch5")
def chapter5_claims() -> list[dict]:
    """Every number and qualitative claim of Chapter 5, reproduced or not."""
    out = []
    vs = vs_results()
    means = vs.groupby(["system", "method"]).kappa_per_s.mean().unstack()
    ok = bool((means.im > means.pped_a).all() and (means.im > means.pped_b).all())
    out.append(claim("VS: IM consistently better than P-PED_A and P-PED_B (mean kappa, all four "
                     "systems)", "§5.1.2", "-", 1.0,
                     (means.im / means[["pped_a", "pped_b"]].max(axis=1)).min(),
                     kind="qualitative", holds=ok,
                     note="reproduced value: smallest ratio of IM mean to the better P-PED mean"))
    ok = bool((means.pped_a > means.pped_b).sum() >= 3)
    out.append(claim("VS: P-PED_A generally out-performs P-PED_B (mean kappa)", "§5.1.2", "-",
                     1.0, (means.pped_a > means.pped_b).sum(), kind="qualitative", holds=ok,
                     note="reproduced value: number of systems (of 4) where it holds",
                     why="'generally' read as at least 3 of the 4 systems"))
    th, k = _curve(vs, "VS2", "im")
    at0 = k[th == 0][0]
    near60 = k[(np.abs(np.abs(th) - 60) <= 15)].max()
    peak_at = np.abs(th[np.argmax(k)])
    out.append(claim("VS2 IM: local minimum at theta_r = 0, peak performance near +-60 deg",
                     "§5.1.2", "deg", 1.0, peak_at, kind="qualitative",
                     holds=bool(at0 < near60 and 30 <= peak_at <= 90),
                     note="reproduced value: |theta_r| of the IM peak",
                     why="'near +-60 deg' read as a peak within 30-90 deg"))
    for s in ("VS1", "VS3", "VS4"):
        th, k = _curve(vs, s, "im")
        best = np.abs(th[np.argmax(k)])
        at90 = k[np.abs(np.abs(th) - 90) < 1e-9].max()
        at180 = k[np.abs(th) == 180].max()
        near150 = k[np.abs(np.abs(th) - 150) < 1e-9].max()
        holds = best == 0 and at90 < 0.1 * k.max() and at180 > near150
        out.append(claim(f"{s} IM: best at 0 deg, near zero at +-90 deg, local maximum at 180 deg",
                         "§5.1.2", "deg", 1.0, best, kind="qualitative", holds=bool(holds),
                         note="reproduced value: |theta_r| of the IM peak",
                         why="'near zero' read as below 10 % of the peak"))
    r2 = fig_5_5()
    adm_im = r2[(r2["map"] == "adm") & (r2.method == "im")].r2
    vr = thesis.VS_R2
    adm_range = "VS: 'between 75% and 98%' of the IM curves accounted for by the ADM"
    out.append(claim("VS: ADM explains 75 % of the IM curve (lowest over VS1-VS4)", "§5.1.3", "-",
                     vr["adm_im_min"], float(adm_im.min()), quantity="map_r2", key=adm_range))
    out.append(claim("VS: ADM explains 98 % of the IM curve (highest over VS1-VS4)", "§5.1.3",
                     "-", vr["adm_im_max"], float(adm_im.max()), quantity="map_r2",
                     key=adm_range))
    cm = r2[r2["map"] == "cm"]
    out.append(claim("VS: CM peak r2 against P-PED_B (thesis: 0.66, VS2)", "§5.1.3", "-",
                     vr["cm_pped_b_peak"], float(cm[cm.method == "pped_b"].r2.max()),
                     quantity="map_r2"))
    out.append(claim("VS: CM peak r2 against P-PED_A (thesis: 0.23, VS2)", "§5.1.3", "-",
                     vr["cm_pped_a_peak"], float(cm[cm.method == "pped_a"].r2.max()),
                     quantity="map_r2"))
    im = vs[vs.method == "im"]
    mse = im.groupby("system").mode_shape_error.max()
    vm = thesis.VS_MODE_SHAPE_ERROR
    for s in ("VS1", "VS3", "VS2", "VS4"):
        if s in vm["bound_systems"]:
            out.append(claim(f"{s}: mode-shape error below {vm['bound']:g}", "§5.1.3", "-",
                             vm["bound"], float(mse[s]), kind="bound",
                             note="reproduced value: maximum over theta_r"))
        else:
            out.append(claim(f"{s}: peak mode-shape error", "§5.1.3", "-", vm["peaks"][s],
                             float(mse[s]), quantity="small_difference",
                             note="Figure 5.1 geometry not in the text"))
    o = ols_results()
    for meth, (pk, mn) in thesis.OLS_KAPPA.items():
        k = o.loc[o.method == meth, "kappa_per_s"]
        mat = o.loc[o.method == meth, "matrices"].iloc[0]
        out.append(claim(f"OLS {meth}: peak kappa ({mat} matrices)", "§5.2.2", "1/s", pk,
                         float(k.max()), quantity="kappa"))
        out.append(claim(f"OLS {meth}: mean kappa ({mat} matrices)", "§5.2.2", "1/s", mn,
                         float(k.mean()), quantity="kappa"))
    r2o = fig_5_12()
    get = lambda mp, me: float(r2o[(r2o["map"] == mp) & (r2o.method == me)].r2.iloc[0])
    orr = thesis.OLS_R2
    out.append(claim("OLS: r2 of MIM against IM", "§5.2.3", "-", orr["mim_im"], get("mim", "im"),
                     quantity="map_r2"))
    out.append(claim("OLS: r2 of ADM against IM", "§5.2.3", "-", orr["adm_im"], get("adm", "im"),
                     quantity="map_r2"))
    cm_max = float(r2o[r2o["map"] == "cm"].r2.max())
    out.append(claim("OLS: CM r2 at most 0.02 against any method", "§5.2.3", "-", orr["cm_max"],
                     cm_max, kind="bound", note="reproduced value: largest CM r2"))
    out.append(claim("OLS: MIM a better predictor of IM than ADM", "§5.2.3", "-", 1.0,
                     get("mim", "im") - get("adm", "im"), kind="qualitative",
                     holds=get("mim", "im") > get("adm", "im"),
                     note="reproduced value: r2(MIM) - r2(ADM)"))
    oim = o[o.method == "im"]
    out.append(claim("OLS: maximum mode-shape error under IM", "§5.2.3", "-",
                     thesis.OLS_MODE_SHAPE_ERROR_MAX, float(oim.mode_shape_error.max()),
                     quantity="small_difference"))
    out.append(claim("OLS: change of the dominant frequency under IM, as much as",
                     "§5.2.2, §6.2.2", "%", thesis.OLS_FREQ_CHANGE_MAX_PCT,
                     float(100 * oim.freq_change.abs().max()), quantity="small_difference",
                     note="P as joint springs, mode tracked by shape"))
    alt = ols_alternatives()
    full_im = alt[(alt.method == "im") & (alt.matrices == "full")].kappa_per_s.mean()
    ratio = float(full_im / oim.kappa_per_s.mean())
    out.append(claim("OLS: full and diagonal IM results 'very similar' (mean kappa ratio)",
                     "§5.2.2", "-", 1.0, ratio, kind="qualitative", holds=abs(ratio - 1) <= 0.10,
                     why="'very similar' read as mean kappa within 10 %"))
    fits = pd.concat([vs, o])
    ok = np.isfinite(fits.kappa_fit_per_s) & (fits.kappa_per_s > 0.02)
    rel = (fits.kappa_fit_per_s[ok] / fits.kappa_per_s[ok] - 1).abs()
    out.append(claim("time-history kappa vs eigenvalue kappa: share of configurations "
                     "within 5 % (VS and OLS, kappa > 0.02 1/s)", "§4.4, §5.1.2", "-", np.nan,
                     float((rel <= 0.05).mean()), kind="finding",
                     note="agreement of the two kappa definitions; the rest "
                     "is mode beating and slow non-dominant poles (notebook 05)"))
    return out
