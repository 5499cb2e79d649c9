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

import pandas as pd

from .. import thesis
from ..studies.appendix_c import (APPENDIX_C_GRID_DEG, APPENDIX_C_LAURA2_DEG, APPENDIX_C_SWEEP_DEG,
                                  guyan_grid, guyan_sweep)
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["APPENDIX_C_GRID_DEG", "APPENDIX_C_LAURA2_DEG", "APPENDIX_C_SWEEP_DEG", "appendix_c",
           "appendix_c_sweep"]


@register("appendix_c", description="Appendix C, Figures C.1-C.4: exact vs Guyan-reduced "
          "frequencies over the 15 deg SARA grid, theta_L2 = 0 and 45 deg")
def appendix_c() -> pd.DataFrame:
    """Exact vs reduced (onto the SARA base) first two frequencies, SARA locked.

    ``rel_error`` is ``reduced / exact - 1`` (a fraction).  The grid runs
    -180..180 deg inclusive, so the +-180 deg rows repeat one configuration
    (kept for closed surface plots like the thesis's).
    """
    return guyan_grid().copy()


@register("appendix_c_sweep", description="Appendix C, Figure C.5: exact vs reduced second "
          "frequency over theta_L2, SARA locked straight")
def appendix_c_sweep() -> pd.DataFrame:
    """Figure C.5: second frequency over a ``theta_L2`` sweep, SARA straight."""
    return guyan_sweep()


@claims_group("appc")
def appendix_c_claims() -> list[dict]:
    """Scorecard rows of §C.2.1-C.2.2 (errors of the reduced frequencies)."""
    out = []
    ac = guyan_grid()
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
                         note="thesis: 'between 14% and 23%' (whole percent)",
                         key="App. C mode-2 error, theta_L2 = 0 deg: 'between 14% and 23%'"))
    return out
