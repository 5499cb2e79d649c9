"""Derived tables for Chapter 4: prediction maps, kappa checks, dominant-mode change.

Registered here (import from :mod:`mmlib.tabledefs` to populate the registry):

``kappa_checks``
    kappa from synthetic ground truth, from the closed-loop poles and from the
    strain-energy fit, side by side (§4.4).
``prediction_maps``
    CM, ADM, MIM of LAURA-SARA over a 30 deg (theta_S1, theta_S2) grid at
    theta_L2 = -15 deg (Figures 6.7-6.9).
``dominant_mode_change``
    Change of the dominant frequency and mode shape when SARA gets its
    diagonal IM gains instead of being locked (Figure 6.6) on a 45 deg grid.

:func:`maps_claims` returns scorecard rows (the thesis's numbers of Chapter 4-6
that these tables reproduce).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd

from . import examples, gains, kappa, maps, simulate
from .modal import modes
from .models import SARA_JOINTS, laura_sara
from .tables import register

#: Seeds and noise levels of the synthetic kappa checks (noise: standard
#: deviation of additive Gaussian noise as a fraction of V_max).
KAPPA_SEEDS = (0, 1, 2, 3, 4, 5)
KAPPA_NOISE = (0.0, 0.01, 0.05)
#: Grids (deg).
MAP_GRID_DEG = np.arange(-180.0, 180.0 + 1e-9, 30.0)
EXPERIMENT_GRID_DEG = np.arange(-180.0, 180.0 + 1e-9, 45.0)
#: IM set-up of §3.4.2 / §6.2.2: model frequencies reduced by 7 %, zeta = 0.5.
IM_FREQ_FACTOR = 0.93
IM_ZETA = 0.5


def synthetic_decay(seed: int, *, kappa_true: float = 0.5, f_hz: float = 0.45,
                    noise: float = 0.0, T: float = 20.0, dt: float = 0.01):
    """``V = exp(-kappa t) sin^2(2 pi f t + phi) + noise`` (eq. 4.18), phase from ``seed``."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, T, dt)
    phi = rng.uniform(0, np.pi)
    V = np.exp(-kappa_true * t) * np.sin(2 * np.pi * f_hz * t + phi) ** 2
    return t, V + noise * rng.standard_normal(t.size)


def im_diagonal_gains(theta_L2, s1, s2, *, factor=IM_FREQ_FACTOR, zeta=IM_ZETA):
    """Diagonal IM gains for SARA1-2 at a configuration (§3.4.2, §6.2.2).

    :func:`mmlib.gains.laura_sara_gains` with the 7 % reduction; returns the
    model with the wrist locked (dropped) and the gain matrices.
    """
    g = gains.laura_sara_gains("im", theta_L2, s1, s2, 0.0, diagonal=True, zeta=zeta,
                               reduction=1.0 - factor)
    return laura_sara(theta_L2, s1, s2, 0.0).drop(g.locked), g.P, g.D


def _row(case, **kw):
    base = dict(case=case, seed=np.nan, noise=np.nan, t_start=0.0, kappa_true=np.nan,
                kappa_eig=np.nan, kappa_fit=np.nan, kappa_stderr=np.nan, fit_r2=np.nan)
    base.update(kw)
    return base


@lru_cache(maxsize=None)
def _kappa_checks() -> pd.DataFrame:
    rows = []
    for noise in KAPPA_NOISE:
        for seed in KAPPA_SEEDS:
            t, V = synthetic_decay(seed, noise=noise)
            r = kappa.fit_decay(t, V)
            rows.append(_row("synthetic eq. 4.18", seed=seed, noise=noise, kappa_true=0.5,
                             kappa_fit=r.kappa, kappa_stderr=r.stderr, fit_r2=r.r2))
    m_, k_ = 1.5, 600.0
    for zeta in (0.02, 0.1, 0.3):
        c = 2 * zeta * np.sqrt(k_ * m_)
        A = np.array([[0.0, 1.0], [-k_ / m_, -c / m_]])
        t = np.linspace(0.0, 6.0 / (zeta * np.sqrt(k_ / m_)), 3000)
        V = simulate.strain_energy(simulate.free_response(A, [0.01, 0.0], t)[:, :1],
                                   np.array([[k_]]))
        r = kappa.fit_decay(t, V)
        pk = kappa.kappa_from_poles(A, np.array([[m_]]), np.array([[k_]]))
        rows.append(_row(f"1-DOF zeta={zeta:g}", kappa_true=2 * zeta * np.sqrt(k_ / m_),
                         kappa_eig=pk.kappa, kappa_fit=r.kappa, kappa_stderr=r.stderr,
                         fit_r2=r.r2))
    for L_r in (0.2, 1.0):
        m = examples.single_link(30.0, L_r=L_r)
        p = maps.split(m, ["theta_r"])
        w, _ = maps.dominant_mode(p.M_ee, p.K_ee)
        P, D = gains.im_gains_full(p.M_rr, w, IM_ZETA)
        t = np.arange(0.0, 6.0, 0.002)
        res = simulate.simulate_release(m, ["theta_r"], P, D, t, base=["y_b", "theta_b"],
                                        q_b0=[0.01, 0.0])
        pk = kappa.kappa_from_poles(res.A, m.M, m.K)
        for ts in (0.5, 1.0, 2.0):
            r = kappa.fit_decay(t, res.V, t_start=ts)
            rows.append(_row(f"single link L_r={L_r:g} m, IM", t_start=ts, kappa_eig=pk.kappa,
                             kappa_fit=r.kappa, kappa_stderr=r.stderr, fit_r2=r.r2))
    df = pd.DataFrame(rows)
    ref = df.kappa_true.where(df.kappa_true.notna(), df.kappa_eig)
    df["rel_fit"] = df.kappa_fit / ref - 1.0
    df["rel_eig_vs_true"] = df.kappa_eig / df.kappa_true - 1.0
    return df


@register("kappa_checks", description="kappa (§4.4): synthetic truth vs strain-energy fit vs "
          "closed-loop poles")
def kappa_checks() -> pd.DataFrame:
    """Columns ``case, seed, noise, t_start, kappa_true, kappa_eig, kappa_fit, kappa_stderr,
    fit_r2, rel_fit`` (fit against the truth where known, else against the first-mode pole),
    ``rel_eig_vs_true``.  Kappa in 1/s."""
    return _kappa_checks().copy()


@lru_cache(maxsize=None)
def _prediction_maps() -> pd.DataFrame:
    return maps.laura_sara_grid(-15.0, MAP_GRID_DEG, MAP_GRID_DEG, progress=False)


@register("prediction_maps", description="CM, ADM, MIM of LAURA-SARA, theta_L2 = -15 deg, "
          "30 deg grid (Figures 6.7-6.9)")
def prediction_maps() -> pd.DataFrame:
    """Columns ``laura2_deg, theta_s1_deg, theta_s2_deg, cm, adm, mim`` and the normalised
    ``*_norm`` (maximum one).  MIM with unit-norm mode shape at the SARA base; SARA3
    locked."""
    return _prediction_maps().copy()


@lru_cache(maxsize=None)
def _dominant_mode_change() -> pd.DataFrame:
    rows = []
    for tL2 in (-15.0, 60.0):
        for s1 in EXPERIMENT_GRID_DEG:
            for s2 in EXPERIMENT_GRID_DEG:
                try:
                    m, P, D = im_diagonal_gains(tL2, s1, s2)
                except ValueError:
                    rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2))
                    continue
                ch = maps.dominant_mode_change(m, SARA_JOINTS[:2], P)
                cl = gains.closed_loop(m.M, m.K, P, D, m.index(SARA_JOINTS[:2]))
                pk = kappa.kappa_from_poles(cl, m.M, m.K)
                rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                                 omega_locked=ch.omega_locked, omega_gains=ch.omega_gains,
                                 frac_change=ch.frac_change, shape_error=ch.shape_error,
                                 frac_change_pd=abs(pk.pole) / ch.omega_locked - 1.0,
                                 kappa_eig=pk.kappa))
    return pd.DataFrame(rows)


@register("dominant_mode_change", description="Figure 6.6: dominant frequency and mode-shape "
          "change with diagonal IM gains vs SARA locked (45 deg grid)")
def dominant_mode_change() -> pd.DataFrame:
    """Columns ``laura2_deg, theta_s1_deg, theta_s2_deg, omega_locked, omega_gains`` (rad/s),
    ``frac_change`` (P as joint springs), ``frac_change_pd`` (|s| of the first-mode closed-loop
    pole with P and D), ``shape_error`` (sine of the angle, all elastic coordinates),
    ``kappa_eig`` (1/s).  NaN where eq. 3.37 has no real solution."""
    return _dominant_mode_change().copy()


def maps_claims() -> list[dict]:
    """Scorecard rows: thesis numbers these tables address.

    * Figure 6.6 / §6.2.2: "the change in omega_e for the LAURA-SARA manipulator is less
      than 5 %" -- compared as the largest |frac_change| over the 45 deg grid.
    """
    d = _dominant_mode_change()
    out = []
    for tL2 in (-15.0, 60.0):
        for col, how in (("frac_change", "P as joint springs"),
                         ("frac_change_pd", "|s| of the closed-loop first-mode pole, P and D")):
            v = float(100 * d.loc[d.laura2_deg == tL2, col].abs().max())
            out.append(dict(claim=f"max |change of dominant frequency| with IM gains, "
                            f"theta_L2 = {tL2:g} deg ({col})", source="§6.2.2, Figure 6.6",
                            unit="%", thesis=5.0, reproduced=v, rel_diff=(v - 5.0) / 5.0,
                            verdict="reproduced" if v < 5.0 else "differs",
                            note=f"thesis: 'less than 5%' (a bound); {how}; 45 deg grid"))
    return out
