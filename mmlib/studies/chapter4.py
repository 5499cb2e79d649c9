"""Chapter 4 studies: κ checked against synthetic truth and the closed-loop poles, and the maps.

Read by :mod:`mmlib.results.ch4`.

References
----------
Van Vliet (1997), §4.1-4.4 (eq. 4.17-4.18).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import examples, gains, grids, kappa, modal, recipes, simulate
from ..cache import cached

__all__ = ["KAPPA_SEEDS", "KAPPA_NOISE", "MAP_GRID_DEG", "synthetic_decay", "kappa_checks",
           "prediction_maps"]


#: Seeds and noise levels of the synthetic kappa checks (noise: standard
#: deviation of additive Gaussian noise as a fraction of V_max).
KAPPA_SEEDS = (0, 1, 2, 3, 4, 5)


KAPPA_NOISE = (0.0, 0.01, 0.05)


#: 30 deg grid of the LAURA-SARA prediction maps (deg).
MAP_GRID_DEG = grids.CH4_MAP_DEG


def synthetic_decay(seed: int, *, kappa_true: float = 0.5, f_hz: float = 0.45,
                    noise: float = 0.0, T: float = 20.0, dt: float = 0.01):
    """``V = exp(-kappa t) sin^2(2 pi f t + phi) + noise`` (eq. 4.18), phase from ``seed``."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, T, dt)
    phi = rng.uniform(0, np.pi)
    V = np.exp(-kappa_true * t) * np.sin(2 * np.pi * f_hz * t + phi) ** 2
    return t, V + noise * rng.standard_normal(t.size)


def _row(case, **kw):
    base = dict(case=case, seed=np.nan, noise=np.nan, t_start=0.0, kappa_true=np.nan,
                kappa_eig=np.nan, kappa_fit=np.nan, kappa_stderr=np.nan, fit_r2=np.nan)
    base.update(kw)
    return base


@cached
def kappa_checks() -> pd.DataFrame:
    """κ of synthetic eq. 4.18 decays, 1-DOF oscillators and a single link under IM: the truth,
    the strain-energy fit and the first-mode pole (see :func:`mmlib.results.ch4.kappa_checks`)."""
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
        p = modal.split(m, ["theta_r"])
        w, _ = modal.dominant_mode(p.M_ee, p.K_ee)
        P, D = gains.im_gains_full(p.M_rr, w, recipes.IM_ZETA)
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


@cached
def prediction_maps() -> pd.DataFrame:
    """CM, ADM, MIM of LAURA-SARA at theta_L2 = -15 deg on :data:`MAP_GRID_DEG`."""
    return recipes.laura_sara_grid(-15.0, MAP_GRID_DEG, MAP_GRID_DEG, progress=False)
