"""Chapter 4 tables: the damping measure κ and the prediction maps.

Registered tables
-----------------
``kappa_checks``
    κ from synthetic ground truth, from the closed-loop poles and from the
    strain-energy fit, side by side (§4.4).
``prediction_maps``
    CM, ADM, MIM of LAURA-SARA over a 30 deg (theta_S1, theta_S2) grid at
    theta_L2 = -15 deg (the maps of §4.2-4.3 drawn for the experiments'
    manipulator).

References
----------
Van Vliet (1997), Chapter 4 (eq. 4.3-4.18).
"""

from __future__ import annotations

import pandas as pd

from ..studies import chapter4 as st
from ..studies.chapter4 import KAPPA_NOISE, KAPPA_SEEDS, MAP_GRID_DEG, synthetic_decay
from .registry import register

__all__ = ["KAPPA_SEEDS", "KAPPA_NOISE", "MAP_GRID_DEG", "synthetic_decay", "kappa_checks",
           "prediction_maps"]


@register("kappa_checks", description="kappa (§4.4): synthetic truth vs strain-energy fit vs "
          "closed-loop poles")
def kappa_checks() -> pd.DataFrame:
    """Columns ``case, seed, noise, t_start, kappa_true, kappa_eig, kappa_fit, kappa_stderr,
    fit_r2, rel_fit`` (fit against the truth where known, else against the first-mode pole),
    ``rel_eig_vs_true``.  Kappa in 1/s."""
    return st.kappa_checks().copy()


@register("prediction_maps", description="CM, ADM, MIM of LAURA-SARA, theta_L2 = -15 deg, "
          "30 deg grid (Figures 6.7-6.9)")
def prediction_maps() -> pd.DataFrame:
    """Columns ``laura2_deg, theta_s1_deg, theta_s2_deg, cm, adm, mim`` and the normalised
    ``*_norm`` (maximum one).  MIM with unit-norm mode shape at the SARA base; SARA3
    locked."""
    return st.prediction_maps().copy()
