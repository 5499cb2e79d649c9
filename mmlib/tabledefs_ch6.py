"""Derived tables and scorecard claims of Chapter 6 (experiments on the recorded data).

κ is measured on the deployment records in ``data/raw/deployment`` (read
through :mod:`mmlib.data`; these records come from the virtual test bed, see
their sidecars) with :func:`mmlib.experiment.kappa_table`; the prediction maps
come from the design model (:func:`mmlib.maps.laura_sara_grid`).

References
----------
Van Vliet (1997), Chapter 6, Figures 6.4-6.10.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd

from . import experiment, maps
from .stats import r2
from .tables import register

__all__ = ["KAPPA_WINDOW", "measured_kappa", "map_grid", "chapter6_claims"]

#: Fit window of the experimental κ: from the largest strain energy within 3 s of t = 1 s after
#: the switch, so that the transient the gain switch excites in the faster modes (a few Hz and
#: up) has decayed and the fit sees a decay; notebook 06 shows other start times.
KAPPA_WINDOW = experiment.KappaWindow(t_start=1.0)
#: LAURA elbow angles of the experiments (§6.1).
LAURA2_DEG = (-15.0, 60.0)
#: 15 deg grid of Figures 6.7-6.9 (-180..165 deg; plots close it at +180).
MAP_GRID_DEG = np.arange(-180.0, 180.0 - 1e-9, 15.0)


@lru_cache(maxsize=None)
def measured_kappa() -> pd.DataFrame:
    """κ of every deployment record (``experiment.kappa_table`` with :data:`KAPPA_WINDOW`)."""
    return experiment.kappa_table(window=KAPPA_WINDOW)


@lru_cache(maxsize=None)
def map_grid() -> pd.DataFrame:
    """CM, ADM, MIM (normalised per LAURA angle) on the 15 deg grid, tidy."""
    frames = []
    for a in LAURA2_DEG:
        g = maps.laura_sara_grid(a, MAP_GRID_DEG, MAP_GRID_DEG, progress=False)
        t = g.melt(id_vars=["laura2_deg", "theta_s1_deg", "theta_s2_deg"],
                   value_vars=["cm_norm", "adm_norm", "mim_norm"], var_name="map")
        t["map"] = t["map"].str.replace("_norm", "", regex=False)
        frames.append(t)
    return pd.concat(frames, ignore_index=True)


@register("fig_6_4_6_5", description="Figures 6.4-6.5: measured kappa over the 45 deg grid, "
          "P-PED and IM, both LAURA angles (from the deployment records)")
def fig_6_4_6_5() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method, kappa_per_s, kappa_stderr, fit_r2, flag``."""
    d = measured_kappa()
    return d[["laura2_deg", "theta_s1_deg", "theta_s2_deg", "method", "kappa_per_s",
              "kappa_stderr", "fit_r2", "flag"]].copy()


@register("fig_6_7_to_6_9", description="Figures 6.7-6.9: normalised CM, ADM, MIM of LAURA-SARA, "
          "15 deg grid, both LAURA angles")
def fig_6_7_to_6_9() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, map, value``."""
    return map_grid().copy()


@register("fig_6_10", description="Figure 6.10: r2 of each map against each method's measured "
          "kappa, both LAURA angles")
def fig_6_10() -> pd.DataFrame:
    """``laura2_deg, map, method, r2`` over the configurations with an accepted fit."""
    k = measured_kappa()
    k = k[k.flag == "ok"]
    m = map_grid()
    rows = []
    for a in LAURA2_DEG:
        for meth in ("pped", "im"):
            ks = k[(k.laura2_deg == a) & (k.method == meth)]
            for mp in ("cm", "adm", "mim"):
                j = ks.merge(m[(m.laura2_deg == a) & (m["map"] == mp)],
                             on=["laura2_deg", "theta_s1_deg", "theta_s2_deg"])
                rows.append(dict(laura2_deg=a, map=mp, method=meth,
                                 r2=r2(j.value, j.kappa_per_s), n=len(j)))
    return pd.DataFrame(rows)


def _num(claim, source, unit, thesis, value, tol, *, absolute=False, note=""):
    d = abs(value - thesis) if absolute else abs(value / thesis - 1)
    return dict(claim=claim, source=source, unit=unit, thesis=thesis, reproduced=value,
                rel_diff=(value - thesis) / abs(thesis), verdict="reproduced" if d <= tol
                else "differs", note=note)


_SYNTH = "measured on the virtual test bed's records (synthetic); "


def chapter6_claims() -> list[dict]:
    """The numbers and statements of Chapter 6, on the recorded data."""
    k = measured_kappa()
    ok = k[k.flag == "ok"]
    out = [
        _num("kappa range: lowest measured", "§6.2", "1/s", 0.04, float(ok.kappa_per_s.min()),
             0.25, note=_SYNTH + "agreement within 25 %; the test bed's structural damping "
             "was calibrated to about 0.04 1/s with SARA locked"),
        _num("kappa range: highest measured", "§6.2", "1/s", 1.23, float(ok.kappa_per_s.max()),
             0.10, note=_SYNTH + "agreement within 10 %"),
    ]
    im = ok[ok.method == "im"]
    for a, pk, mn in ((-15.0, 1.16, 0.43), (60.0, 1.23, 0.37)):
        s = im[im.laura2_deg == a].kappa_per_s
        out.append(_num(f"IM peak kappa, theta_L2 = {a:g} deg", "§6.2.2", "1/s", pk,
                        float(s.max()), 0.10, note=_SYNTH + "within 10 %"))
        out.append(_num(f"IM mean kappa, theta_L2 = {a:g} deg", "§6.2.2", "1/s", mn,
                        float(s.mean()), 0.10, note=_SYNTH + "within 10 %; mean over accepted fits"))
    means = ok.groupby(["laura2_deg", "method"]).kappa_per_s.mean().unstack()
    poor = bool((means.pped < 0.5 * means.im).all())
    out.append(dict(claim="P-PED 'in general very poor' (mean P-PED kappa below half of IM's at "
                    "both LAURA angles)", source="§6.2.1", unit="-", thesis=1.0,
                    reproduced=float((means.pped / means.im).max()), rel_diff=np.nan,
                    verdict="reproduced" if poor else "differs",
                    note=_SYNTH + "reproduced value: largest ratio of mean P-PED to mean IM"))
    piv = im.pivot_table(index=["theta_s1_deg", "theta_s2_deg"], columns="laura2_deg",
                         values="kappa_per_s").dropna()
    same = r2(piv[-15.0], piv[60.0])
    out.append(dict(claim="IM surfaces for the two LAURA angles nearly identical (r2 between "
                    "them)", source="§6.2.2", unit="-", thesis=1.0, reproduced=float(same),
                    rel_diff=np.nan, verdict="reproduced" if same >= 0.8 else "differs",
                    note=_SYNTH + "agreement: r2 >= 0.8"))
    f = fig_6_10()
    fim = f[(f.method == "im") & f["map"].isin(["adm", "mim"])].r2
    out.append(_num("r2 of ADM and MIM against IM: lowest", "§6.3.2", "-", 0.77, float(fim.min()),
                    0.10, absolute=True, note=_SYNTH + "within 0.10"))
    out.append(_num("r2 of ADM and MIM against IM: highest", "§6.3.2", "-", 0.90, float(fim.max()),
                    0.10, absolute=True, note=_SYNTH + "within 0.10"))
    fp = f[f.method == "pped"].r2
    out.append(dict(claim="r2 of any map against P-PED at most 0.07", source="§6.3.2", unit="-",
                    thesis=0.07, reproduced=float(fp.max()), rel_diff=np.nan,
                    verdict="reproduced" if fp.max() <= 0.17 else "differs",
                    note=_SYNTH + "agreement: <= 0.07 + 0.10"))
    mim_better = f[(f.method == "im") & (f["map"] == "mim")].r2.mean() > \
        f[(f.method == "im") & (f["map"] == "adm")].r2.mean()
    out.append(dict(claim="MIM a slightly better predictor of IM than ADM", source="§6.3.2",
                    unit="-", thesis=1.0, reproduced=float(mim_better), rel_diff=np.nan,
                    verdict="reproduced" if mim_better else "differs", note=_SYNTH))
    cm_poor = f[f["map"] == "cm"].r2.max()
    out.append(dict(claim="CM a very poor predictor for both methods (largest CM r2)",
                    source="§6.3.2", unit="-", thesis=np.nan, reproduced=float(cm_poor),
                    rel_diff=np.nan, verdict="reproduced" if cm_poor <= 0.3 else "differs",
                    note=_SYNTH + "agreement: CM r2 <= 0.3"))
    return out
