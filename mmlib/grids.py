"""The configuration grids of every study, and the one ±180° convention.

A micro joint angle lives on a circle: -180° and +180° are the same
configuration.  The convention of the compendium, stated once here:

* a grid over a full turn is **half-open**, ``-180, -180 + step, ..., < 180``
  (:func:`circle`): every configuration once, so that a mean, an r² or a
  "best of the grid" counts none twice.  This is the thesis's 15° OLS grid,
  "-180..165" (§5.2.1, 24 x 24 configurations), and the 45° grid of the
  experiments (§6.1: "in 45° increments", 8 x 8 configurations per LAURA angle);
* a grid that a figure *plots* repeats the -180° edge at +180° so the surface
  closes (:func:`circle` with ``closed=True``).  The tables whose figures are
  drawn that way keep the repeated edge; the studies that take statistics over
  them drop it (``[:-1]``) or use the half-open grid;
* a joint with a limited range, ``[low, high]``, gets ``low, low + step, ...,
  high`` (:func:`span`); a range of a full turn is the half-open circle.

Every study's grid is a named constant below, so a reader finds in one place
which configurations a table covers and whether +180° is in it.

References
----------
Van Vliet (1997), §4.4 (Figures 4.6-4.8, 30° maps), §5.1 (VS, Figures 5.2-5.6),
§5.2.1 (OLS, 15°), §6.1 (the 45° experiment grid), Figures 6.7-6.9
(15° maps), Appendix C.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "circle",
    "span",
    "CH4_MAP_DEG",
    "VS_DEG",
    "OLS_DEG",
    "EXPERIMENT_DEG",
    "EXPERIMENT_PLOT_DEG",
    "CH6_MAP_DEG",
    "SPECIAL_DEG",
    "APPENDIX_C_DEG",
    "APPENDIX_C_SWEEP_DEG",
]

_EPS = 1e-9  # degrees: far below any grid step, far above rounding of a sum of steps


def _step(step_deg: float) -> float:
    step = float(step_deg)
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"grid step must be a positive number of degrees, got {step_deg!r}")
    return step


def circle(step_deg: float, *, closed: bool = False) -> np.ndarray:
    """Angles (deg) of a full turn: ``-180, -180 + step, ...``.

    Parameters
    ----------
    step_deg : float
        Grid step (> 0).
    closed : bool
        ``False`` (default): half-open, ``< 180``, each configuration once (the
        convention of every statistic).  ``True``: +180° too, the -180° edge
        repeated for a plotted surface.

    Returns
    -------
    ndarray of float
    """
    step = _step(step_deg)
    return np.arange(-180.0, 180.0 + (_EPS if closed else -_EPS), step)


def span(low_deg: float, high_deg: float, step_deg: float) -> np.ndarray:
    """Angles (deg) of a limited joint range: ``low, low + step, ...`` up to ``high``.

    A range of a full turn (``high - low >= 360``) is :func:`circle`'s
    half-open convention shifted to start at ``low``: ``high`` is ``low`` again
    and is dropped.

    Parameters
    ----------
    low_deg, high_deg : float
        The range (``low <= high``).
    step_deg : float
        Grid step (> 0).

    Returns
    -------
    ndarray of float
    """
    step = _step(step_deg)
    lo, hi = float(low_deg), float(high_deg)
    if hi < lo:
        raise ValueError(f"range [{lo}, {hi}]: high is below low")
    a = np.arange(lo, hi + _EPS, step)
    if hi - lo >= 360.0 - _EPS and a.size > 1 and abs(a[-1] - lo - 360.0) < _EPS:
        a = a[:-1]
    return a


#: Chapter 4 maps of LAURA-SARA at theta_L2 = -15° (Figures 4.6-4.8 style), 30°, closed
#: (13 x 13: the figures' surfaces include +180°).
CH4_MAP_DEG = circle(30.0, closed=True)
#: The VS link angle (Figures 5.2-5.6): 5°, half-open (72 angles).
VS_DEG = circle(5.0)
#: The OLS grid of §5.2.1, "-180..165": 15°, half-open (24 x 24 = 576 configurations).
OLS_DEG = circle(15.0)
#: The experiments' SARA grid (§6.1, "in 45° increments"): 45°, half-open (8 x 8 per LAURA angle).
EXPERIMENT_DEG = circle(45.0)
#: The same grid closed (9 x 9), as the Chapter 6 tables plot it (Figures 6.1-6.6).
EXPERIMENT_PLOT_DEG = circle(45.0, closed=True)
#: The Chapter 6 prediction maps (Figures 6.7-6.9): 15°, half-open.
CH6_MAP_DEG = circle(15.0)
#: The test bed's search for the P-PED special configurations (§6.2.1): 15°, half-open.
SPECIAL_DEG = circle(15.0)
#: Appendix C's map grid: 15°, closed (25 x 25, the figures' surfaces).
APPENDIX_C_DEG = circle(15.0, closed=True)
#: Appendix C's sweep of the LAURA elbow theta_L2 (Figure C.5), -90..90° in 2.5° steps (closed range).
APPENDIX_C_SWEEP_DEG = span(-90.0, 90.0, 2.5)
