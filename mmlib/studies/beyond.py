"""Beyond the thesis: the studies behind notebook 08's tables (Chapter 7's open questions).

The ζ sweep and Den Hartog's tuning, IM retuning (fixed point, best scale, online), the
decentralised-PD bound search with the LQR reference, the configuration each map picks, and
the Chapter 1 methods at IM's total peak joint torque; read by :mod:`mmlib.results.beyond`, where the
tables and the ``beyond`` scorecard group are described.

References
----------
Van Vliet (1997), Chapter 1, §3.4, §5.1-5.2, §6.3, Chapter 7, Appendix B.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import bounds, grids, methods, recipes, simulate, sweeps, tuning
from .. import performance as pf
from ..cache import cached
from ..models import SARA_BASE, VS_SYSTEMS

__all__ = ["VS_STEP_DEG", "OLS_STEP_DEG", "LS_STEP_DEG", "LS_LAURA2_DEG", "BOUND_VS_STEP_DEG",
           "BOUND_OLS_STEP_DEG", "BOUND_LS_STEP_DEG", "LQR_STEP_DEG", "ONLINE_OLS_STEP_DEG",
           "ONLINE_LS_STEP_DEG", "CSD_OLS_STEP_DEG", "CSD_LS_STEP_DEG", "TOP_SHARE",
           "zeta_results", "best_zeta", "den_hartog_rows", "retuning_results", "bound_results",
           "choice_results", "csd_results", "csd_r2_results", "IM_ZETA", "ZETAS", "VS_SYSTEMS"]

#: The design ζ of IM and the ζ values of the sweep, as the tables and claims state them.
IM_ZETA = recipes.IM_ZETA
ZETAS = tuning.ZETAS


#: Grid steps of issue 14: VS link angle 5 deg, OLS 15 deg, LAURA-SARA 45 deg.
VS_STEP_DEG = 5.0


OLS_STEP_DEG = 15.0


LS_STEP_DEG = 45.0


#: LAURA elbow angles of the experiments (§6.2).
LS_LAURA2_DEG = (-15.0, 60.0)


#: The bound is searched on the grids of the other tables (VS 5 deg, OLS 15 deg, LAURA-SARA
#: 45 deg at both LAURA angles): about a minute on 2 cores, spent once by ``python -m mmlib
#: tables`` (cached); notebook 08 reads the written table instead of searching again.
BOUND_VS_STEP_DEG = VS_STEP_DEG


BOUND_OLS_STEP_DEG = OLS_STEP_DEG


BOUND_LS_STEP_DEG = LS_STEP_DEG


#: The bound on LAURA-SARA at both experimental LAURA angles.
BOUND_LS_LAURA2_DEG = LS_LAURA2_DEG


#: Search options of :func:`mmlib.bounds.damping_bound_batch` used for the tables.
BOUND_OPTIONS = dict(max_iter=40, min_step=0.1)


#: Systems whose P-PED plant (all micro joints free) is searched as well; elsewhere the
#: P-PED gains enter the bound as candidates only (their kappa, not a search from them).
#: VS has one plant for both methods.
BOUND_SEARCH_PPED_PLANT = ("OLS",)


#: Systems with the second bound, maximising the slowest strain-carrying pole.
BOUND_SLOWEST_SYSTEMS = ("VS1", "VS2", "VS3", "VS4", "OLS")


#: The LQR reference on the OLS configurations with both angles multiples of 90 deg.
LQR_STEP_DEG = 90.0


#: The online retuning simulation (item 2b) on the OLS configurations with both angles multiples
#: of 30 deg and the LAURA-SARA ones with multiples of 90 deg (cost of the simulations).
ONLINE_OLS_STEP_DEG = 30.0


ONLINE_LS_STEP_DEG = 90.0


#: The Chapter 1 methods on the OLS 45 deg grid and LAURA-SARA 90 deg grid (both LAURA angles).
CSD_OLS_STEP_DEG = 45.0


CSD_LS_STEP_DEG = 90.0
#: Samples of ``[0, t_end]`` on which IM's peak torque (the budget) and every method's are
#: read, the same for all (10 periods of IM's first-mode pole: 400 per period).
CSD_SAMPLES = 4000


#: "Top 10 %" of :func:`configuration_choice`.
TOP_SHARE = 0.10


_Q_B0 = pf.Q_B0


#: LAURA-SARA release for the online simulation: 1 cm along y of the SARA base (x, y, theta),
#: the OLS/VS deflection of §5.1.2 applied to the SARA base.
_LS_Q0 = (0.0, 0.01, 0.0)


_LS_IM = dict(diagonal=True, reduction=recipes.IM_REDUCTION)  # the experiments' IM (§6.2.2)


def _grid(step):
    return grids.circle(step)


def _configs():
    """``(system, config dict, builder(zeta) -> IM GainSet)`` for every system of the sweep."""
    out = []
    for s in VS_SYSTEMS:
        for a in _grid(VS_STEP_DEG):
            out.append((s, dict(theta_r_deg=a),
                        lambda z, s=s, a=a: recipes.vs_gains("im", s, a, zeta=z)))
    for a in _grid(OLS_STEP_DEG):
        for b in _grid(OLS_STEP_DEG):
            out.append(("OLS", dict(theta_s1_deg=a, theta_s2_deg=b),
                        lambda z, a=a, b=b: recipes.ols_gains("im", a, b, 0.0, diagonal=True,
                                                              zeta=z)))
    for L2 in LS_LAURA2_DEG:
        for a in _grid(LS_STEP_DEG):
            for b in _grid(LS_STEP_DEG):
                out.append(("LAURA-SARA", dict(laura2_deg=L2, theta_s1_deg=a, theta_s2_deg=b),
                            lambda z, L2=L2, a=a, b=b: recipes.laura_sara_gains(
                                "im", L2, a, b, 0.0, zeta=z, **_LS_IM)))
    return out


def _try(build, *args, **kwargs):
    try:
        return build(*args, **kwargs)
    except ValueError:  # diagonal IM without a real solution (eq. 3.37)
        return None


@cached
def zeta_results() -> pd.DataFrame:
    """The ζ sweep and the Den Hartog tuning (see module notes)."""
    rows, sets = [], []
    for system, cfg, build in _configs():
        base = _try(build, recipes.IM_ZETA)
        mu = np.nan if base is None else tuning.effective_mass_ratio(base.plant(), base.joints)
        zdh = float(tuning.den_hartog_zeta(mu)) if np.isfinite(mu) else np.nan
        for z in tuning.ZETAS:
            g = _try(build, z)
            rows.append(dict(system=system, **cfg, tuning="im", zeta=z, mu_eff=mu,
                             zeta_den_hartog=zdh))
            sets.append(g)
        g = None if base is None else _try(tuning.retuned_im, base,
                                           float(tuning.den_hartog_ratio(mu)), zeta=zdh)
        rows.append(dict(system=system, **cfg, tuning="den_hartog", zeta=zdh, mu_eff=mu,
                         zeta_den_hartog=zdh))
        sets.append(g)
    df = pd.DataFrame(rows)
    ok = [i for i, g in enumerate(sets) if g is not None]
    k = sweeps.gain_sets_kappa([sets[i] for i in ok], missing="nan")
    df["kappa_per_s"] = np.nan
    df.loc[ok, "kappa_per_s"] = k.kappa_per_s.to_numpy()
    return df


_CFG_COLS = ["theta_r_deg", "laura2_deg", "theta_s1_deg", "theta_s2_deg"]


def best_zeta(df: pd.DataFrame) -> pd.DataFrame:
    """Per system: share of configurations whose best ζ is each value, and mean κ per ζ."""
    im = df[df.tuning == "im"].dropna(subset=["kappa_per_s"])
    keys = ["system"] + [c for c in _CFG_COLS if c in im]
    idx = im.groupby(keys, dropna=False).kappa_per_s.idxmax()
    best = im.loc[idx]
    share = best.groupby("system").zeta.value_counts(normalize=True).rename("share_best")
    mean = im.groupby(["system", "zeta"]).kappa_per_s.mean().rename("mean_kappa_per_s")
    return pd.concat([mean, share], axis=1).fillna({"share_best": 0.0}).reset_index()


@cached
def retuning_results() -> pd.DataFrame:
    """IM fixed, at the fixed point of retuning, and at the best tuning scale."""
    rows, sets = [], []
    for system, cfg, build in _configs():
        if system not in ("OLS", "LAURA-SARA"):
            continue
        g = _try(build, recipes.IM_ZETA)
        if g is None:
            continue
        rows.append(dict(system=system, **cfg))
        sets.append(g)
    df = pd.DataFrame(rows)
    df["kappa_fixed_per_s"] = sweeps.gain_sets_kappa(sets, missing="nan").kappa_per_s.to_numpy()
    fp = tuning.im_fixed_point_batch(sets, zeta=recipes.IM_ZETA)
    df["kappa_fixed_point_per_s"] = [f.kappa for f in fp]
    df["fixed_point_scale"] = [f.scale for f in fp]
    df["fixed_point_converged"] = [f.converged for f in fp]
    # a fixed point that did not converge is not a result: its kappa is withheld
    df.loc[~df.fixed_point_converged, "kappa_fixed_point_per_s"] = np.nan
    kb, sb = tuning.im_best_scale(sets, zeta=recipes.IM_ZETA)
    df["kappa_best_scale_per_s"] = kb
    df["best_scale"] = sb
    # online retuning from the joint encoder (time-history kappa, with its like-for-like
    # reference: the same simulation and fit with the gains as designed)
    for col in ("kappa_designed_th_per_s", "kappa_online_per_s", "online_final_scale"):
        df[col] = np.nan
    df["online_updates"] = pd.array([pd.NA] * len(df), dtype="Int64")
    lo, hi = tuning.OnlineRetuning().scale_limits
    for i, g in enumerate(sets):
        step = ONLINE_OLS_STEP_DEG if df.system.iloc[i] == "OLS" else ONLINE_LS_STEP_DEG
        if df.theta_s1_deg.iloc[i] % step or df.theta_s2_deg.iloc[i] % step:
            continue
        base = ["y_b", "theta_b"] if df.system.iloc[i] == "OLS" else SARA_BASE
        m = g.plant()
        x0 = simulate.base_deflection_state(m, base, _Q_B0 if base != SARA_BASE else
                                            _LS_Q0, rigid=g.joints)
        ref = tuning.im_online(g, x0, zeta=recipes.IM_ZETA, update=False)
        onl = tuning.im_online(g, x0, zeta=recipes.IM_ZETA)
        df.loc[i, "kappa_designed_th_per_s"] = ref.kappa
        df.loc[i, "kappa_online_per_s"] = onl.kappa
        df.loc[i, "online_final_scale"] = onl.final_scale
        df.loc[i, "online_updates"] = onl.updates
    # within 5 % of a limit of the tuning scale: the estimate ran away rather than settled
    fs = df.online_final_scale
    df["online_at_limit"] = (fs <= 1.05 * lo) | (fs >= hi / 1.05)
    return df


def _bound_cases():
    """``(system, cfg, im GainSet, {pped method: GainSet (diagonal)}, {full pped: GainSet})``."""
    out = []
    for s in VS_SYSTEMS:
        for a in _grid(BOUND_VS_STEP_DEG):
            out.append((s, dict(theta_r_deg=a), recipes.vs_gains("im", s, a),
                        {m: recipes.vs_gains(m, s, a) for m in ("pped_a", "pped_b")}, {}))
    for a in _grid(BOUND_OLS_STEP_DEG):
        for b in _grid(BOUND_OLS_STEP_DEG):
            gs = recipes.ols_gain_sets(a, b, 0.0)
            full = recipes.ols_gain_sets(a, b, 0.0, methods=("pped_a", "pped_b"),
                                         diagonal=dict(pped_a=False, pped_b=False))
            out.append(("OLS", dict(theta_s1_deg=a, theta_s2_deg=b), gs["im"],
                        {m: gs[m] for m in ("pped_a", "pped_b")}, full))
    for L2 in BOUND_LS_LAURA2_DEG:
        for a in _grid(BOUND_LS_STEP_DEG):
            for b in _grid(BOUND_LS_STEP_DEG):
                im = _try(recipes.laura_sara_gains, "im", L2, a, b, 0.0)
                if im is None:
                    continue
                pp = recipes.laura_sara_gains("pped", L2, a, b, 0.0, diagonal=True)
                out.append(("LAURA-SARA", dict(laura2_deg=L2, theta_s1_deg=a, theta_s2_deg=b),
                            im, {"pped": pp}, {}))
    return out


def _bound_over(groups, objective):
    """Run the batched bound per plant structure; returns {(case, structure): Bound}.

    ``groups``: ``{(names, joints, search): [(case, plant, starts)]}``; where ``search`` is
    False only the starts are evaluated (``max_iter=0``, no default starts).
    """
    out = {}
    for key, items in groups.items():
        models = [m for _, m, _ in items]
        starts = [st for _, _, st in items]
        opts = dict(BOUND_OPTIONS) if key[2] else dict(max_iter=0, default_starts=())
        res = bounds.damping_bound_batch(models, list(key[1]), starts=starts, objective=objective,
                                         **opts)
        for (case, _, _), r in zip(items, res):
            out[(case, key)] = r
    return out


@cached
def bound_results() -> pd.DataFrame:
    """The decentralised-PD bound, IM and P-PED fractions, and the LQR reference."""
    cases = _bound_cases()
    groups: dict = {}
    slow: dict = {}
    for c, (system, cfg, im, pp, full) in enumerate(cases):
        m = im.plant()
        g0 = next(iter(pp.values()))
        mp = g0.plant()
        pp_starts = [(g.P, g.D) for g in pp.values()]
        if mp.names == m.names and g0.joints == im.joints:  # one plant for both methods (VS)
            items = [((tuple(m.names), tuple(im.joints), True), m, [(im.P, im.D)] + pp_starts)]
        else:
            search = system in BOUND_SEARCH_PPED_PLANT
            items = [((tuple(m.names), tuple(im.joints), True), m, [(im.P, im.D)]),
                     ((tuple(mp.names), tuple(g0.joints), search), mp, pp_starts)]
        for key, plant, st in items:
            groups.setdefault(key, []).append((c, plant, st))
            if system in BOUND_SLOWEST_SYSTEMS:
                slow.setdefault(key, []).append((c, plant, st))
    res = {"first_mode": _bound_over(groups, "first_mode"),
           "slowest_strain": _bound_over(slow, "slowest_strain")}
    rows = []
    for c, (system, cfg, im, pp, full) in enumerate(cases):
        b_fm = max((r for (cc, _), r in res["first_mode"].items() if cc == c),
                   key=lambda r: r.kappa)
        b_ss = max((r.kappa for (cc, _), r in res["slowest_strain"].items() if cc == c),
                   default=np.nan)
        row = dict(system=system, **cfg, kappa_bound_per_s=b_fm.kappa,
                   kappa_bound_slowest_per_s=b_ss, bound_from_start=b_fm.from_start)
        rows.append(row)
    df = pd.DataFrame(rows)
    ims = [c[2] for c in cases]
    df["kappa_im_per_s"] = sweeps.gain_sets_kappa(ims).kappa_per_s.to_numpy()
    df["kappa_im_slowest_per_s"] = sweeps.gain_sets_kappa(
        ims, dominant="slowest_strain").kappa_per_s.to_numpy()
    for slot, suffix in ((3, ""), (4, "_full")):
        names = sorted({m for c in cases for m in c[slot]})
        for m in names:
            at = [i for i, c in enumerate(cases) if m in c[slot]]
            k = sweeps.gain_sets_kappa([cases[i][slot][m] for i in at],
                                       missing="nan").kappa_per_s.to_numpy()
            df[f"kappa_{m}{suffix}_per_s"] = np.nan
            df.loc[at, f"kappa_{m}{suffix}_per_s"] = k
    df["im_fraction"] = df.kappa_im_per_s / df.kappa_bound_per_s
    df["im_slowest_fraction"] = df.kappa_im_slowest_per_s / df.kappa_bound_slowest_per_s
    for m in ("pped_a", "pped_b", "pped", "pped_a_full", "pped_b_full"):
        if f"kappa_{m}_per_s" in df:
            df[f"{m}_fraction"] = df[f"kappa_{m}_per_s"] / df.kappa_bound_per_s
    # LQR reference with IM's peak torque, coarse OLS subset
    df["kappa_lqr_per_s"] = np.nan
    df["lqr_matched"] = pd.array([pd.NA] * len(df), dtype="boolean")
    for c, (system, cfg, im, pp, full) in enumerate(cases):
        if system != "OLS" or cfg["theta_s1_deg"] % LQR_STEP_DEG or \
                cfg["theta_s2_deg"] % LQR_STEP_DEG:
            continue
        m = im.plant()
        x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], _Q_B0, rigid=im.joints)
        t_end = 10.0 / max(sweeps.gain_sets_kappa([im]).freq_hz.iloc[0], 1e-3)
        budget = bounds.pd_peak_torque(m, im.joints, im.P, im.D, x0, t_end=t_end)
        lq = bounds.lqr_reference(m, im.joints, x0, budget)
        df.loc[c, "kappa_lqr_per_s"] = lq.kappa
        df.loc[c, "lqr_matched"] = lq.matched
    return df


def _choice(kap: pd.DataFrame, mp: pd.DataFrame, keys, by) -> list[dict]:
    """Rows of :func:`configuration_choice` for one manipulator (tidy κ and map tables)."""
    rows = []
    for meth, ks in kap.groupby("method"):
        ks = ks.dropna(subset=["kappa_per_s"])
        best = ks.kappa_per_s.max()
        n_top = max(1, int(round(TOP_SHARE * len(ks))))
        top_k = set(map(tuple, ks.nlargest(n_top, "kappa_per_s")[keys].to_numpy()))
        for name, ms in mp.groupby("map"):
            j = ks.merge(ms, on=keys)
            pick = j.loc[j.value.idxmax()]
            top_m = set(map(tuple, j.nlargest(n_top, "value")[keys].to_numpy()))
            rows.append(dict(**by, method=meth, map=name,
                             **{f"pick_{k}": pick[k] for k in keys},
                             kappa_pick_per_s=float(pick.kappa_per_s),
                             kappa_best_per_s=float(best),
                             regret=float((best - pick.kappa_per_s) / best),
                             top10_overlap=len(top_k & top_m) / n_top))
    return rows


@cached
def choice_results() -> pd.DataFrame:
    """Map picks, their κ, regret and top-10 % overlap (see :func:`configuration_choice`)."""
    rows = []
    th = _grid(VS_STEP_DEG)
    vm = pf.vs_maps(theta_deg=th)
    for s in VS_SYSTEMS:
        sets, meta = [], []
        for a in th:
            for m in recipes.METHODS["vs"]:
                sets.append(recipes.vs_gains(m, s, a))
                meta.append(dict(theta_r_deg=a, method=m))
        k = pd.concat([pd.DataFrame(meta), sweeps.gain_sets_kappa(sets)], axis=1)
        rows += _choice(k, vm[vm.system == s], ["theta_r_deg"], dict(system=s))
    g = _grid(OLS_STEP_DEG)
    k = sweeps.ols_kappa_grid(g, g, progress=False)
    rows += _choice(k, pf.ols_maps(g, g), ["theta_s1_deg", "theta_s2_deg"], dict(system="OLS"))
    g = _grid(LS_STEP_DEG)
    for L2 in LS_LAURA2_DEG:
        mp = recipes.laura_sara_grid(L2, g, g, progress=False)
        tidy = mp.melt(id_vars=["theta_s1_deg", "theta_s2_deg"],
                       value_vars=["cm_norm", "adm_norm", "mim_norm"], var_name="map")
        tidy["map"] = tidy["map"].str.replace("_norm", "", regex=False)
        sets, meta = [], []
        for a in g:
            for b in g:
                for m in recipes.METHODS["laura_sara"]:
                    gs = _try(recipes.laura_sara_gains, m, L2, a, b, 0.0)
                    if gs is not None:
                        sets.append(gs)
                        meta.append(dict(theta_s1_deg=a, theta_s2_deg=b, method=m))
        k = pd.concat([pd.DataFrame(meta), sweeps.gain_sets_kappa(sets, missing="nan")], axis=1)
        rows += _choice(k, tidy, ["theta_s1_deg", "theta_s2_deg"],
                        dict(system="LAURA-SARA", laura2_deg=L2))
    return pd.DataFrame(rows)


def _csd_cases():
    out = []
    for a in _grid(CSD_OLS_STEP_DEG):
        for b in _grid(CSD_OLS_STEP_DEG):
            out.append(("OLS", dict(theta_s1_deg=a, theta_s2_deg=b),
                        recipes.ols_gains("im", a, b, 0.0), ["y_b", "theta_b"], _Q_B0))
    for L2 in LS_LAURA2_DEG:
        for a in _grid(CSD_LS_STEP_DEG):
            for b in _grid(CSD_LS_STEP_DEG):
                im = _try(recipes.laura_sara_gains, "im", L2, a, b, 0.0, **_LS_IM)
                if im is not None:
                    out.append(("LAURA-SARA", dict(laura2_deg=L2, theta_s1_deg=a,
                                                   theta_s2_deg=b), im, list(SARA_BASE), _LS_Q0))
    return out


@cached
def csd_results() -> pd.DataFrame:
    """IM, inertial damping and Sharf's method at IM's total peak joint torque.

    One budget for every method: the largest joint torque (all joints) over the release
    of IM, on :data:`CSD_SAMPLES` points of ``[0, t_end]``; each method's free gain (for
    inertial damping, the factor of its whole feedback, :data:`mmlib.methods.INERTIAL_BUDGET`)
    is matched to it on the same samples, and the peak joint excursion and rate of each
    release are reported beside κ (:func:`mmlib.simulate.joint_peaks`).  ``common`` marks
    the configurations where every method has a result (matched and stable): the set every
    comparison of means is taken over.  See :mod:`mmlib.methods`.
    """
    if methods.INERTIAL_BUDGET not in methods.INERTIAL_BUDGETS:  # a misspelt reading is refused
        raise ValueError(f"mmlib.methods.INERTIAL_BUDGET must be one of "
                         f"{tuple(methods.INERTIAL_BUDGETS)}, got {methods.INERTIAL_BUDGET!r}")
    rows = []
    for system, cfg, im, base, q0 in _csd_cases():
        m = im.plant()
        x0 = simulate.base_deflection_state(m, base, q0, rigid=im.joints)
        k_im = sweeps.gain_sets_kappa([im]).iloc[0]
        t_end = 10.0 / max(k_im.freq_hz, 1e-3)
        t = np.linspace(0.0, t_end, CSD_SAMPLES)
        budget = bounds.pd_peak_torque(m, im.joints, im.P, im.D, x0, t_end=t_end,
                                       samples=CSD_SAMPLES)
        exc, rate = simulate.joint_peaks(im.closed_loop().A, x0, m.index(im.joints), t)
        rows.append(dict(system=system, **cfg, method="im", kappa_per_s=k_im.kappa_per_s,
                         gain=np.nan, scale=1.0, peak_torque_Nm=budget, torque_budget_Nm=budget,
                         peak_excursion_rad=exc, peak_rate_rad_per_s=rate,
                         matched=True, stable=bool(k_im.stable)))
        j = im.joints
        F_in = (lambda x, m=m, j=j: methods.inertial_damping_feedback(m, j, x))
        F_sh = (lambda x, m=m, j=j, base=base: methods.sharf_feedback(m, j, base, x))
        # inertial damping's elastic-feedback gain: its elastic feedback alone at the budget
        d_in = methods.match_torque(m, j, F_in, x0, budget, t_end=t_end, samples=CSD_SAMPLES,
                                    budgeted=lambda x, F=F_in: F(x) - F(0.0))
        gain_in, scale_in = d_in.gain, 1.0
        if methods.INERTIAL_BUDGET == "total":  # then the whole feedback scaled to the budget
            d_in = methods.match_total_torque(m, j, F_in(gain_in), x0, budget, t_end=t_end,
                                              samples=CSD_SAMPLES)
            scale_in = d_in.gain
        d_sh = methods.match_torque(m, j, F_sh, x0, budget, t_end=t_end, samples=CSD_SAMPLES)
        for meth, d, gain, scale in (("inertial", d_in, gain_in, scale_in),
                                     ("sharf", d_sh, d_sh.gain, 1.0)):
            rows.append(dict(system=system, **cfg, method=meth, kappa_per_s=d.kappa, gain=gain,
                             scale=scale, peak_torque_Nm=d.peak_torque, torque_budget_Nm=budget,
                             peak_excursion_rad=d.peak_excursion,
                             peak_rate_rad_per_s=d.peak_rate, matched=d.matched,
                             stable=d.stable))
    df = pd.DataFrame(rows)
    # a design that missed its torque budget or lost stability is not a result: withheld
    df.loc[~(df.matched & df.stable), "kappa_per_s"] = np.nan
    keys = ["system", "laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    df["common"] = df.groupby(keys, dropna=False).kappa_per_s.transform(
        lambda k: bool(k.notna().all()))
    return df


@cached
def csd_r2_results() -> pd.DataFrame:
    """r² of CM, ADM and MIM against IM, inertial damping and Sharf's method."""
    d = csd_results()
    keys = ["theta_s1_deg", "theta_s2_deg"]
    g = _grid(CSD_OLS_STEP_DEG)
    o = pf.correlations(d[d.system == "OLS"], pf.ols_maps(g, g), keys)
    o.insert(0, "system", "OLS")
    out = [o]
    g = _grid(CSD_LS_STEP_DEG)
    for L2 in LS_LAURA2_DEG:
        mp = recipes.laura_sara_grid(L2, g, g, progress=False)
        tidy = mp.melt(id_vars=keys, value_vars=["cm_norm", "adm_norm", "mim_norm"],
                       var_name="map")
        tidy["map"] = tidy["map"].str.replace("_norm", "", regex=False)
        sub = d[(d.system == "LAURA-SARA") & (d.laura2_deg == L2)]
        r = pf.correlations(sub, tidy, keys)
        r.insert(0, "laura2_deg", L2)
        r.insert(0, "system", "LAURA-SARA")
        out.append(r)
    return pd.concat(out, ignore_index=True)


def den_hartog_rows() -> pd.DataFrame:
    """Appendix B's tuning (eq. B.5-B.8) against Den Hartog's optimum over mass ratios ``mu``.

    ``mu, ratio_appendix_b, ratio_den_hartog, zeta_appendix_b, zeta_den_hartog``.
    """
    rows = []
    for mu in (0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0):
        r, z = tuning.appendix_b_tuning(1.0, mu, 1.0)
        rows.append(dict(mu=mu, ratio_appendix_b=r, ratio_den_hartog=float(
            tuning.den_hartog_ratio(mu)), zeta_appendix_b=z,
            zeta_den_hartog=float(tuning.den_hartog_zeta(mu))))
    return pd.DataFrame(rows)
