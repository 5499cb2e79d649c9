"""Beyond the thesis: the studies behind notebook 08's tables (Chapter 7's open questions).

The ζ sweep and Den Hartog's tuning, IM retuning (fixed point, oracle scale, online), the
decentralised-PD bound search with the LQR reference, the configuration each map picks, and
the Chapter 1 methods at IM's total peak joint torque; read by :mod:`mmlib.results.beyond`, where the
tables and the ``beyond`` scorecard group are described.

References
----------
Van Vliet (1997), Chapter 1, §3.4, §5.1-5.2, §6.3, Chapter 7, Appendix B.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from .. import bounds, grids, methods, recipes, simulate, sweeps, tuning
from .. import observers as _observers
from .. import performance as pf
from ..cache import cached
from ..models import SARA_BASE, VS_SYSTEMS
from . import structural as _structural

__all__ = ["VS_STEP_DEG", "OLS_STEP_DEG", "LS_STEP_DEG", "LS_LAURA2_DEG", "BOUND_VS_STEP_DEG",
           "BOUND_OLS_STEP_DEG", "BOUND_LS_STEP_DEG", "LQR_STEP_DEG", "ONLINE_OLS_STEP_DEG",
           "ONLINE_LS_STEP_DEG", "CSD_OLS_STEP_DEG", "CSD_LS_STEP_DEG", "TOP_SHARE",
           "zeta_results", "best_zeta", "zeta_pareto", "den_hartog_rows", "retuning_results",
           "retuning_summary", "online_summary", "ZETA_RELEASE_PERIODS", "ONLINE_LIMIT_MARGIN",
           "bound_results", "bound_appendix_b_check", "OUTPUT_FEEDBACK_STEP_DEG",
           "choice_results", "csd_results", "csd_r2_results", "csd_observer_sensitivity",
           "csd_observer_summary", "CSD_ACCEL_NOISES", "CSD_ACCEL_NOISE", "IM_ZETA", "ZETAS",
           "VS_SYSTEMS"]

#: The design ζ of IM and the ζ values of the sweep, as the tables and claims state them.
IM_ZETA = recipes.IM_ZETA
ZETAS = tuning.ZETAS


#: Grid steps of issue 14: VS link angle 5 deg, OLS 15 deg, LAURA-SARA 45 deg.
VS_STEP_DEG = 5.0


OLS_STEP_DEG = 15.0


LS_STEP_DEG = 45.0


#: LAURA elbow angles of the experiments (§6.2).
LS_LAURA2_DEG = (-15.0, 60.0)


#: The best decentralised PD is searched on the grids of the other tables (VS 5 deg, OLS
#: 15 deg, LAURA-SARA 45 deg at both LAURA angles), spent once by ``python -m mmlib tables``
#: (cached); notebook 08 reads the written table instead of searching again.
BOUND_VS_STEP_DEG = VS_STEP_DEG


BOUND_OLS_STEP_DEG = OLS_STEP_DEG


BOUND_LS_STEP_DEG = LS_STEP_DEG


#: LAURA-SARA at both experimental LAURA angles.
BOUND_LS_LAURA2_DEG = LS_LAURA2_DEG


#: Search options of :func:`mmlib.bounds.damping_bound_batch` used for the tables: the
#: compass search from every start to a step of 0.25 in log-gains (its end points are the
#: spread of the search-quality columns), then the Nelder-Mead polish from the best, 40
#: iterations per simplex size of :data:`mmlib.bounds.POLISH_SCALES` (the cost of the table:
#: every point is an eigen-decomposition and, where it would be taken, a torque history).
BOUND_OPTIONS = dict(max_iter=40, min_step=0.25, polish=40)


#: Systems whose P-PED plant (all micro joints free) is searched as well; elsewhere the
#: P-PED gains enter the search as candidates only (their kappa, not a search from them).
#: VS has one plant for both methods.
BOUND_SEARCH_PPED_PLANT = ("OLS",)


#: A best found whose peak torque is within this fraction of the limit is "at the limit".
BOUND_AT_LIMIT = 0.01


#: The output-feedback reference (full P, D on the same encoders) on the OLS configurations
#: with both angles multiples of 90 deg.
OUTPUT_FEEDBACK_STEP_DEG = 90.0


#: The grid of the LQR reference of :func:`mmlib.bounds.lqr_reference` (the same subset).
LQR_STEP_DEG = OUTPUT_FEEDBACK_STEP_DEG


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
#: Process-noise intensities of the observer sensitivity (:func:`csd_observer_sensitivity`):
#: :data:`mmlib.observers.ACCEL_NOISE` (not given by the thesis, a named option) and two
#: decades either side of it.
CSD_ACCEL_NOISES = (0.01, 0.1, 1.0, 10.0, 100.0)


#: The default of those, :data:`mmlib.observers.ACCEL_NOISE` (the ``measured`` rows of
#: ``csd_methods``), for the tables and claims.
CSD_ACCEL_NOISE = _observers.ACCEL_NOISE
#: Configurations of the observer sensitivity: OLS where both angles are multiples of this
#: step (16 of the 45 deg grid) ...
CSD_SENS_OLS_STEP_DEG = 90.0
#: ... and LAURA-SARA at these LAURA elbow angles and SARA shoulder angles, the SARA elbow on
#: the whole 90 deg grid (8 of the 31 configurations: a match on the plant-plus-observer loop
#: costs ~0.2 s on LAURA-SARA, ~0.05 s on OLS).
CSD_SENS_LS_LAURA2_DEG = (-15.0,)
CSD_SENS_LS_S1_DEG = (-180.0, 0.0)


#: "Top 10 %" of :func:`configuration_choice`.
TOP_SHARE = 0.10


_Q_B0 = pf.Q_B0


#: LAURA-SARA release for the online simulation: 1 cm along y of the SARA base (x, y, theta),
#: the OLS/VS deflection of §5.1.2 applied to the SARA base.
_LS_Q0 = (0.0, 0.01, 0.0)


_LS_IM = dict(diagonal=True, reduction=recipes.IM_REDUCTION)  # the experiments' IM (§6.2.2)


#: The release of ``ch6_predicted`` (:data:`mmlib.studies.chapter6.PREDICTED_RELEASE`): 1 cm of
#: y_S0 alone, x_S0 and theta_S0 free in the static shape; the retuning study reports how much
#: of the strain energy its first-mode pole holds beside that of :data:`_LS_Q0`.
_CH6_RELEASE = (("y_S0",), (0.01,))


def _grid(step):
    return grids.circle(step)


#: The structural-damping readings the LAURA-SARA studies take (``damping=``): the keys of
#: :data:`mmlib.studies.structural.DAMPING`.  ``"none"`` (default) is the design model of
#: the thesis and every system; any other reading runs LAURA-SARA alone (Table 2.5
#: measured its damping, §2.4.2; no other system has a measurement), its plants carrying
#: the passive damping ``C`` (:attr:`mmlib.structures.LinearModel.C`) and its gains
#: designed on the undamped model, as the experimenters designed them (§6.2): the damping
#: enters the plant only (the Kalman filter of the measured information runs on the damped
#: plant, :func:`mmlib.observers.kalman_observer`).
DAMPING_READINGS = tuple(_structural.DAMPING)


def _check_damping(damping):
    if damping not in _structural.DAMPING:
        raise ValueError(f"damping must be one of {DAMPING_READINGS}, got {damping!r}")
    return damping != "none"


def _damped(gs, damping):
    """``gs`` with its model carrying the passive damping of ``damping`` (None stays None)."""
    if gs is None or damping == "none":
        return gs
    return replace(gs, model=gs.model.with_damping(
        _structural.damping_matrix(gs.model, damping)))


def _configs(damping="none"):
    """``(system, config dict, builder(zeta) -> IM GainSet)`` for every system of the sweep
    (LAURA-SARA alone, its plants damped, for a ``damping`` other than ``"none"``)."""
    out = []
    ls_only = _check_damping(damping)
    for s in () if ls_only else VS_SYSTEMS:
        for a in _grid(VS_STEP_DEG):
            out.append((s, dict(theta_r_deg=a),
                        lambda z, s=s, a=a: recipes.vs_gains("im", s, a, zeta=z)))
    for a in () if ls_only else _grid(OLS_STEP_DEG):
        for b in _grid(OLS_STEP_DEG):
            out.append(("OLS", dict(theta_s1_deg=a, theta_s2_deg=b),
                        lambda z, a=a, b=b: recipes.ols_gains("im", a, b, 0.0, diagonal=True,
                                                              zeta=z)))
    for L2 in LS_LAURA2_DEG:
        for a in _grid(LS_STEP_DEG):
            for b in _grid(LS_STEP_DEG):
                out.append(("LAURA-SARA", dict(laura2_deg=L2, theta_s1_deg=a, theta_s2_deg=b),
                            lambda z, L2=L2, a=a, b=b: _damped(recipes.laura_sara_gains(
                                "im", L2, a, b, 0.0, zeta=z, **_LS_IM), damping)))
    return out


def _try(build, *args, **kwargs):
    try:
        return build(*args, **kwargs)
    except ValueError:  # diagonal IM without a real solution (eq. 3.37)
        return None


#: The ζ sweep's release (§5.1.2): its peak joint excursion and rate are read over this many
#: periods of the configuration's locked first mode (the same window for every ζ and for the
#: Den Hartog tuning at a configuration), on :data:`CSD_SAMPLES` samples as the csd table does.
ZETA_RELEASE_PERIODS = 10.0


def _base_release(system, plant, joints):
    """The release of §5.1.2 on ``plant``: 1 cm of ``y_b`` (``theta_b`` held), on LAURA-SARA 1 cm
    of ``y_S0`` (``x_S0``, ``theta_S0`` held), ``joints`` rigid at ``t = 0``; every study here
    releases from it (the csd study passes the same base and deflection)."""
    if system == "LAURA-SARA":
        return simulate.base_deflection_state(plant, list(SARA_BASE), _LS_Q0, rigid=joints)
    return simulate.base_deflection_state(plant, ["y_b", "theta_b"], _Q_B0, rigid=joints)


def _release(system, g):
    """:func:`_base_release` of ``g``'s plant and joints."""
    return _base_release(system, g.plant(), g.joints)


@cached
def zeta_results(damping: str = "none") -> pd.DataFrame:
    """The ζ sweep and the Den Hartog tuning, with each release's peak joint excursion and rate.

    Every row is one gain set at one configuration: its eigenvalue κ (the first-mode pole)
    and the peak joint excursion ``|q_r|`` and rate ``|q_r'|`` of the release of §5.1.2
    (:func:`mmlib.tuning.release_joint_peaks`, over :data:`ZETA_RELEASE_PERIODS` locked
    periods): the two sides of the trade-off §5.1.2 states ("the best damping is expected as
    ζ → 0, but larger values of ζ are required to limit the magnitude of micro-manipulator
    joint motions"), summarised by :func:`zeta_pareto`.  ``damping``: the structural-damping
    reading of LAURA-SARA's plants (:data:`DAMPING_READINGS`; not ``"none"``: LAURA-SARA
    alone).
    """
    rows, sets = [], []
    for system, cfg, build in _configs(damping):
        base = _try(build, recipes.IM_ZETA)
        mu = np.nan if base is None else tuning.effective_mass_ratio(base.plant(), base.joints)
        zdh = float(tuning.den_hartog_zeta(mu)) if np.isfinite(mu) else np.nan
        if base is not None:
            x0 = _release(system, base)
            w1 = float(np.asarray(base.info["omega_tuned"], float)[0])
            t = np.linspace(0.0, ZETA_RELEASE_PERIODS * 2 * np.pi / w1, CSD_SAMPLES)
        cands = [("im", z, _try(build, z)) for z in tuning.ZETAS]
        cands.append(("den_hartog", zdh, None if base is None else _try(
            tuning.retuned_im, base, float(tuning.den_hartog_ratio(mu)), zeta=zdh)))
        for name, z, g in cands:
            exc = rate = np.nan
            if g is not None:
                exc, rate = tuning.release_joint_peaks(g, x0, t)
            rows.append(dict(system=system, **cfg, tuning=name, zeta=z, mu_eff=mu,
                             zeta_den_hartog=zdh, peak_excursion_rad=exc,
                             peak_rate_rad_per_s=rate))
            sets.append(g)
    df = pd.DataFrame(rows)
    ok = [i for i, g in enumerate(sets) if g is not None]
    k = sweeps.gain_sets_kappa([sets[i] for i in ok], missing="nan")
    df["kappa_per_s"] = np.nan
    df.loc[ok, "kappa_per_s"] = k.kappa_per_s.to_numpy()
    return df


_CFG_COLS = ["theta_r_deg", "laura2_deg", "theta_s1_deg", "theta_s2_deg"]


def _zeta_common(df: pd.DataFrame, cols) -> pd.DataFrame:
    """IM rows of the ζ sweep at the configurations where every ζ has every one of ``cols``."""
    im = df[df.tuning == "im"]
    keys = ["system"] + [c for c in _CFG_COLS if c in im]
    fin = np.isfinite(im[list(cols)].to_numpy(float)).all(axis=1)
    full = pd.Series(fin, index=im.index).groupby(
        [im[k] for k in keys], dropna=False).transform("all")
    return im[full.to_numpy()]


def best_zeta(df: pd.DataFrame) -> pd.DataFrame:
    """Per system: mean κ per ζ and the share of configurations whose best ζ is each value.

    Over the configurations where every ζ has a κ (``configurations``, of
    ``configurations_all``).
    """
    im = _zeta_common(df, ["kappa_per_s"])
    keys = ["system"] + [c for c in _CFG_COLS if c in im]
    idx = im.groupby(keys, dropna=False).kappa_per_s.idxmax()
    best = im.loc[idx]
    share = best.groupby("system").zeta.value_counts(normalize=True).rename("share_best")
    mean = im.groupby(["system", "zeta"]).kappa_per_s.mean().rename("mean_kappa_per_s")
    out = pd.concat([mean, share], axis=1).fillna({"share_best": 0.0}).reset_index()
    n = best.groupby("system").size()
    alls = df[df.tuning == "im"].drop_duplicates(keys).groupby("system").size()
    out["configurations"] = out.system.map(n)
    out["configurations_all"] = out.system.map(alls)
    return out


def zeta_pareto(df: pd.DataFrame) -> pd.DataFrame:
    """κ against joint motion over ζ, per system: the Pareto front of §5.1.2's trade-off.

    Per system and ζ, over the configurations where every ζ has a κ and a peak excursion
    (``configurations`` of ``configurations_all``): the mean κ, the mean and median peak
    joint excursion and the mean peak rate of the release; ``pareto`` marks the ζ that no
    other ζ beats on both mean κ (up) and mean excursion (down)
    (:func:`mmlib.tuning.pareto_efficient`).  ``best_kappa`` marks the ζ of the largest mean
    κ: every ζ below it is dominated (less κ for more motion) wherever the excursion falls
    with ζ.
    """
    im = _zeta_common(df, ["kappa_per_s", "peak_excursion_rad", "peak_rate_rad_per_s"])
    keys = ["system"] + [c for c in _CFG_COLS if c in im]
    alls = df[df.tuning == "im"].drop_duplicates(keys).groupby("system").size()
    out = im.groupby(["system", "zeta"]).agg(
        configurations=("kappa_per_s", "size"), mean_kappa_per_s=("kappa_per_s", "mean"),
        mean_peak_excursion_rad=("peak_excursion_rad", "mean"),
        median_peak_excursion_rad=("peak_excursion_rad", "median"),
        mean_peak_rate_rad_per_s=("peak_rate_rad_per_s", "mean")).reset_index()
    out["configurations_all"] = out.system.map(alls)
    out["pareto"] = False
    out["best_kappa"] = False
    for s, g in out.groupby("system"):
        out.loc[g.index, "pareto"] = tuning.pareto_efficient(g.mean_kappa_per_s,
                                                             g.mean_peak_excursion_rad)
        out.loc[g.mean_kappa_per_s.idxmax(), "best_kappa"] = True
    return out


#: Within this factor of a limit of :class:`mmlib.tuning.OnlineRetuning`'s tuning scale at the
#: end of the release, the online estimate ran into the limit rather than settled: the limit,
#: not the estimator, set the gains, and the row is flagged (``online_at_limit``) and left out
#: of the means that judge online retuning.
ONLINE_LIMIT_MARGIN = 1.05


@cached
def retuning_results(damping: str = "none") -> pd.DataFrame:
    """IM as designed, at the fixed point of retuning, at the oracle scale, and retuned online.

    Columns: ``kappa_fixed_per_s`` (IM as designed, first-mode pole); ``kappa_fixed_point_per_s``
    (NaN where the iteration did not converge); ``kappa_oracle_scale_per_s`` and
    ``oracle_scale``, the per-configuration oracle :func:`mmlib.tuning.im_best_scale` (it
    searches the κ it is judged by); on the online subset the time-history κ of the release
    with the gains as designed (``kappa_designed_th_per_s``) and retuned online
    (``kappa_online_per_s``), both on :class:`mmlib.tuning.OnlineRetuning`'s window, the
    same release fitted in the Chapter 5 window (``kappa_designed_fit_window_per_s``,
    :func:`mmlib.performance.case_kappa`, the window of ``ch6_predicted``, LAURA-SARA only:
    NaN where it refuses the record because a lightly damped mode never dies out), the share of the strain
    energy the first-mode pole holds at the release, at the start and at the end of the online
    fit window (:func:`mmlib.tuning.first_mode_strain_share`) and, for LAURA-SARA, at the
    release of ``ch6_predicted`` (``first_mode_share_ch6_release``), and ``online_at_limit``
    (:data:`ONLINE_LIMIT_MARGIN`; NA where not simulated).  ``damping``: as
    :func:`zeta_results` (retuning reads the damped loop's poles and records; the designs
    it retunes are undamped IM's, :func:`mmlib.tuning.retuned_im`).
    """
    rows, sets = [], []
    for system, cfg, build in _configs(damping):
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
    df["kappa_oracle_scale_per_s"] = kb
    df["oracle_scale"] = sb
    # online retuning from the joint encoder (time-history kappa, with its like-for-like
    # reference: the same simulation and fit with the gains as designed)
    for col in ("kappa_designed_th_per_s", "kappa_online_per_s", "online_final_scale",
                "kappa_designed_fit_window_per_s", "first_mode_share_release",
                "first_mode_share_fit_start", "first_mode_share_fit_end",
                "first_mode_share_ch6_release"):
        df[col] = np.nan
    sch = tuning.OnlineRetuning()
    df["online_updates"] = pd.array([pd.NA] * len(df), dtype="Int64")
    lo, hi = tuning.OnlineRetuning().scale_limits
    for i, g in enumerate(sets):
        step = ONLINE_OLS_STEP_DEG if df.system.iloc[i] == "OLS" else ONLINE_LS_STEP_DEG
        if df.theta_s1_deg.iloc[i] % step or df.theta_s2_deg.iloc[i] % step:
            continue
        x0 = _release(df.system.iloc[i], g)
        ref = tuning.im_online(g, x0, zeta=recipes.IM_ZETA, update=False)
        onl = tuning.im_online(g, x0, zeta=recipes.IM_ZETA)
        df.loc[i, "kappa_designed_th_per_s"] = ref.kappa
        df.loc[i, "kappa_online_per_s"] = onl.kappa
        df.loc[i, "online_final_scale"] = onl.final_scale
        df.loc[i, "online_updates"] = onl.updates
        T1 = 2 * np.pi / float(np.asarray(g.info["omega_tuned"], float)[0])
        sh = tuning.first_mode_strain_share(g, x0, [0.0, sch.fit_start_periods * T1,
                                                    sch.periods * T1])
        df.loc[i, ["first_mode_share_release", "first_mode_share_fit_start",
                   "first_mode_share_fit_end"]] = sh
        if df.system.iloc[i] == "LAURA-SARA":  # the window question is LAURA-SARA's
            df.loc[i, "kappa_designed_fit_window_per_s"] = pf.case_kappa(
                g, list(SARA_BASE), q_b0=list(_LS_Q0))["kappa_fit_per_s"]
            # the release of ch6_predicted: y_S0 alone
            x6 = simulate.base_deflection_state(g.plant(), list(_CH6_RELEASE[0]),
                                                list(_CH6_RELEASE[1]), rigid=g.joints)
            df.loc[i, "first_mode_share_ch6_release"] = tuning.first_mode_strain_share(
                g, x6, [0.0])[0]
    # within ONLINE_LIMIT_MARGIN of a limit of the tuning scale: the estimate ran away
    fs = df.online_final_scale
    at = (fs <= ONLINE_LIMIT_MARGIN * lo) | (fs >= hi / ONLINE_LIMIT_MARGIN)
    df["online_at_limit"] = pd.array(np.where(fs.notna(), at, pd.NA), dtype="boolean")
    return df


def _group_keys(df):
    return ["system", "laura2_deg"] if "laura2_deg" in df else ["system"]


def retuning_summary(rt: pd.DataFrame) -> pd.DataFrame:
    """Means of IM as designed, at the fixed point and at the oracle scale over one common set.

    Per system (and LAURA angle): ``configurations``, ``common`` (the configurations where
    all three eigenvalue κ exist: the fixed point converged and a scale qualified), the
    means over ``common`` (``mean_kappa_designed_per_s``, ``mean_kappa_fixed_point_per_s``,
    ``mean_kappa_oracle_scale_per_s``), ``left_out`` with the mean designed κ there
    (``mean_kappa_designed_left_out_per_s``), the converged share and the median oracle
    scale.
    """
    cols = ["kappa_fixed_per_s", "kappa_fixed_point_per_s", "kappa_oracle_scale_per_s"]
    rows = []
    for key, g in rt.groupby(_group_keys(rt), dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        c = g[cols].notna().all(axis=1)
        rows.append(dict(zip(_group_keys(rt), key), configurations=len(g), common=int(c.sum()),
                         left_out=int((~c).sum()),
                         mean_kappa_designed_per_s=g.kappa_fixed_per_s[c].mean(),
                         mean_kappa_fixed_point_per_s=g.kappa_fixed_point_per_s[c].mean(),
                         mean_kappa_oracle_scale_per_s=g.kappa_oracle_scale_per_s[c].mean(),
                         mean_kappa_designed_left_out_per_s=g.kappa_fixed_per_s[~c].mean(),
                         converged_share=float(g.fixed_point_converged.mean()),
                         median_oracle_scale=float(g.oracle_scale.median())))
    return pd.DataFrame(rows)


def online_summary(rt: pd.DataFrame, by=None) -> pd.DataFrame:
    """Online retuning against the gains as designed, one source for the notebook and the claims.

    Per group (default system and LAURA angle): ``simulated`` (online releases run),
    ``fitted`` (of those, the envelope fit accepted the online record), ``with_reference``
    (both time-history κ, online and as designed: the like-for-like pairs), ``at_limit`` (of those, the estimate
    ended at a limit of the tuning scale: the limit set the gains, not the estimator),
    ``judged`` (pairs not at a limit) and over them the mean κ online and as designed and
    their ratio (``ratio``, NaN without a judged pair); the same ratio over all pairs
    (``ratio_with_limit``) shows what the limit rows would add.
    Which pole the time-history κ measures, over the pairs: the median ratio of the designed
    time-history κ to the first-mode pole (``median_th_over_first_mode``), the Chapter 5
    window's fit of the same release (``fit_window_refused``: the records it refuses;
    ``median_fit_window_over_first_mode`` over the others), and the median share of the
    strain energy held by the first-mode pole at the release, at the start and the end of
    the online window and at the release of ``ch6_predicted`` (``median_first_mode_share_*``).
    """
    by = _group_keys(rt) if by is None else list(by)
    sim = rt[rt.online_final_scale.notna()]
    rows = []
    for key, g in sim.groupby(by, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        p = g[g.kappa_online_per_s.notna() & g.kappa_designed_th_per_s.notna()]
        lim = p.online_at_limit.fillna(False).astype(bool)
        j = p[~lim]
        rows.append(dict(
            zip(by, key), simulated=len(g), fitted=int(g.kappa_online_per_s.notna().sum()),
            with_reference=len(p), at_limit=int(lim.sum()),
            judged=len(j), mean_kappa_online_per_s=j.kappa_online_per_s.mean(),
            mean_kappa_designed_th_per_s=j.kappa_designed_th_per_s.mean(),
            ratio=(j.kappa_online_per_s.mean() / j.kappa_designed_th_per_s.mean()
                   if len(j) else np.nan),
            ratio_with_limit=p.kappa_online_per_s.mean() / p.kappa_designed_th_per_s.mean(),
            median_th_over_first_mode=(p.kappa_designed_th_per_s / p.kappa_fixed_per_s).median(),
            fit_window_refused=int(p.kappa_designed_fit_window_per_s.isna().sum()),
            median_fit_window_over_first_mode=(p.kappa_designed_fit_window_per_s /
                                               p.kappa_fixed_per_s).median(),
            **{f"median_first_mode_share_{w}": p[f"first_mode_share_{w}"].median()
               for w in ("release", "fit_start", "fit_end", "ch6_release")}))
    return pd.DataFrame(rows)


def _bound_cases(damping="none"):
    """``(system, cfg, im GainSet, {pped method: GainSet (diagonal)}, {full pped: GainSet})``."""
    out = []
    ls_only = _check_damping(damping)
    for s in () if ls_only else VS_SYSTEMS:
        for a in _grid(BOUND_VS_STEP_DEG):
            out.append((s, dict(theta_r_deg=a), recipes.vs_gains("im", s, a),
                        {m: recipes.vs_gains(m, s, a) for m in ("pped_a", "pped_b")}, {}))
    for a in () if ls_only else _grid(BOUND_OLS_STEP_DEG):
        for b in _grid(BOUND_OLS_STEP_DEG):
            gs = recipes.ols_gain_sets(a, b, 0.0)
            full = recipes.ols_gain_sets(a, b, 0.0, methods=("pped_a", "pped_b"),
                                         diagonal=dict(pped_a=False, pped_b=False))
            out.append(("OLS", dict(theta_s1_deg=a, theta_s2_deg=b), gs["im"],
                        {m: gs[m] for m in ("pped_a", "pped_b")}, full))
    for L2 in BOUND_LS_LAURA2_DEG:
        for a in _grid(BOUND_LS_STEP_DEG):
            for b in _grid(BOUND_LS_STEP_DEG):
                im = _damped(_try(recipes.laura_sara_gains, "im", L2, a, b, 0.0, **_LS_IM),
                             damping)
                if im is None:
                    continue
                pp = _damped(recipes.laura_sara_gains("pped", L2, a, b, 0.0, diagonal=True),
                             damping)
                out.append(("LAURA-SARA", dict(laura2_deg=L2, theta_s1_deg=a, theta_s2_deg=b),
                            im, {"pped": pp}, {}))
    return out


def _bound_over(groups, structure="decentralised"):
    """Run the batched search per plant structure; returns {(case, structure key): Bound}.

    ``groups``: ``{(names, joints, search): [(case, plant, starts, TorqueLimit)]}``; where
    ``search`` is False only the starts are evaluated (no compass steps, no polish, no
    default starts).
    """
    out = {}
    for key, items in groups.items():
        opts = dict(BOUND_OPTIONS) if key[2] else dict(max_iter=0, default_starts=(), polish=0)
        res = bounds.damping_bound_batch([it[1] for it in items], list(key[1]),
                                         starts=[it[2] for it in items],
                                         torque=[it[3] for it in items],
                                         objective="slowest_strain", structure=structure, **opts)
        for it, r in zip(items, res):
            out[(it[0], key)] = r
    return out


def _torque_ratio(system, gs, budget, t_end):
    """Peak torque of ``gs`` after its release over ``budget`` (same samples); NaN unstable."""
    m = gs.plant()
    x0 = _base_release(system, m, gs.joints)
    pk = bounds.pd_peak_torque(m, gs.joints, gs.P, gs.D, x0, t_end=t_end, samples=CSD_SAMPLES)
    return pk / budget if np.isfinite(pk) else np.nan


@cached
def bound_results(damping: str = "none") -> pd.DataFrame:
    """The best decentralised joint PD found at IM's peak torque (a lower bound on the optimum).

    Per configuration, :func:`mmlib.bounds.damping_bound_batch` maximises the slowest
    strain-carrying pole's κ over diagonal ``P >= 0``, ``D >= 0`` on IM's joints (and, on
    :data:`BOUND_SEARCH_PPED_PLANT`, on P-PED's joints), subject to the peak joint torque of
    IM after the release of §5.1.2, read on the samples of the Chapter 1 comparison
    (:data:`CSD_SAMPLES` points over ten periods of IM's first-mode pole, as
    :func:`csd_results`).  Starts: IM's gains (at the limit by definition), P-PED's
    (diagonal, where over the limit scaled down or dropped) and the reference multiples of
    :data:`mmlib.bounds.DEFAULT_STARTS`; compass search, then a Nelder-Mead polish.  The
    first-mode κ of the same gains is a second column.  On the OLS configurations with both
    angles multiples of :data:`OUTPUT_FEEDBACK_STEP_DEG`, the same search over full
    (coupled) ``P``, ``D`` -- output feedback of the same joint encoders, angles and rates
    -- at the same torque limit, started from the decentralised best (and the reference
    multiples), on the plant whose search gave it.  ``damping``: as :func:`zeta_results`
    (the search runs on the damped plant, the budget is damped IM's peak torque).
    """
    cases = _bound_cases(damping)
    ims = [c[2] for c in cases]
    k_im = sweeps.gain_sets_kappa(ims)
    groups: dict = {}
    budgets, t_ends, limits = [], [], []
    for c, (system, cfg, im, pp, full) in enumerate(cases):
        m = im.plant()
        t_end = 10.0 / max(float(k_im.freq_hz.iloc[c]), 1e-3)
        x0 = _base_release(system, m, im.joints)
        budget = bounds.pd_peak_torque(m, im.joints, im.P, im.D, x0, t_end=t_end,
                                       samples=CSD_SAMPLES)
        lim = bounds.TorqueLimit(x0, t_end, CSD_SAMPLES, budget)
        budgets.append(budget)
        t_ends.append(t_end)
        g0 = next(iter(pp.values()))
        mp = g0.plant()
        pp_starts = [(g.P, g.D) for g in pp.values()]
        if mp.names == m.names and g0.joints == im.joints:  # one plant for both methods (VS)
            items = [((tuple(m.names), tuple(im.joints), True), m, [(im.P, im.D)] + pp_starts,
                      lim)]
        else:
            search = system in BOUND_SEARCH_PPED_PLANT
            limp = bounds.TorqueLimit(_base_release(system, mp, g0.joints), t_end, CSD_SAMPLES,
                                      budget)
            items = [((tuple(m.names), tuple(im.joints), True), m, [(im.P, im.D)], lim),
                     ((tuple(mp.names), tuple(g0.joints), search), mp, pp_starts, limp)]
        limits.append(items)
        for key, plant, st, li in items:
            groups.setdefault(key, []).append((c, plant, st, li))
    res = _bound_over(groups)
    rows, winners = [], []
    for c, (system, cfg, im, pp, full) in enumerate(cases):
        mine = [(key, r) for (cc, key), r in res.items() if cc == c]
        key, b = max(mine, key=lambda kr: kr[1].kappa if np.isfinite(kr[1].kappa) else -np.inf)
        winners.append((key, b))
        # how far the winning plant's best is above the other plant's (NaN with one plant):
        # within the search's cross-machine spread the winner may change (check.py's Band)
        others = [r.kappa for k, r in mine if k != key and np.isfinite(r.kappa)]
        margin = float(b.kappa / max(others) - 1.0) if others and max(others) > 0 else np.nan
        fin = b.kappa_start_finals[np.isfinite(b.kappa_start_finals)]
        ratio = b.peak_torque / budgets[c]
        rows.append(dict(
            system=system, **cfg, kappa_best_per_s=b.kappa,
            kappa_best_first_mode_per_s=b.kappa_first_mode, best_from_start=b.from_start,
            best_plant="im" if list(key[1]) == list(im.joints) else "pped",
            plant_margin=margin,
            torque_budget_Nm=budgets[c], best_torque_ratio=ratio,
            best_at_torque_limit=bool(ratio >= 1.0 - BOUND_AT_LIMIT),
            search_starts=int(b.kappa_start_finals.size),
            search_starts_dropped=int(b.kappa_start_finals.size - fin.size),
            search_spread=float((fin.max() - fin.min()) / fin.max()) if fin.size else np.nan,
            polish_gain=b.kappa / b.kappa_compass))
    df = pd.DataFrame(rows)
    df["kappa_im_per_s"] = k_im.kappa_per_s.to_numpy()
    df["kappa_im_slowest_per_s"] = sweeps.gain_sets_kappa(
        ims, dominant="slowest_strain").kappa_per_s.to_numpy()
    df["im_fraction"] = df.kappa_im_slowest_per_s / df.kappa_best_per_s
    for slot, suffix in ((3, ""), (4, "_full")):
        names = sorted({m for c in cases for m in c[slot]})
        for m in names:
            at = [i for i, c in enumerate(cases) if m in c[slot]]
            gsl = [cases[i][slot][m] for i in at]
            for col, rule in (("", "first_mode"), ("_slowest", "slowest_strain")):
                k = sweeps.gain_sets_kappa(gsl, dominant=rule, missing="nan").kappa_per_s
                df[f"kappa_{m}{suffix}{col}_per_s"] = np.nan
                df.loc[at, f"kappa_{m}{suffix}{col}_per_s"] = k.to_numpy()
            df[f"{m}{suffix}_fraction"] = (df[f"kappa_{m}{suffix}_slowest_per_s"]
                                          / df.kappa_best_per_s)
            df[f"{m}{suffix}_torque_ratio"] = np.nan
            df.loc[at, f"{m}{suffix}_torque_ratio"] = [
                _torque_ratio(cases[i][0], cases[i][slot][m], budgets[i], t_ends[i]) for i in at]
    # the output-feedback reference: full P, D on the same encoders, coarse OLS subset
    sub: dict = {}
    for c, (system, cfg, im, pp, full) in enumerate(cases):
        if system != "OLS" or cfg["theta_s1_deg"] % OUTPUT_FEEDBACK_STEP_DEG or \
                cfg["theta_s2_deg"] % OUTPUT_FEEDBACK_STEP_DEG:
            continue
        key, b = winners[c]
        plant, _, li = next((pl, st, li) for k2, pl, st, li in limits[c] if k2 == key)
        sub.setdefault((key[0], key[1], True), []).append((c, plant, [(b.P, b.D)], li))
    df["kappa_coupled_per_s"] = np.nan
    df["kappa_coupled_first_mode_per_s"] = np.nan
    df["coupled_torque_ratio"] = np.nan
    for (c, _), r in _bound_over(sub, structure="coupled").items():
        df.loc[c, "kappa_coupled_per_s"] = r.kappa
        df.loc[c, "kappa_coupled_first_mode_per_s"] = r.kappa_first_mode
        df.loc[c, "coupled_torque_ratio"] = r.peak_torque / budgets[c]
    df["decentralised_fraction"] = df.kappa_best_per_s / df.kappa_coupled_per_s
    first = [c for c in ("system", "theta_r_deg", "laura2_deg", "theta_s1_deg", "theta_s2_deg")
             if c in df]
    return df[first + [c for c in df.columns if c not in first]]


#: Mass ratios ``m_r / m_b`` of the Appendix B check of the search (all below 4: B.5-B.8's
#: repeated conjugate pair is the optimum there).
BOUND_APPENDIX_B_MU = (0.05, 0.2, 1.0)


def bound_appendix_b_check(mus=BOUND_APPENDIX_B_MU) -> pd.DataFrame:
    """The search of the table on Appendix B's 2-DOF absorber against its analytic optimum.

    The absorber (base ``m_b = 2`` on ``k_b = 50``, micro mass ``m_r = mu m_b`` on the
    joint), searched with :data:`BOUND_OPTIONS` and no torque limit (Appendix B has none),
    against the slowest decay of B.5-B.8 (:func:`mmlib.msd.optimal_gains_analytic`,
    ``kappa = 2 zeta |sigma|``).

    Returns
    -------
    DataFrame
        ``mu, kappa_analytic_per_s, kappa_found_per_s, kappa_compass_per_s, ratio``.
    """
    from .. import msd
    from ..structures import LinearModel

    rows = []
    for mu in mus:
        m_b, k_b = 2.0, 50.0
        m_r = mu * m_b
        model = LinearModel(["x_b", "q_r"], np.array([[m_b + m_r, m_r], [m_r, m_r]]),
                            np.diag([k_b, 0.0]))
        k = 2 * msd.optimal_gains_analytic(m_b, m_r, k_b).slowest_decay_rate
        b = bounds.damping_bound(model, ["q_r"], **BOUND_OPTIONS)
        rows.append(dict(mu=mu, kappa_analytic_per_s=k, kappa_found_per_s=b.kappa,
                         kappa_compass_per_s=b.kappa_compass, ratio=b.kappa / k))
    return pd.DataFrame(rows)


def _choice(kap: pd.DataFrame, mp: pd.DataFrame, keys, by) -> list[dict]:
    """Rows of :func:`configuration_choice` for one manipulator (tidy κ and map tables).

    Per method: the best configuration of the grid (``best_*``, ``kappa_best_per_s``; where
    several tie within 1e-9 relative, as mirror-image configurations do, the first in grid
    order, and likewise for a map's pick and both top sets) and its true top :data:`TOP_SHARE`
    (``n_top`` configurations, at least one); per map beside it: its pick (its maximum),
    the κ there, the regret ``(κ_best − κ_pick) / κ_best`` and the share of the map's top
    ``n_top`` that is in the true top ``n_top`` (``top10_overlap``).
    """
    def ranked(v):  # ties (mirror-image configurations) within 1e-9 of the largest rank in
        return np.round(v / np.nanmax(np.abs(v)), 9)  # grid order on every machine

    rows = []
    for meth, ks in kap.groupby("method"):
        ks = ks.dropna(subset=["kappa_per_s"]).reset_index(drop=True)
        ks = ks.assign(_rank=ranked(ks.kappa_per_s.to_numpy()))
        top = ks.loc[ks._rank.idxmax()]
        best = float(top.kappa_per_s)
        n_top = max(1, int(round(TOP_SHARE * len(ks))))
        top_k = set(map(tuple, ks.nlargest(n_top, "_rank")[keys].to_numpy()))
        for name, ms in mp.groupby("map"):
            j = ks.merge(ms, on=keys)
            j = j.assign(_mrank=ranked(j.value.to_numpy()))
            pick = j.loc[j._mrank.idxmax()]
            top_m = set(map(tuple, j.nlargest(n_top, "_mrank")[keys].to_numpy()))
            rows.append(dict(**by, method=meth, map=name,
                             **{f"pick_{k}": pick[k] for k in keys},
                             kappa_pick_per_s=float(pick.kappa_per_s),
                             **{f"best_{k}": top[k] for k in keys},
                             kappa_best_per_s=best,
                             regret=float((best - pick.kappa_per_s) / best),
                             n_top=n_top, top10_overlap=len(top_k & top_m) / n_top))
    return rows


@cached
def choice_results(damping: str = "none") -> pd.DataFrame:
    """Map picks, their κ, regret and top-10 % overlap (see :func:`configuration_choice`).

    ``damping``: as :func:`zeta_results` (the κ of the damped loops; the maps are the
    thesis's, of the undamped design model).
    """
    rows = []
    if _check_damping(damping):
        return _choice_ls(damping, rows)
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
    return _choice_ls(damping, rows)


def _choice_ls(damping, rows):
    """:func:`choice_results`' LAURA-SARA rows appended to ``rows``."""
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
                    gs = _damped(_try(recipes.laura_sara_gains, m, L2, a, b, 0.0), damping)
                    if gs is not None:
                        sets.append(gs)
                        meta.append(dict(theta_s1_deg=a, theta_s2_deg=b, method=m))
        k = pd.concat([pd.DataFrame(meta), sweeps.gain_sets_kappa(sets, missing="nan")], axis=1)
        rows += _choice(k, tidy, ["theta_s1_deg", "theta_s2_deg"],
                        dict(system="LAURA-SARA", laura2_deg=L2))
    return pd.DataFrame(rows)


def _csd_cases(damping="none"):
    out = []
    for a in () if _check_damping(damping) else _grid(CSD_OLS_STEP_DEG):
        for b in _grid(CSD_OLS_STEP_DEG):
            out.append(("OLS", dict(theta_s1_deg=a, theta_s2_deg=b),
                        recipes.ols_gains("im", a, b, 0.0), ["y_b", "theta_b"], _Q_B0))
    for L2 in LS_LAURA2_DEG:
        for a in _grid(CSD_LS_STEP_DEG):
            for b in _grid(CSD_LS_STEP_DEG):
                im = _damped(_try(recipes.laura_sara_gains, "im", L2, a, b, 0.0, **_LS_IM),
                             damping)
                if im is not None:
                    out.append(("LAURA-SARA", dict(laura2_deg=L2, theta_s1_deg=a,
                                                   theta_s2_deg=b), im, list(SARA_BASE), _LS_Q0))
    return out


def _csd_release(im, base, q0):
    """Plant, release state, IM's κ row, ``t_end`` and IM's total peak joint torque."""
    m = im.plant()
    x0 = simulate.base_deflection_state(m, base, q0, rigid=im.joints)
    k_im = sweeps.gain_sets_kappa([im]).iloc[0]
    t_end = 10.0 / max(k_im.freq_hz, 1e-3)
    budget = bounds.pd_peak_torque(m, im.joints, im.P, im.D, x0, t_end=t_end,
                                   samples=CSD_SAMPLES)
    return m, x0, k_im, t_end, budget


@cached
def csd_results(damping: str = "none") -> pd.DataFrame:
    """IM, inertial damping and Sharf's method at IM's total peak joint torque, two informations.

    One budget for every method: the largest joint torque (all joints) over the release
    of IM, on :data:`CSD_SAMPLES` points of ``[0, t_end]``; each method's free gain (for
    inertial damping, the factor of its whole feedback, :data:`mmlib.methods.INERTIAL_BUDGET`)
    is matched to it on the same samples, and the peak joint excursion and rate of each
    release are reported beside κ (:func:`mmlib.simulate.joint_peaks`).  ``common`` marks
    the configurations where every method has a result (matched and stable): the set every
    comparison of means is taken over.  See :mod:`mmlib.methods`.

    ``information``: ``"ideal"``, the feedback of the exact state (the rows above), or
    ``"measured"``, the same feedback of the state estimated from what the rig measures
    (joint encoders and the links' strain gauges, the steady-state Kalman filter of
    :func:`mmlib.observers.kalman_observer`, started at zero: it does not know the
    deflection of the release).  The measured design starts from the ideal one's feedback
    before its scaling (inertial damping: stiff PD plus the elastic feedback at its matched
    gain; Sharf's method: at its matched gain) and is scaled by one factor (``scale``) to the
    same total peak joint torque over the same release and samples
    (:func:`mmlib.methods.match_total_torque` on the plant-plus-observer loop); its κ is
    that of the augmented loop (:meth:`mmlib.observers.Observer.kappa`).  IM feeds back its
    own joint angle and rate only (encoder and its difference, §2.5.1) and needs no
    estimator: its measured row repeats the ideal one.  ``common`` marks, per
    information, the configurations where every method has a result; ``common_all``
    those where every method has one in both informations (the set of the comparisons
    between the two).  The ideal rows come first, then the measured ones.  ``damping``: as
    :func:`zeta_results` (the methods' feedbacks are designed from ``M`` and ``K``, the
    budget is damped IM's peak torque, every loop is the damped plant's).
    """
    from .. import observers
    if methods.INERTIAL_BUDGET not in methods.INERTIAL_BUDGETS:  # a misspelt reading is refused
        raise ValueError(f"mmlib.methods.INERTIAL_BUDGET must be one of "
                         f"{tuple(methods.INERTIAL_BUDGETS)}, got {methods.INERTIAL_BUDGET!r}")
    rows, measured = [], []
    for system, cfg, im, base, q0 in _csd_cases(damping):
        m, x0, k_im, t_end, budget = _csd_release(im, base, q0)
        t = np.linspace(0.0, t_end, CSD_SAMPLES)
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
        # the same feedbacks of the state the rig's sensors give (Kalman filter from zero)
        obs = observers.kalman_observer(m, j)
        measured.append(dict(rows[-3], information="measured"))   # IM: joint feedback only
        for meth, G, gain in (("inertial", F_in(gain_in), gain_in),
                              ("sharf", F_sh(d_sh.gain), d_sh.gain)):
            d = methods.match_total_torque(m, j, G, x0, budget, t_end=t_end,
                                           samples=CSD_SAMPLES, observer=obs)
            measured.append(dict(system=system, **cfg, method=meth, kappa_per_s=d.kappa,
                                 gain=gain, scale=d.gain, peak_torque_Nm=d.peak_torque,
                                 torque_budget_Nm=budget, peak_excursion_rad=d.peak_excursion,
                                 peak_rate_rad_per_s=d.peak_rate, matched=d.matched,
                                 stable=d.stable, information="measured"))
    df = pd.DataFrame([dict(r, information="ideal") for r in rows] + measured)
    df = df[[c for c in df.columns if c != "information"] + ["information"]]
    # a design that missed its torque budget or lost stability is not a result: withheld
    df.loc[~(df.matched & df.stable), "kappa_per_s"] = np.nan
    keys = [k for k in ("system", "laura2_deg", "theta_s1_deg", "theta_s2_deg") if k in df]
    df["common"] = df.groupby(keys + ["information"], dropna=False).kappa_per_s.transform(
        lambda k: bool(k.notna().all()))
    df["common_all"] = df.groupby(keys, dropna=False).kappa_per_s.transform(
        lambda k: bool(k.notna().all()))
    return df


def _in_observer_sensitivity(system, cfg) -> bool:
    if system == "OLS":
        return all(float(cfg[k]) % CSD_SENS_OLS_STEP_DEG == 0.0
                   for k in ("theta_s1_deg", "theta_s2_deg"))
    return (float(cfg["laura2_deg"]) in CSD_SENS_LS_LAURA2_DEG
            and float(cfg["theta_s1_deg"]) in CSD_SENS_LS_S1_DEG)


@cached
def csd_observer_sensitivity(damping: str = "none") -> pd.DataFrame:
    """The measured information of :func:`csd_results` over the filter's process noise.

    For every intensity of :data:`CSD_ACCEL_NOISES` (the white acceleration noise the
    Kalman filter of :func:`mmlib.observers.kalman_observer` allows for, not given by the
    thesis: :data:`mmlib.observers.ACCEL_NOISE`), inertial damping and Sharf's method on
    the estimated state, designed as the measured rows of :func:`csd_results` (the ideal
    design's feedback before its scaling, read from that study, scaled by one factor to IM's
    total peak joint torque over the same release and samples), on the configurations of
    :data:`CSD_SENS_OLS_STEP_DEG`, :data:`CSD_SENS_LS_LAURA2_DEG` and
    :data:`CSD_SENS_LS_S1_DEG`.  At the default intensity the rows are those of
    :func:`csd_results`.

    Returns
    -------
    DataFrame
        ``system, laura2_deg, theta_s1_deg, theta_s2_deg, method, accel_noise`` (the
        intensity on every coordinate, SI: m^2/s^3 on translations, rad^2/s^3 on rotations),
        ``kappa_per_s`` (NaN where the design missed its budget or lost stability),
        ``scale, matched, stable``, and ``kappa_ideal_per_s``, the κ of the same method with
        the exact state
        (:func:`csd_results`, NaN where it has no result).
    """
    from .. import observers
    # csd_results() for "none": the call, and the cache entry, of the table
    ideal = csd_results() if damping == "none" else csd_results(damping)
    ideal = ideal[ideal.information == "ideal"]
    ideal = {(r["system"], float(r["laura2_deg"]) if r["system"] != "OLS" else None,
              float(r["theta_s1_deg"]), float(r["theta_s2_deg"]), r["method"]): r
             for r in ideal.to_dict("records")}
    rows = []
    for system, cfg, im, base, q0 in _csd_cases(damping):
        if not _in_observer_sensitivity(system, cfg):
            continue
        m, x0, _, t_end, budget = _csd_release(im, base, q0)
        j = im.joints
        key = (system, float(cfg["laura2_deg"]) if system != "OLS" else None,
               float(cfg["theta_s1_deg"]), float(cfg["theta_s2_deg"]))
        ref = {meth: ideal[key + (meth,)] for meth in ("inertial", "sharf")}
        feedback = {"inertial": methods.inertial_damping_feedback(m, j, ref["inertial"]["gain"]),
                    "sharf": methods.sharf_feedback(m, j, base, ref["sharf"]["gain"])}
        for noise in CSD_ACCEL_NOISES:
            obs = observers.kalman_observer(m, j, accel_noise=noise)
            for meth, G in feedback.items():
                d = methods.match_total_torque(m, j, G, x0, budget, t_end=t_end,
                                               samples=CSD_SAMPLES, observer=obs)
                rows.append(dict(system=system, laura2_deg=cfg.get("laura2_deg", np.nan),
                                 theta_s1_deg=cfg["theta_s1_deg"],
                                 theta_s2_deg=cfg["theta_s2_deg"], method=meth,
                                 accel_noise=float(noise),
                                 kappa_per_s=d.kappa if d.matched and d.stable else np.nan,
                                 scale=d.gain, matched=d.matched, stable=d.stable,
                                 kappa_ideal_per_s=float(ref[meth]["kappa_per_s"])))
    return pd.DataFrame(rows)


def csd_observer_summary(sv: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per system, method and process noise: the mean κ of :func:`csd_observer_sensitivity`.

    Means over one set per system and method, the configurations with a measured result at
    every noise intensity and an ideal one (so the rows of different intensities compare the
    same configurations).

    Parameters
    ----------
    sv : DataFrame, optional
        Default :func:`csd_observer_sensitivity`.

    Returns
    -------
    DataFrame
        ``system, method, accel_noise, configurations`` (of the subset), ``with_result``
        (measured designs with a result at that intensity), ``median_scale`` (their
        :func:`mmlib.methods.match_total_torque` factor), ``compared`` (the set of the
        means), ``mean_kappa_per_s, mean_kappa_ideal_per_s, ratio`` (measured / ideal).
    """
    sv = csd_observer_sensitivity() if sv is None else sv
    cfg = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    out = []
    for (system, meth), g in sv.groupby(["system", "method"], sort=False):
        full = g.groupby(cfg, dropna=False).kappa_per_s.transform(lambda k: k.notna().all())
        c = g[full & g.kappa_ideal_per_s.notna()]
        n_c = len(c.drop_duplicates(cfg))
        for noise, gn in g.groupby("accel_noise"):
            cn = c[c.accel_noise == noise]
            mk, mi = float(cn.kappa_per_s.mean()), float(cn.kappa_ideal_per_s.mean())
            ok = gn.kappa_per_s.notna()
            out.append(dict(system=system, method=meth, accel_noise=float(noise),
                            configurations=len(gn), with_result=int(ok.sum()),
                            median_scale=float(gn.scale[ok].median()) if ok.any() else np.nan,
                            compared=n_c, mean_kappa_per_s=mk, mean_kappa_ideal_per_s=mi,
                            ratio=mk / mi if n_c else np.nan))
    return pd.DataFrame(out)


@cached
def csd_r2_results(damping: str = "none") -> pd.DataFrame:
    """r² of CM, ADM and MIM against IM, inertial damping and Sharf's method, per information.

    The ideal rows first (``information`` ``"ideal"``), then the measured ones.  ``damping``:
    as :func:`csd_results` (LAURA-SARA alone when not ``"none"``).
    """
    damped = _check_damping(damping)
    dd = csd_results(damping) if damped else csd_results()
    keys = ["theta_s1_deg", "theta_s2_deg"]
    g = _grid(CSD_LS_STEP_DEG)
    ls_maps = {}
    for L2 in LS_LAURA2_DEG:
        mp = recipes.laura_sara_grid(L2, g, g, progress=False)
        tidy = mp.melt(id_vars=keys, value_vars=["cm_norm", "adm_norm", "mim_norm"],
                       var_name="map")
        tidy["map"] = tidy["map"].str.replace("_norm", "", regex=False)
        ls_maps[L2] = tidy
    go = _grid(CSD_OLS_STEP_DEG)
    ols_maps = pf.ols_maps(go, go)
    out = []
    for info in ("ideal", "measured"):
        d = dd[dd.information == info]
        if not damped:
            o = pf.correlations(d[d.system == "OLS"], ols_maps, keys)
            o.insert(0, "system", "OLS")
            o["information"] = info
            out.append(o)
        for L2 in LS_LAURA2_DEG:
            sub = d[(d.system == "LAURA-SARA") & (d.laura2_deg == L2)]
            r = pf.correlations(sub, ls_maps[L2], keys)
            r.insert(0, "laura2_deg", L2)
            r.insert(0, "system", "LAURA-SARA")
            r["information"] = info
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
