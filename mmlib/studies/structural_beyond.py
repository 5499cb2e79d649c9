"""Every LAURA-SARA result of notebook 08 without and with structural damping.

The studies of :mod:`mmlib.studies.beyond` take ``damping=`` (a reading of
:data:`mmlib.studies.structural.DAMPING`): their LAURA-SARA plants then carry the passive
damping ``C`` of the reading (:attr:`mmlib.structures.LinearModel.C`), the gains designed
on the undamped model as before.  :func:`beyond_comparison` sets each result the notebook
prints for LAURA-SARA beside the same result with the damping, over one configuration set
per quantity (the configurations where both readings have it), with the κ each quantity
is stated in.

References
----------
Van Vliet (1997), §2.4.2 (Table 2.5), §3.4, §5.1.2, §6.2, Chapter 1, Chapter 7.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import performance as pf
from .. import recipes
from ..cache import cached
from . import beyond as B

__all__ = ["READING", "COLUMNS", "BOUND_RESULT", "beyond_comparison"]

#: The damping reading set against the design model of the thesis: modal damping with the
#: Table 2.5 ratios, every mode beyond the second at the second's
#: (:data:`mmlib.studies.structural.DAMPING`; the other readings move the first-mode κ
#: less than it does the slowest strain-carrying one, ``structural_damping_means``).
READING = "modal"

#: Columns of :func:`beyond_comparison`.
COLUMNS = ("result", "quantity", "laura2_deg", "method", "information", "kappa", "unit",
           "configurations", "value_none", "value_damped")

#: The ``result`` of the best decentralised PD found (a search, with the search's spread).
BOUND_RESULT = "best decentralised PD found at IM's peak torque (a lower bound on the optimum)"

_CFG = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]
_FIRST = "first-mode pole"
_SLOW = "slowest strain-carrying pole"


def _row(result, quantity, value_none, value_damped, *, laura2_deg=np.nan, method="",
         information="", kappa=_FIRST, unit="1/s", configurations=0):
    return dict(result=result, quantity=quantity, laura2_deg=laura2_deg, method=method,
                information=information, kappa=kappa, unit=unit,
                configurations=int(configurations), value_none=float(value_none),
                value_damped=float(value_damped))


def _run(study, reading):
    """``study()`` for ``"none"`` (the call, and the cache entry, of the tables), else
    ``study(reading)``."""
    return study() if reading == "none" else study(reading)


def _ls(df):
    return df[df.system == "LAURA-SARA"].copy()


def _both(a, b, keys, cols):
    """``a`` and ``b`` joined on ``keys`` where every one of ``cols`` is finite in both."""
    j = a.merge(b, on=keys, suffixes=("_n", "_d"))
    ok = np.ones(len(j), bool)
    for c in cols:
        ok &= np.isfinite(j[f"{c}_n"].to_numpy(float)) & np.isfinite(j[f"{c}_d"].to_numpy(float))
    return j[ok]


def _zeta(d, rows):
    z = {r: _ls(_run(B.zeta_results, r)) for r in ("none", d)}
    im = {r: v[v.tuning == "im"] for r, v in z.items()}
    cols = ["kappa_per_s", "peak_excursion_rad"]
    j = _both(im["none"], im[d], _CFG + ["zeta"], cols)
    full = j.groupby(_CFG).zeta.transform("size") == len(B.ZETAS)  # every ζ in both
    j = j[full.to_numpy()]
    n = len(j.drop_duplicates(_CFG))
    m = {s: j.groupby("zeta")[[f"kappa_per_s_{s}", f"peak_excursion_rad_{s}"]].mean()
         for s in ("n", "d")}
    best = {s: float(m[s][f"kappa_per_s_{s}"].idxmax()) for s in m}
    z05 = B.IM_ZETA
    lo = float(min(B.ZETAS))
    res = "zeta sweep (IM, both LAURA angles)"
    rows.append(_row(res, "zeta of the largest mean kappa", best["n"], best["d"], unit="-",
                     configurations=n))
    rows.append(_row(res, f"mean kappa at zeta = {z05:g}", m["n"].loc[z05, "kappa_per_s_n"],
                     m["d"].loc[z05, "kappa_per_s_d"], configurations=n))
    rows.append(_row(res, f"mean kappa at zeta = {lo:g} / the largest mean kappa",
                     m["n"].loc[lo, "kappa_per_s_n"] / m["n"].kappa_per_s_n.max(),
                     m["d"].loc[lo, "kappa_per_s_d"] / m["d"].kappa_per_s_d.max(), unit="-",
                     configurations=n))
    rows.append(_row(res, f"mean peak joint excursion at zeta = {z05:g}",
                     m["n"].loc[z05, "peak_excursion_rad_n"],
                     m["d"].loc[z05, "peak_excursion_rad_d"], kappa="", unit="rad",
                     configurations=n))
    dh = {r: v[v.tuning == "den_hartog"] for r, v in z.items()}
    jd = _both(dh["none"], dh[d], _CFG, ["kappa_per_s"])
    j5 = j[j.zeta == z05].merge(jd[_CFG], on=_CFG)
    rows.append(_row("Den Hartog tuning (IM, both LAURA angles)",
                     f"mean kappa / IM's at zeta = {z05:g}",
                     jd.kappa_per_s_n.mean() / j5.kappa_per_s_n.mean(),
                     jd.kappa_per_s_d.mean() / j5.kappa_per_s_d.mean(), unit="-",
                     configurations=len(jd)))


def _retuning(d, rows):
    rt = {r: _ls(_run(B.retuning_results, r)) for r in ("none", d)}
    cols = ["kappa_fixed_per_s", "kappa_fixed_point_per_s", "kappa_oracle_scale_per_s"]
    j = _both(rt["none"], rt[d], _CFG, cols)
    for L2, g in j.groupby("laura2_deg"):
        res = "IM retuning (eigenvalue kappa)"
        for c, q in (("kappa_fixed_per_s", "mean kappa as designed"),
                     ("kappa_fixed_point_per_s", "mean kappa at the fixed point"),
                     ("kappa_oracle_scale_per_s", "mean kappa at the oracle scale (an oracle)")):
            rows.append(_row(res, q, g[f"{c}_n"].mean(), g[f"{c}_d"].mean(), laura2_deg=L2,
                             method="im", configurations=len(g)))
        a = {r: v[v.laura2_deg == L2] for r, v in rt.items()}
        rows.append(_row(res, "share of the configurations with a fixed point",
                         a["none"].fixed_point_converged.mean(),
                         a[d].fixed_point_converged.mean(), laura2_deg=L2, method="im",
                         unit="-", configurations=len(a["none"])))
    on = {r: v[v.online_final_scale.notna()] for r, v in rt.items()}
    jo = _both(on["none"], on[d], _CFG, ["kappa_online_per_s", "kappa_designed_th_per_s"])
    lim = (jo.online_at_limit_n.fillna(False).astype(bool)
           | jo.online_at_limit_d.fillna(False).astype(bool))
    jj = jo[~lim.to_numpy()]
    res = "IM online retuning (time-history kappa, the online window)"
    if len(jj):
        rows.append(_row(res, "mean kappa online / as designed",
                         jj.kappa_online_per_s_n.mean() / jj.kappa_designed_th_per_s_n.mean(),
                         jj.kappa_online_per_s_d.mean() / jj.kappa_designed_th_per_s_d.mean(),
                         method="im", kappa="time history, online window", unit="-",
                         configurations=len(jj)))
    rows.append(_row(res, "median time-history kappa as designed / first-mode pole kappa",
                     (jo.kappa_designed_th_per_s_n / jo.kappa_fixed_per_s_n).median(),
                     (jo.kappa_designed_th_per_s_d / jo.kappa_fixed_per_s_d).median(),
                     method="im", kappa="time history, online window / first-mode pole",
                     unit="-", configurations=len(jo)))
    rows.append(_row(res, "mean time-history kappa as designed",
                     jo.kappa_designed_th_per_s_n.mean(), jo.kappa_designed_th_per_s_d.mean(),
                     method="im", kappa="time history, online window", configurations=len(jo)))


def _bound(d, rows):
    b = {r: _ls(_run(B.bound_results, r)) for r in ("none", d)}
    cols = ["kappa_best_per_s", "kappa_im_slowest_per_s"]
    j = _both(b["none"], b[d], _CFG, cols)
    res = BOUND_RESULT
    for L2, g in j.groupby("laura2_deg"):
        for c, q, k, u in (
                ("kappa_best_per_s", "mean kappa of the best found", _SLOW, "1/s"),
                ("kappa_best_first_mode_per_s", "mean first-mode kappa of the same gains",
                 _FIRST, "1/s"),
                ("kappa_im_slowest_per_s", "mean kappa of IM", _SLOW, "1/s"),
                ("im_fraction", "mean IM fraction of the best found", _SLOW, "-"),
                ("best_at_torque_limit", "share of the best found at the torque limit", "",
                 "-")):
            rows.append(_row(res, q, g[f"{c}_n"].astype(float).mean(),
                             g[f"{c}_d"].astype(float).mean(), laura2_deg=L2, kappa=k, unit=u,
                             configurations=len(g)))


def _choice(d, rows):
    ch = {r: _ls(_run(B.choice_results, r)).set_index(["laura2_deg", "method", "map"])
          for r in ("none", d)}
    res = "configuration choice (45 deg grid)"
    for (L2, meth, mp), r in ch["none"].iterrows():
        q = ch[d].loc[(L2, meth, mp)]
        if mp == "cm":  # the best configuration is the same row for every map
            for c, what, u in (("kappa_best_per_s", "kappa at the best configuration", "1/s"),
                               ("best_theta_s1_deg", "theta_S1 of the best configuration",
                                "deg"),
                               ("best_theta_s2_deg", "theta_S2 of the best configuration",
                                "deg")):
                rows.append(_row(res, what, r[c], q[c], laura2_deg=L2, method=meth,
                                 kappa=_FIRST if u == "1/s" else "", unit=u))
        rows.append(_row(res, f"regret of the {mp.upper()} pick", r.regret, q.regret,
                         laura2_deg=L2, method=meth, unit="-"))


def _csd(d, rows):
    cs = {r: _ls(_run(B.csd_results, r)) for r in ("none", d)}
    res = "Chapter 1 methods at IM's total peak joint torque"
    for info in ("ideal", "measured"):
        a = {r: v[v.information == info] for r, v in cs.items()}
        # the configurations where every method has a result in both readings
        ok = {r: v.groupby(_CFG).kappa_per_s.apply(lambda k: bool(k.notna().all()))
              for r, v in a.items()}
        both = (ok["none"] & ok[d])
        keep = both[both].reset_index()[_CFG]
        for L2 in sorted(keep.laura2_deg.unique()):
            kk = keep[keep.laura2_deg == L2]
            sub = {r: v.merge(kk, on=_CFG) for r, v in a.items()}
            for meth in ("im", "inertial", "sharf"):
                mk = {r: v[v.method == meth].kappa_per_s.mean() for r, v in sub.items()}
                rows.append(_row(res, "mean kappa", mk["none"], mk[d], laura2_deg=L2,
                                 method=meth, information=info, configurations=len(kk)))
            for meth in ("inertial", "sharf"):
                ex = {}
                for r, v in sub.items():
                    p = v.pivot_table(index=["theta_s1_deg", "theta_s2_deg"], columns="method",
                                      values="peak_excursion_rad")
                    ex[r] = float((p[meth] / p["im"]).median())
                rows.append(_row(res, "median peak joint excursion / IM's", ex["none"], ex[d],
                                 laura2_deg=L2, method=meth, information=info, kappa="",
                                 unit="-", configurations=len(kk)))
    # r2 of the maps over the configurations where the method has a result in both readings
    # (csd_r2_results takes each reading's own set)
    keys = ["theta_s1_deg", "theta_s2_deg"]
    g = B._grid(B.CSD_LS_STEP_DEG)
    for L2 in B.LS_LAURA2_DEG:
        mp = recipes.laura_sara_grid(L2, g, g, progress=False)
        tidy = mp.melt(id_vars=keys, value_vars=["cm_norm", "adm_norm", "mim_norm"],
                       var_name="map")
        tidy["map"] = tidy["map"].str.replace("_norm", "", regex=False)
        for info in ("ideal", "measured"):
            a = {r: v[(v.information == info) & (v.laura2_deg == L2)]
                 for r, v in cs.items()}
            j = a["none"].merge(a[d], on=_CFG + ["method"], suffixes=("_n", "_d"))
            j = j[np.isfinite(j.kappa_per_s_n) & np.isfinite(j.kappa_per_s_d)]
            r2 = {s_: pf.correlations(j.rename(columns={f"kappa_per_s_{s_}": "kappa_per_s"}),
                                      tidy, keys).set_index(["method", "map"])
                  for s_ in ("n", "d")}
            n = j.groupby("method").size()
            for (meth, m_), r in r2["n"].iterrows():
                rows.append(_row("prediction maps against the Chapter 1 comparison (r2)",
                                 f"r2 of {m_.upper()}", r.r2, r2["d"].loc[(meth, m_)].r2,
                                 laura2_deg=L2, method=meth, information=info, unit="-",
                                 configurations=int(n.get(meth, 0))))
    # the process-noise sensitivity over the configurations and methods with a measured
    # result at every intensity and an ideal one in both readings
    sv = {r: _run(B.csd_observer_sensitivity, r) for r in ("none", d)}
    full = {}
    for r, v in sv.items():
        ok = v.groupby(_CFG + ["method"], dropna=False).apply(
            lambda x: bool(x.kappa_per_s.notna().all() and x.kappa_ideal_per_s.notna().all()),
            include_groups=False)
        full[r] = set(ok[ok].index)
    keep = full["none"] & full[d]
    for meth in ("inertial", "sharf"):
        mine = [k for k in keep if k[-1] == meth]
        summ = {}
        for r, v in sv.items():
            sub = v[[tuple(x) in set(mine) for x in v[_CFG + ["method"]].itertuples(index=False)]]
            summ[r] = B.csd_observer_summary(sub) if len(sub) else None
        for f, q in ((np.min, "smallest"), (np.max, "largest")):
            val = {r: (f(x[x.system == "LAURA-SARA"].ratio) if x is not None else np.nan)
                   for r, x in summ.items()}
            rows.append(_row("Kalman filter's process noise (measured / ideal mean kappa)",
                             f"{q} ratio over the process noises", val["none"], val[d],
                             laura2_deg=float(B.CSD_SENS_LS_LAURA2_DEG[0]), method=meth,
                             information="measured", unit="-", configurations=len(mine)))


@cached
def beyond_comparison(damping: str = READING) -> pd.DataFrame:
    """Notebook 08's LAURA-SARA results without (``value_none``) and with structural damping.

    Parameters
    ----------
    damping : str
        A reading of :data:`mmlib.studies.structural.DAMPING` other than ``"none"``.

    Returns
    -------
    DataFrame
        :data:`COLUMNS`: per ``result`` (the study of notebook 08) and ``quantity``, the
        LAURA angle (NaN where both are pooled, as 08 pools them), ``method``,
        ``information`` (the Chapter 1 methods' ideal or measured state), ``kappa`` (which
        κ the value is in: the first-mode pole, the slowest strain-carrying pole or a
        time-history κ; empty for a quantity that is not a κ), ``unit``,
        ``configurations`` (the set both values are taken over: where both readings have
        the quantity; 0 for a single configuration's value), ``value_none``,
        ``value_damped``.
    """
    if damping == "none" or damping not in B.DAMPING_READINGS:
        raise ValueError(f"damping must be one of {B.DAMPING_READINGS[1:]}, got {damping!r}")
    rows: list = []
    for part in (_zeta, _retuning, _bound, _choice, _csd):
        part(damping, rows)
    return pd.DataFrame(rows, columns=list(COLUMNS))
