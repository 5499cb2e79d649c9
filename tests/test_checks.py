"""The shared input checks of mmlib.checks."""

import numpy as np
import pytest

from mmlib import checks, examples, fitting, kappa


def test_check_series_returns_float_arrays():
    t, y = checks.check_series([0, 1, 2], [1, 2, 3])
    assert t.dtype == y.dtype == float and t.tolist() == [0.0, 1.0, 2.0]


@pytest.mark.parametrize("t, y, match", [
    ([[0.0, 1.0]], [1.0, 2.0], "V must be 1-D"),
    ([0.0, 1.0, 2.0], [1.0, 2.0], "same length, got 3 and 2"),
    ([0.0, np.nan], [1.0, 2.0], "t contains non-finite"),
    ([0.0, 1.0, 2.0], [1.0, np.inf, np.nan], "V contains 2 non-finite"),
    ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], "strictly increasing"),
])
def test_check_series_names_the_problem(t, y, match):
    with pytest.raises(ValueError, match=match):
        checks.check_series(t, y)


def test_check_series_uses_the_name_given():
    with pytest.raises(ValueError, match="strain contains 1 non-finite"):
        checks.check_series([0.0, 1.0], [np.nan, 0.0], what="strain")


def test_check_coordinate_names():
    m = examples.single_link(0.0)
    assert checks.check_coordinate_names(m, "theta_r", "rigid") == ["theta_r"]
    assert checks.check_coordinate_names(m, ("y_b", "theta_b"), "base") == ["y_b", "theta_b"]
    with pytest.raises(ValueError, match="base must name at least one"):
        checks.check_coordinate_names(m, [], "base")
    with pytest.raises(ValueError, match="base: coordinate 'x_b' not in model"):
        checks.check_coordinate_names(m, ["x_b"], "base")
    with pytest.raises(ValueError, match="duplicate"):
        checks.check_coordinate_names(m, ["y_b", "y_b"], "base")


def test_kappa_and_fitting_share_the_check():
    with pytest.raises(ValueError, match="strictly increasing"):
        kappa.fit_decay([0.0, 2.0, 1.0] * 10, np.ones(30))
    with pytest.raises(ValueError, match="y contains 1 non-finite"):
        fitting.dft_peaks(np.arange(4.0), [0.0, np.nan, 1.0, 2.0], 1)
