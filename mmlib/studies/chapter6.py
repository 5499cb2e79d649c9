"""Chapter 6 studies: SARA's base stiffness, the IM frequency change, the records' κ, the prediction.

Each study is computed once (:func:`mmlib.cache.cached` or :func:`functools.lru_cache`)
and read by :mod:`mmlib.results.ch6`; the test bed's own studies of the same chapter
(:mod:`mmlib.testbed.budget`) build on :func:`map_grid`, :func:`measured_kappa` and
:func:`surface_claims`.

κ is measured on the deployment records in ``data/raw/deployment`` (read through
:mod:`mmlib.data`; these records come from the virtual test bed, see their sidecars)
with :func:`mmlib.experiment.kappa_table`; the prediction maps come from the design
model (:func:`mmlib.recipes.laura_sara_grid`).

References
----------
Van Vliet (1997), Chapter 6 (§6.2.1-6.3.2, eq. 6.1-6.4, Table 6.2, Figures 6.4-6.10).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd

from .. import experiment, freqchange, gains, grids, kappa, maps, performance, recipes
from ..cache import cached
from ..closedloop import VERDICTS, discrete_verdict
from ..modal import absorber_mass_fraction, decouple_translations, guyan_model, modes
from ..models import SARA_BASE, SARA_JOINTS, laura_sara, ols
from ..stats import r2

__all__ = ["LAURA2_DEG", "EXPERIMENT_GRID_DEG", "MAP_GRID_DEG", "first_mode_at_sara_base",
           "base_stiffness", "im_mode_change", "all_measured_kappa", "measured_kappa",
           "map_grid", "design_pped_kappa", "STIFF_REFERENCE", "ROOTS", "READING_GRIDS",
           "reading_cases", "PREDICTED_RELEASE", "predicted", "surface_claims", "TRUNCATION",
           "TRUNCATION_SENSITIVITY", "truncation_column", "STABILITY_READINGS",
           "STABILITY_READING", "thesis_stable", "discrete_verdicts", "stability_words",
           "verdict_counts", "judged", "per_angle", "angles_text", "IM_REDUCTION",
           "SATURATED_SHARE", "REFERENCES", "FREQUENCIES", "TRACKING"]

#: The constants the Chapter 6 tables and claims state, as the studies use them: the 7 % IM
#: reduction of the experiments (§3.4.2), the share of samples at a torque limit above which
#: a record is saturated, and the axes of the Figure 6.6 readings.
IM_REDUCTION = recipes.IM_REDUCTION
SATURATED_SHARE = experiment.SATURATED_SHARE
REFERENCES, FREQUENCIES, TRACKING = freqchange.REFERENCES, freqchange.FREQUENCIES, freqchange.TRACKING


#: LAURA elbow angles of the experiments (§6.1).
LAURA2_DEG = (-15.0, 60.0)
#: 45 deg grid of the experiments (Figures 6.4-6.6), -180..180 deg inclusive.
EXPERIMENT_GRID_DEG = grids.EXPERIMENT_PLOT_DEG
#: 15 deg grid of Figures 6.7-6.9 (-180..165 deg; plots close it at +180).
MAP_GRID_DEG = grids.CH6_MAP_DEG


def first_mode_at_sara_base() -> pd.DataFrame:
    """Table 6.2: the first mode at the SARA base, full manipulator with SARA locked at zero.

    ``laura2_deg, x_S0, y_S0, theta_S0`` (the shape at the base, sign of ``y_S0``).
    """
    rows = []
    for a in (-15, 60):
        v = modes(laura_sara(a, sara="locked")).shape(0, SARA_BASE, sign="y_S0")
        rows.append(dict(laura2_deg=a, x_S0=v[0], y_S0=v[1], theta_S0=v[2]))
    return pd.DataFrame(rows)


@lru_cache(maxsize=None)
def base_stiffness() -> pd.DataFrame:
    """eq. 6.1-6.4: Guyan-reduced LAURA stiffness at the SARA base (compliant joints, LAURA +
    SARA base), the decoupled translational stiffnesses and the condition number of §6.2.1."""
    rows = []
    for a in (-15, 0, 60):
        g = guyan_model(laura_sara(a, sara="base"), SARA_BASE)
        K = g.K
        d = decouple_translations(g.M, g.K)
        rows.append(dict(laura2_deg=a, k_xx=K[0, 0], k_xy=K[0, 1], k_xtheta=K[0, 2],
                         k_yy=K[1, 1], k_ytheta=K[1, 2], k_thetatheta=K[2, 2],
                         khat_1=d.k_hat[0], khat_2=d.k_hat[1],
                         condition_number=d.condition_number))
    return pd.DataFrame(rows)


@cached
def im_mode_change() -> pd.DataFrame:
    """Figure 6.6 on the 45 deg grid: dominant frequency and mode shape under diagonal IM gains
    against SARA locked, and the eigenvalue κ (``dominant_mode_change`` table)."""
    rows = []
    for tL2 in LAURA2_DEG:
        for s1 in EXPERIMENT_GRID_DEG:
            for s2 in EXPERIMENT_GRID_DEG:
                try:
                    m, P, D = recipes.im_diagonal_gains(tL2, s1, s2)
                except ValueError:
                    rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2))
                    continue
                ch = maps.dominant_mode_change(m, SARA_JOINTS[:2], P)
                cl = gains.closed_loop(m.M, m.K, P, D, m.index(SARA_JOINTS[:2]), m.C)
                pk = kappa.kappa_from_poles(cl, m.M, m.K)
                rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                                 omega_locked=ch.omega_locked, omega_gains=ch.omega_gains,
                                 frac_change=ch.frac_change, shape_error=ch.shape_error,
                                 frac_change_pd=abs(pk.pole) / ch.omega_locked - 1.0,
                                 kappa_eig=pk.kappa))
    return pd.DataFrame(rows)


@cached
def all_measured_kappa() -> pd.DataFrame:
    """κ of every deployment record (``experiment.kappa_table`` with ``KAPPA_WINDOW``),
    every series."""
    return experiment.kappa_table(window=experiment.KAPPA_WINDOW)


def measured_kappa() -> pd.DataFrame:
    """κ of the grid records (§6.1: diagonal gains on the 45 deg grid), the Figures 6.4-6.5
    experiments; the other series of §6.2.1 are in :func:`other_experiments`."""
    k = all_measured_kappa()
    return k[k.series == "grid"].reset_index(drop=True)


@cached
def map_grid() -> pd.DataFrame:
    """CM, ADM, MIM (normalised per LAURA angle) on the 15 deg grid, tidy."""
    frames = []
    for a in LAURA2_DEG:
        g = recipes.laura_sara_grid(a, MAP_GRID_DEG, MAP_GRID_DEG, progress=False)
        t = g.melt(id_vars=["laura2_deg", "theta_s1_deg", "theta_s2_deg"],
                   value_vars=["cm_norm", "adm_norm", "mim_norm"], var_name="map")
        t["map"] = t["map"].str.replace("_norm", "", regex=False)
        frames.append(t)
    return pd.concat(frames, ignore_index=True)


def design_pped_kappa(tL2: float, s1: float, s2: float) -> tuple[float, float]:
    """κ (1/s) of the design model's first-mode pole under diagonal and full P-PED."""
    out = []
    for diagonal in (True, False):
        g = recipes.laura_sara_gains("pped", tL2, s1, s2, 0.0, diagonal=diagonal)
        m = g.model
        cl = gains.closed_loop(m.M, m.K, g.P, g.D, m.index(list(SARA_JOINTS)), m.C)
        out.append(kappa.kappa_from_poles(cl, m.M, m.K).kappa)
    return out[0], out[1]


#: Stiff PD reference of the ``stiff`` reading: the deployment phase's gains of §6.1,
#: ``P_i = J_i w^2``, ``D_i = 2 zeta J_i w`` with ``J_i`` the diagonal of ``M_rr``; the
#: same numbers as :class:`mmlib.testbed.experiments.StiffPD` (5 Hz, 0.06, the hold with a
#: 6 dB gain margin in the discrete loop of test bed 1.4; a test checks).
STIFF_REFERENCE = (5.0, 0.06)


#: Roots of eq. 3.37 read (see :func:`mmlib.gains.im_gains_diagonal`).
ROOTS = ("rule_of_thumb", "printed", "other")


READING_GRIDS = {45: grids.EXPERIMENT_DEG, 15: MAP_GRID_DEG}


def _stiff_gains(M_rr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    hz, z = STIFF_REFERENCE
    w = 2 * np.pi * hz
    J = np.diag(M_rr)
    return np.diag(J * w * w), np.diag(2 * z * J * w)


def _reading_case(full, locked, joints, roots=ROOTS) -> list[dict]:
    """All readings of one configuration (model with SARA free, wrist dropped)."""
    m = full.drop(["theta_S3"])
    idx = m.index(joints)
    M_rr = m.M[np.ix_(idx, idx)]
    P0, D0 = _stiff_gains(M_rr)
    m_a = absorber_mass_fraction(m, joints)
    out = []
    for red in (recipes.IM_REDUCTION, 0.0):
        w = gains.im_tuning_frequencies(locked, 2, reduction=red)
        for root in roots:
            try:
                P, D = gains.im_gains_diagonal(M_rr, w[0], w[1], recipes.IM_ZETA, root=root)
            except ValueError:
                out.append(dict(reduction=red, root=root, m_a=m_a))
                continue
            r = freqchange.frequency_readings(m, joints, P, D, reference_P=P0, reference_D=D0)
            out.append(dict(reduction=red, root=root, m_a=m_a, **r))
    return out


@cached
def reading_cases() -> pd.DataFrame:
    """Per configuration, every frequency reading of Figure 6.6 (rad/s) and ``m_a`` (the
    share of the locked first mode's modal mass SARA carries, :func:`mmlib.modal.absorber_mass_fraction`): OLS and
    LAURA-SARA at both angles, the 45 deg grid with every root of eq. 3.37 and the 15 deg grid
    with the default root, the 7 % reduction on and off."""
    rows = []
    joints = list(SARA_JOINTS[:2])
    for grid, g in READING_GRIDS.items():
        roots = ROOTS if grid == 45 else ROOTS[:1]  # 15 deg: the default root only (cost)
        for man, tL2 in (("ols", np.nan), ("laura_sara", -15.0), ("laura_sara", 60.0)):
            for s1 in g:
                for s2 in g:
                    if man == "ols":
                        full = ols(s1, s2, 0.0)
                        locked = ols(s1, s2, 0.0, sara="locked")
                    else:
                        full = laura_sara(tL2, s1, s2, 0.0)
                        locked = laura_sara(tL2, s1, s2, 0.0, sara="locked")
                    for r in _reading_case(full, locked, joints, roots):
                        rows.append(dict(grid_deg=grid, manipulator=man, laura2_deg=tL2,
                                         theta_s1_deg=s1, theta_s2_deg=s2, **r))
    return pd.DataFrame(rows)


#: Release of the ``kappa_fit_per_s`` simulation: 1 cm of y_S0 (the Guyan shape), as
#: the OLS simulations (§5.1.2); the experiments deployed LAURA instead (§6.1).
PREDICTED_RELEASE = (("y_S0",), (0.01,))


@cached
def predicted() -> pd.DataFrame:
    """The design model's prediction of the experiments: diagonal P-PED and IM (7 %), κ of the
    first-mode pole and of a simulated release from :data:`PREDICTED_RELEASE`, 45 deg grid."""
    rows = []
    base, q0 = PREDICTED_RELEASE
    for tL2 in LAURA2_DEG:
        for s1 in grids.EXPERIMENT_DEG:
            for s2 in grids.EXPERIMENT_DEG:
                for meth in ("pped", "im"):
                    row = dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2, method=meth)
                    try:
                        gs = recipes.laura_sara_gains(
                            meth, tL2, s1, s2, 0.0, diagonal=True, zeta=recipes.IM_ZETA,
                            reduction=recipes.IM_REDUCTION if meth == "im" else 0.0)
                    except ValueError:
                        rows.append(row)
                        continue
                    r = performance.case_kappa(gs, list(base), q_b0=list(q0))
                    row.update(kappa_per_s=r["kappa_per_s"],
                               kappa_fit_per_s=r.get("kappa_fit_per_s", np.nan),
                               fit_r2=r.get("fit_r2", np.nan), stable=r["stable"])
                    rows.append(row)
    return pd.DataFrame(rows)


def surface_claims(k: pd.DataFrame, col: str = "kappa_per_s") -> dict:
    """The numbers of §6.2.2 and §6.3.2 on one κ table (records or prediction).

    Returns ``peak``/``mean`` per LAURA angle for IM and P-PED, ``same_r2`` (the two IM
    surfaces), ``r2`` (laura2, map, method) -> r2 against the 15 deg maps.
    """
    m = map_grid()
    out = dict(peak={}, mean={}, r2={})
    for a in LAURA2_DEG:
        for meth in ("pped", "im"):
            s = k[(k.laura2_deg == a) & (k.method == meth)].dropna(subset=[col])
            out["peak"][(a, meth)] = float(s[col].max())
            out["mean"][(a, meth)] = float(s[col].mean())
            for mp in ("cm", "adm", "mim"):
                j = s.merge(m[(m.laura2_deg == a) & (m["map"] == mp)],
                            on=["laura2_deg", "theta_s1_deg", "theta_s2_deg"])
                out["r2"][(a, mp, meth)] = r2(j.value, j[col])
    im = k[k.method == "im"].pivot_table(index=["theta_s1_deg", "theta_s2_deg"],
                                         columns="laura2_deg", values=col).dropna()
    out["same_r2"] = float(r2(im[-15.0], im[60.0]))
    return out


#: "Truncated" central performance (§5.2.2, §6.2.2, Chapter 7): IM κ at the straight-out
#: configuration (0, 0), where the ADM and MIM peak, below this share of the surface's
#: maximum.  The thesis prints no cut-off (it describes a "central depression" seen on the
#: surface plots, Figures 5.2 and 5.10), so the cut-off is a reading: 0.95, a dip of more
#: than 5 % of the peak.  The tables and conclusions that use it also show every cut-off of
#: :data:`TRUNCATION_SENSITIVITY` (``truncated_centre``), and a verdict that changes between
#: them is not stated as firm (:mod:`mmlib.results.ch7`).
TRUNCATION = 0.95

#: The cut-offs of the truncation's sensitivity (``truncated_centre`` columns
#: ``truncated_090``, ``truncated_095``, ``truncated_099``).
TRUNCATION_SENSITIVITY = (0.90, 0.95, 0.99)


def truncation_column(cut: float) -> str:
    """Column of ``truncated_centre`` saying whether the centre is truncated at ``cut``."""
    return f"truncated_{round(100 * cut):03d}"


#: How a loop's verdict (:func:`mmlib.closedloop.verdict`,
#: :func:`mmlib.closedloop.discrete_verdict`: ``stable``, ``marginal``, ``unstable`` under the
#: one tolerance :data:`mmlib.closedloop.STABILITY_RTOL`) reads in the thesis's two words
#: "stable" and "unstable" (§6.2.1, §6.2.2, Chapter 7): the verdicts each reading counts as
#: "stable".
STABILITY_READINGS = {"not_unstable": ("stable", "marginal"), "asymptotic": ("stable",)}

#: The reading every Chapter 6 row uses.  ``"not_unstable"``: a marginal loop counts as
#: stable.  §6.2.1 calls "stable" the loops whose damping was measured ("in a few
#: configurations, SARA was stable using full gain matrices, but the damping performance ...
#: was worse"), and a marginal loop -- full P-PED's joint direction without stiffness or
#: damping (eq. 3.24, rank 2 of 3) -- runs and records a decaying strain energy; the test
#: bed records the full P-PED experiments exactly there (:mod:`mmlib.testbed.campaign`), and
#: ``stable`` flags of the compendium mean *not unstable* (:mod:`mmlib.closedloop`).
#: ``"asymptotic"`` (marginal counts as unstable) is the alternative; the rows' notes give
#: the three counts, so either reading can be read off them.
STABILITY_READING = "not_unstable"


def thesis_stable(verdicts, reading: str = STABILITY_READING) -> np.ndarray:
    """Whether each verdict counts as "stable" in the thesis's words under ``reading``.

    Parameters
    ----------
    verdicts : array_like of str
        ``"stable"``, ``"marginal"`` or ``"unstable"`` (:data:`mmlib.closedloop.VERDICTS`).
    reading : {"not_unstable", "asymptotic"}
        :data:`STABILITY_READINGS`; default :data:`STABILITY_READING`.

    Returns
    -------
    ndarray of bool

    References
    ----------
    Van Vliet (1997), §6.2.1, §6.2.2, Chapter 7.
    """
    if reading not in STABILITY_READINGS:
        raise ValueError(f"reading must be one of {sorted(STABILITY_READINGS)}, got {reading!r}")
    v = np.asarray(verdicts, dtype=object)
    bad = set(v.ravel()) - set(VERDICTS)
    if bad:
        raise ValueError(f"not a verdict of mmlib.closedloop: {sorted(map(str, bad))}")
    return np.isin(v, STABILITY_READINGS[reading])


def discrete_verdicts(spectral_radii) -> list[str]:
    """:func:`mmlib.closedloop.discrete_verdict` of each spectral radius (the one tolerance)."""
    return [discrete_verdict(float(r)) for r in np.asarray(spectral_radii, float).ravel()]


def stability_words(reading: str = STABILITY_READING) -> str:
    """How ``reading`` reads "unstable", for the rows' ``why``."""
    return {"not_unstable": "'unstable' read as a discrete-loop eigenvalue outside the unit "
            "circle (a marginal loop counts as stable: STABILITY_READING)",
            "asymptotic": "'unstable' read as not asymptotically stable (a marginal loop "
            "counts as unstable: STABILITY_READING)"}[reading]


def verdict_counts(verdicts) -> str:
    """``"a stable, b marginal, c unstable"`` of a set of verdicts (every row's note)."""
    v = np.asarray(verdicts, dtype=object)
    return ", ".join(f"{int((v == c).sum())} {c}" for c in VERDICTS)


def judged(k: pd.DataFrame) -> pd.DataFrame:
    """The records whose κ judges a claim: ``flag == "ok"`` and not ``saturated``.

    A record is saturated when a SARA torque sits at its Table 2.1 limit in more than
    :data:`SATURATED_SHARE` of the samples after the switch
    (:func:`mmlib.experiment.saturation_share`).  A saturated decay is a torque-limited limit
    cycle, not the linear κ that the maps and the gain designs predict, so it enters no mean,
    peak, range or r2 of a claim; every such row's note gives how many were left out.

    References
    ----------
    Van Vliet (1997), Table 2.1, §6.1-6.3.
    """
    return k[(k.flag == "ok") & ~k.saturated.astype(bool)]


def per_angle(values: dict, holds_if: str) -> tuple[float, bool]:
    """Judge a §6.2-6.3 statement per LAURA angle: the angle least favourable to it decides.

    The thesis ran each experiment at θ_L2 = −15° and at 60° (§6.1) and states its results
    for the experiments, so a statement holds only if it holds at both angles.

    Parameters
    ----------
    values : dict
        LAURA angle -> the measured quantity at that angle (NaN: none measured).
    holds_if : {"below", "above"}
        The statement holds where the quantity is below (above) its threshold, so the largest
        (smallest) value decides.

    Returns
    -------
    (float, bool)
        The deciding value (over the angles with a value; NaN if none has one), and whether
        every angle has a value (a statement with an angle unmeasured does not hold).
    """
    if holds_if not in ("below", "above"):
        raise ValueError(f"holds_if must be 'below' or 'above', got {holds_if!r}")
    v = np.array([float(x) for x in values.values()], dtype=float)
    fin = v[np.isfinite(v)]
    if not fin.size:
        return np.nan, False
    return float(fin.max() if holds_if == "below" else fin.min()), bool(np.isfinite(v).all())


def angles_text(values: dict, fmt: str = "{:.2f}") -> str:
    """``"-15 deg 0.13, 60 deg 0.28"`` of a per-angle dict (the notes show both angles)."""
    return ", ".join(f"{a:g} deg " + (fmt.format(v) if np.isfinite(v) else "none")
                     for a, v in values.items())
