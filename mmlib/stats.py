"""Statistics comparing prediction maps with observed damping performance.

References
----------
Van Vliet (1997), §5.1.3 (coefficient of determination, ref. [12]), §6.3.2.
"""

from __future__ import annotations

import numpy as np

__all__ = ["r2"]


def r2(prediction, observed) -> float:
    """Coefficient of determination of a linear fit of ``observed`` on ``prediction``.

    ``r^2 = 1 - SS_res / SS_tot`` of the least-squares line
    ``observed ~ alpha + beta prediction``, which equals the squared Pearson
    correlation of the two surfaces.  The thesis calls it "the contribution of
    a particular map in determining the shape of a particular observed
    performance surface" (§6.3.2): it is unchanged by scaling or shifting
    either surface, so normalised and raw maps give the same value.

    Parameters
    ----------
    prediction, observed : array_like
        Same shape (e.g. two grids over ``(theta_S1, theta_S2)``); flattened.

    Returns
    -------
    float
        In ``[0, 1]``.

    Raises
    ------
    ValueError
        If the shapes differ, there are fewer than three points, values are
        non-finite, or either surface is constant (r^2 undefined).

    References
    ----------
    Van Vliet (1997), §5.1.3, §6.3.2, Figures 5.5 and 6.10.
    """
    x = np.asarray(prediction, float)
    y = np.asarray(observed, float)
    if x.shape != y.shape:
        raise ValueError(f"prediction and observed must have the same shape, got {x.shape} "
                         f"and {y.shape}")
    x, y = x.ravel(), y.ravel()
    if x.size < 3:
        raise ValueError(f"need at least 3 points, got {x.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("prediction and observed must be finite")
    dx, dy = x - x.mean(), y - y.mean()
    sxx, syy = dx @ dx, dy @ dy
    if sxx == 0:
        raise ValueError("prediction is constant: r^2 is undefined")
    if syy == 0:
        raise ValueError("observed is constant: r^2 is undefined")
    return float(min(1.0, (dx @ dy) ** 2 / (sxx * syy)))
