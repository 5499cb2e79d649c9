"""Appendix C studies: exact against Guyan-reduced frequencies of LAURA-SARA.

Read by :mod:`mmlib.results.appc`.

References
----------
Van Vliet (1997), Appendix C (eq. C.4-C.10, Figures C.1-C.5).
"""

from __future__ import annotations

import pandas as pd

from .. import grids
from ..cache import cached
from ..modal import guyan_model, modes
from ..models import SARA_BASE, laura_sara

__all__ = ["APPENDIX_C_GRID_DEG", "APPENDIX_C_LAURA2_DEG", "APPENDIX_C_SWEEP_DEG", "guyan_pair",
           "guyan_grid", "guyan_sweep"]


#: Grid of Appendix C (Figures C.1-C.4): SARA shoulder and elbow angles (deg).
APPENDIX_C_GRID_DEG = grids.APPENDIX_C_DEG


#: LAURA elbow angles of Figures C.1-C.4 (deg).
APPENDIX_C_LAURA2_DEG = (0.0, 45.0)


#: theta_L2 sweep of Figure C.5 (deg).
APPENDIX_C_SWEEP_DEG = grids.APPENDIX_C_SWEEP_DEG


def guyan_pair(tL2, s1=0.0, s2=0.0):
    """First two frequencies (Hz), SARA locked: exact and Guyan-reduced onto the SARA base."""
    m = laura_sara(tL2, s1, s2, sara="locked")
    return modes(m).freq_hz[:2], modes(guyan_model(m, SARA_BASE)).freq_hz[:2]


@cached
def guyan_grid() -> pd.DataFrame:
    """Figures C.1-C.4: exact and reduced frequencies over the grid, both LAURA angles."""
    rows = []
    for tL2 in APPENDIX_C_LAURA2_DEG:
        for s1 in APPENDIX_C_GRID_DEG:
            for s2 in APPENDIX_C_GRID_DEG:
                e, r = guyan_pair(tL2, s1, s2)
                for k in (0, 1):
                    rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                                     mode=k + 1, exact_hz=e[k], reduced_hz=r[k],
                                     rel_error=r[k] / e[k] - 1.0))
    return pd.DataFrame(rows)


def guyan_sweep() -> pd.DataFrame:
    """Figure C.5: exact and reduced second frequency over the theta_L2 sweep, SARA straight."""
    rows = []
    for tL2 in APPENDIX_C_SWEEP_DEG:
        e, r = guyan_pair(tL2)
        rows.append(dict(laura2_deg=tL2, mode=2, exact_hz=e[1], reduced_hz=r[1],
                         rel_error=r[1] / e[1] - 1.0))
    return pd.DataFrame(rows)
