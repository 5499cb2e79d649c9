"""Appendix C tables: Guyan reduction of LAURA-SARA onto the SARA base.

Registered tables
-----------------
``appendix_c``
    Figures C.1-C.4: exact against Guyan-reduced first two frequencies over the
    15 deg SARA grid at theta_L2 = 0 and 45 deg.
``appendix_c_sweep``
    Figure C.5: the same for the second mode over a theta_L2 sweep.

Scorecard group ``appc`` (§C.2.1-C.2.2).

References
----------
Van Vliet (1997), Appendix C (eq. C.4-C.10, Figures C.1-C.5).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import grids, thesis
from ..modal import guyan_model, modes
from ..models import SARA_BASE, laura_sara
from ..cache import cached
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["APPENDIX_C_GRID_DEG", "APPENDIX_C_LAURA2_DEG", "APPENDIX_C_SWEEP_DEG", "appendix_c",
           "appendix_c_sweep"]

#: Grid of Appendix C (Figures C.1-C.4): SARA shoulder and elbow angles (deg).
APPENDIX_C_GRID_DEG = grids.APPENDIX_C_DEG
#: LAURA elbow angles of Figures C.1-C.4 (deg).
APPENDIX_C_LAURA2_DEG = (0.0, 45.0)
#: theta_L2 sweep of Figure C.5 (deg).
APPENDIX_C_SWEEP_DEG = grids.APPENDIX_C_SWEEP_DEG


def _guyan_pair(tL2, s1=0.0, s2=0.0):
    m = laura_sara(tL2, s1, s2, sara="locked")
    return modes(m).freq_hz[:2], modes(guyan_model(m, SARA_BASE)).freq_hz[:2]


@cached
def _appendix_c() -> pd.DataFrame:
    rows = []
    for tL2 in APPENDIX_C_LAURA2_DEG:
        for s1 in APPENDIX_C_GRID_DEG:
            for s2 in APPENDIX_C_GRID_DEG:
                e, r = _guyan_pair(tL2, s1, s2)
                for k in (0, 1):
                    rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                                     mode=k + 1, exact_hz=e[k], reduced_hz=r[k],
                                     rel_error=r[k] / e[k] - 1.0))
    return pd.DataFrame(rows)


@register("appendix_c", description="Appendix C, Figures C.1-C.4: exact vs Guyan-reduced "
          "frequencies over the 15 deg SARA grid, theta_L2 = 0 and 45 deg")
def appendix_c() -> pd.DataFrame:
    """Exact vs reduced (onto the SARA base) first two frequencies, SARA locked.

    ``rel_error`` is ``reduced / exact - 1`` (a fraction).  The grid runs
    -180..180 deg inclusive, so the +-180 deg rows repeat one configuration
    (kept for closed surface plots like the thesis's).
    """
    return _appendix_c().copy()


@register("appendix_c_sweep", description="Appendix C, Figure C.5: exact vs reduced second "
          "frequency over theta_L2, SARA locked straight")
def appendix_c_sweep() -> pd.DataFrame:
    """Figure C.5: second frequency over a ``theta_L2`` sweep, SARA straight."""
    rows = []
    for tL2 in APPENDIX_C_SWEEP_DEG:
        e, r = _guyan_pair(tL2)
        rows.append(dict(laura2_deg=tL2, mode=2, exact_hz=e[1], reduced_hz=r[1],
                         rel_error=r[1] / e[1] - 1.0))
    return pd.DataFrame(rows)


@claims_group("appc")
def appendix_c_claims() -> list[dict]:
    """Scorecard rows of §C.2.1-C.2.2 (errors of the reduced frequencies)."""
    out = []
    ac = _appendix_c()
    for tL2, ref in thesis.APPENDIX_C["mode1_max_err_pct"].items():
        sel = ac[(ac.laura2_deg == tL2) & (ac["mode"] == 1)]
        out.append(claim(f"App. C max mode-1 error, theta_L2 = {tL2:g} deg", "§C.2.1", "%",
                         ref, 100 * float(sel.rel_error.abs().max()), quantity="error_points",
                         note="'tiny' over-estimate"))
    for tL2, ref in thesis.APPENDIX_C["mode2_max_err_pct"].items():
        sel = ac[(ac.laura2_deg == tL2) & (ac["mode"] == 2)]
        out.append(claim(f"App. C max mode-2 error, theta_L2 = {tL2:g} deg", "§C.2.2", "%",
                         ref, 100 * float(sel.rel_error.abs().max()), quantity="error_points",
                         note="'only 0.16%'"))
    sel = ac[(ac.laura2_deg == 0) & (ac["mode"] == 2)]
    lo, hi = thesis.APPENDIX_C["mode2_err_range_pct_at_0"]
    for lab, ref, val in (("min", lo, 100 * sel.rel_error.min()),
                          ("max", hi, 100 * sel.rel_error.max())):
        out.append(claim(f"App. C {lab} mode-2 error, theta_L2 = 0 deg", "§C.2.2", "%", ref,
                         float(val), quantity="error_points",
                         note="thesis: 'between 14% and 23%' (whole percent)"))
    return out
