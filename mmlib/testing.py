"""Named tolerance helpers for tests against thesis values and ground truth.

In the manner of :mod:`numpy.testing`: each helper raises ``AssertionError``
with a message that names the quantity, the reference and the tolerance, so
a failing comparison reads like a line of the scorecard.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["assert_rel_close", "assert_abs_close", "rel_diff", "round_up"]


def round_up(x: float) -> float:
    """``x`` rounded up to one significant digit (0.63 -> 0.7, 3.18 -> 4, 9.2 -> 10).

    The rule that turns a measured difference (times a margin) into a stated
    tolerance: :mod:`mmlib.testbed.compare` for records,
    :mod:`mmlib.results.check` for tables.
    """
    if not x > 0:
        return 0.0
    e = math.floor(math.log10(x))
    d = math.ceil(round(x / 10.0 ** e, 9))
    return float(f"{d}e{e}") if d < 10 else float(f"1e{e + 1}")


def rel_diff(actual, expected) -> np.ndarray:
    """``(actual - expected) / |expected|`` elementwise."""
    a = np.asarray(actual, float)
    e = np.asarray(expected, float)
    return (a - e) / np.abs(e)


def assert_rel_close(actual, expected, rtol: float, what: str = "value") -> None:
    """Assert ``|actual / expected - 1| <= rtol`` elementwise.

    Parameters
    ----------
    actual, expected : array_like
    rtol : float
        Relative tolerance (0.01 is 1 %).
    what : str
        Name of the quantity for the message, e.g. ``"Table 2.6 I mode 1"``.
    """
    d = np.abs(rel_diff(actual, expected))
    if not np.all(d <= rtol):
        i = int(np.argmax(d))
        raise AssertionError(
            f"{what}: relative difference {d.flat[i]:.3%} exceeds {rtol:.3%} "
            f"(reproduced {np.ravel(actual)[i]!r}, reference {np.ravel(expected)[i]!r})")


def assert_abs_close(actual, expected, atol: float, what: str = "value") -> None:
    """Assert ``|actual - expected| <= atol`` elementwise (for mode-shape entries)."""
    d = np.abs(np.asarray(actual, float) - np.asarray(expected, float))
    if not np.all(d <= atol):
        i = int(np.argmax(d))
        raise AssertionError(
            f"{what}: absolute difference {d.flat[i]:.4g} exceeds {atol:.4g} "
            f"(reproduced {np.ravel(actual)[i]!r}, reference {np.ravel(expected)[i]!r})")
