"""mmlib.grids: the one +-180 deg convention and the thesis's grids.

The counts are the thesis's: OLS "in 15 deg intervals" (§5.2.1) over a full turn of both SARA
joints is 24 x 24 configurations; the experiments' "45 deg increments" (§6.1) 8 x 8 per LAURA angle.
"""

from __future__ import annotations

import numpy as np
import pytest

from mmlib import grids


@pytest.mark.parametrize("step", [5.0, 15.0, 30.0, 45.0, 7.5])
def test_circle_counts_each_configuration_once(step):
    a = grids.circle(step)
    assert len(a) == round(360.0 / step)
    assert a[0] == pytest.approx(-180.0, abs=1e-12) and a[-1] < 180.0 - 1e-6
    # no two angles are the same configuration on the circle
    wrapped = np.round(np.mod(a + 180.0, 360.0), 9)
    assert len(np.unique(wrapped)) == len(a)


@pytest.mark.parametrize("step", [15.0, 30.0, 45.0])
def test_closed_circle_repeats_only_the_edge(step):
    a, b = grids.circle(step, closed=True), grids.circle(step)
    assert len(a) == len(b) + 1
    assert a[-1] == pytest.approx(180.0, abs=1e-12)
    np.testing.assert_allclose(a[:-1], b, rtol=0, atol=1e-12)


def test_span_of_a_full_turn_is_the_half_open_circle():
    np.testing.assert_allclose(grids.span(-180.0, 180.0, 15.0), grids.circle(15.0), atol=1e-12)
    np.testing.assert_allclose(grids.span(0.0, 360.0, 90.0), [0.0, 90.0, 180.0, 270.0])
    np.testing.assert_allclose(grids.span(-90.0, 90.0, 45.0), [-90, -45, 0, 45, 90])
    assert list(grids.span(0.0, 0.0, 15.0)) == [0.0]


@pytest.mark.parametrize("bad", [0.0, -5.0, float("nan"), float("inf")])
def test_a_bad_step_is_refused(bad):
    with pytest.raises(ValueError, match="grid step"):
        grids.circle(bad)
    with pytest.raises(ValueError, match="grid step"):
        grids.span(-90.0, 90.0, bad)


def test_span_refuses_an_inverted_range():
    with pytest.raises(ValueError, match="below low"):
        grids.span(10.0, -10.0, 5.0)


def test_the_thesis_grids():
    assert len(grids.OLS_DEG) ** 2 == 24 * 24  # §5.2.1, "-180..165"
    assert grids.OLS_DEG[-1] == pytest.approx(165.0)
    assert len(grids.EXPERIMENT_DEG) ** 2 == 64  # §6.1, 45 deg increments
    assert len(grids.EXPERIMENT_PLOT_DEG) == 9 and grids.EXPERIMENT_PLOT_DEG[-1] == 180.0
    assert len(grids.VS_DEG) == 72
    assert len(grids.APPENDIX_C_SWEEP_DEG) == 73
    assert grids.APPENDIX_C_SWEEP_DEG[0] == -90.0 and grids.APPENDIX_C_SWEEP_DEG[-1] == 90.0
