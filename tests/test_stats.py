"""Coefficient of determination (thesis §5.1.3)."""

import numpy as np
import pytest

from mmlib.stats import r2
from mmlib.testing import assert_abs_close


def test_r2_known_values():
    rng = np.random.default_rng(11)
    x = rng.standard_normal(200)
    assert_abs_close(r2(x, 3 * x - 2), 1.0, 1e-12, "exact linear relation")
    y = x + rng.standard_normal(200)
    c = np.corrcoef(x, y)[0, 1]
    assert_abs_close(r2(x, y), c**2, 1e-12, "squared correlation")
    # regression definition 1 - SS_res / SS_tot
    b, a = np.polyfit(x, y, 1)
    res = y - (a + b * x)
    assert_abs_close(r2(x, y), 1 - res @ res / np.sum((y - y.mean()) ** 2), 1e-12, "1-SSres/SStot")
    assert_abs_close(r2(10 * x + 5, y), r2(x, y), 1e-12, "scale invariance")


def test_r2_bad_input():
    with pytest.raises(ValueError, match="same shape"):
        r2([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="constant"):
        r2([1, 1, 1], [1, 2, 3])
    with pytest.raises(ValueError, match="finite"):
        r2([1, np.nan, 3], [1, 2, 3])
    with pytest.raises(ValueError, match="at least 3"):
        r2([1, 2], [1, 2])
