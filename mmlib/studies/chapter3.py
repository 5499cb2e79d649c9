"""Chapter 3 studies: Table 3.1, eq. 3.25, the Appendix B optimum and the example gains.

Read by :mod:`mmlib.results.ch3`.

References
----------
Van Vliet (1997), §3.3 (Table 3.1, eq. 3.25), §3.3.4, §3.4, Appendix B, eq. 5.2.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd

from .. import msd, recipes
from ..modal import guyan_model, modes
from ..models import SARA_BASE, VS_SYSTEMS, FlexibleLink, laura_sara, vs_manipulator
from ..structures import cantilever_tip_stiffness

__all__ = ["base_modes", "link_tip_stiffness", "APPENDIX_B_RATIOS", "appendix_b_optimum",
           "appendix_b_checks", "GAIN_EXAMPLE_CONFIGS", "gain_example_sets"]


@lru_cache(maxsize=None)
def base_modes() -> pd.DataFrame:
    """Table 3.1: modes of LAURA + SARA base, complete and Guyan-reduced onto the SARA base."""
    rows = []
    for a in (-15, 60):
        m = laura_sara(a, sara="base")
        res = {"complete": modes(m), "reduced": modes(guyan_model(m, SARA_BASE))}
        for k in (0, 1):
            for name, r in res.items():
                v = r.shape(k, SARA_BASE, sign="y_S0")
                rows.append(dict(laura2_deg=a, mode=k + 1, model=name, freq_hz=r.freq_hz[k],
                                 x_S0=v[0], y_S0=v[1], theta_S0=v[2]))
    return pd.DataFrame(rows)


#: Mass ratios m_r / m_b of the Appendix B table, both sides of m_r = 4 m_b.
APPENDIX_B_RATIOS = (0.1, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 8.0, 20.0)


@lru_cache(maxsize=None)
def appendix_b_optimum() -> pd.DataFrame:
    """Appendix B's analytic (eq. B.5-B.8) and numerical optimum over :data:`APPENDIX_B_RATIOS`."""
    rows = []
    m_b, k_b = 1.0, 1.0
    for ratio in APPENDIX_B_RATIOS:
        m_r = ratio * m_b
        a = msd.optimal_gains_analytic(m_b, m_r, k_b)
        n = msd.optimal_gains_numeric(m_b, m_r, k_b)
        rows.append(dict(m_b=m_b, m_r=m_r, k_b=k_b, regime=a.regime, k_r_analytic=a.k_r,
                         c_r_analytic=a.c_r, k_r_numeric=n.k_r, c_r_numeric=n.c_r,
                         min_damping_ratio=a.min_damping_ratio,
                         slowest_decay_analytic_per_s=a.slowest_decay_rate,
                         slowest_decay_numeric_per_s=n.slowest_decay_rate))
    return pd.DataFrame(rows)


#: Configurations of the gain examples: (theta_S1, theta_S2) in degrees.
GAIN_EXAMPLE_CONFIGS = {"laura_sara": [(-15.0, 45.0, -90.0), (60.0, -45.0, -90.0)],
                        "ols": [(45.0, -90.0), (0.0, 90.0)]}


def gain_example_sets() -> list[dict]:
    """The gain sets behind ``gains_examples``, with their models.

    Returns
    -------
    list of dict
        Keys ``manipulator``, ``config`` (label), ``diagonal``, ``gains``
        (:class:`mmlib.gains.GainSet`) and ``model`` (the full linear model
        of that configuration, for closed loops).
    """
    out = []
    for cfg in GAIN_EXAMPLE_CONFIGS["laura_sara"]:
        label = f"theta_L2={cfg[0]:g} theta_S1={cfg[1]:g} theta_S2={cfg[2]:g}"
        for meth in ("pped", "im"):
            for diagonal in (True, False):
                g = recipes.laura_sara_gains(meth, *cfg, diagonal=diagonal)
                out.append(dict(manipulator="laura_sara", config=label, diagonal=diagonal,
                                gains=g, model=g.model))
    for cfg in GAIN_EXAMPLE_CONFIGS["ols"]:
        label = f"theta_S1={cfg[0]:g} theta_S2={cfg[1]:g}"
        for meth in ("pped_a", "pped_b", "im"):
            for diagonal in (True, False):
                g = recipes.ols_gains(meth, *cfg, diagonal=diagonal)
                out.append(dict(manipulator="ols", config=label, diagonal=diagonal,
                                gains=g, model=g.model))
    return out


def link_tip_stiffness() -> pd.DataFrame:
    """eq. 3.25 from the beam element with the default link section and E."""
    fl = FlexibleLink("link", 0.0, 0.0)
    K = cantilever_tip_stiffness(fl.E, fl.A, fl.I, fl.length)
    return pd.DataFrame([dict(k_xx=K[0, 0], k_yy=K[1, 1], k_ytheta=K[1, 2],
                              k_thetatheta=K[2, 2], E_pa=fl.E, length_m=fl.length)])


def appendix_b_checks(theta_r_deg: float = 30.0) -> dict:
    """The Appendix B numbers the scorecard checks beside the optimum table.

    Returns
    -------
    dict
        ``critical_min_damping_ratio`` (the analytic design at ``m_r = 4 m_b``),
        ``b2_entries_differing`` (entries of the printed eq. B.2 that differ from the derived
        eq. B.3 matrix, :func:`mmlib.msd.printed_system_matrix_B2`), and ``eq_5_2``: per VS
        system and P-PED variant at ``theta_r_deg`` the eq. 5.2 gain from the App. B ``k_ry``
        (``expected``) and the gain the recipe builds (``built``), Nm/rad.
    """
    crit = msd.optimal_gains_analytic(1.0, 4.0, 1.0)
    A = msd.system_matrix(1.0, 2.0, 3.0, 0.7, 0.4)
    B = msd.printed_system_matrix_B2(1.0, 2.0, 3.0, 0.7, 0.4)
    eq52 = {}
    for name, p in VS_SYSTEMS.items():
        k_b = vs_manipulator(name, base_only=True).K[0, 0]
        opt = msd.optimal_gains_analytic(p.m_b, p.m_r, k_b)
        for var, factor in (("pped_a", np.cos(np.radians(theta_r_deg)) ** 2), ("pped_b", 1.0)):
            g = recipes.vs_gains(var, name, theta_r_deg)
            eq52[(name, var)] = dict(expected=0.25 * opt.k_r * p.L_r**2 * factor,
                                     built=float(g.P[0, 0]))
    return dict(critical_min_damping_ratio=crit.min_damping_ratio,
                b2_entries_differing=int(np.sum(~np.isclose(A, B))), eq_5_2=eq52)
