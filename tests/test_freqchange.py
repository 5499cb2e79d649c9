"""Tests of the Figure 6.6 readings (mmlib.freqchange) and the absorber mass fraction behind them."""

from __future__ import annotations

import numpy as np
import pytest

from mmlib import freqchange, modal, tuning
from mmlib.structures import LinearModel


def _absorber(k=4.0, b=0.3, J=0.5):
    # one structural mode (unit modal mass, stiffness k) inertially coupled to one joint
    return LinearModel(["y", "th"], np.array([[1.0, b], [b, J]]), np.diag([k, 0.0]))


def test_mass_fraction_of_a_single_coupled_joint():
    # unit modal mass, coupling b, joint inertia J: the joint carries m_a = b^2 / J of the mode
    m = _absorber(b=0.3, J=0.5)
    assert modal.absorber_mass_fraction(m, ["th"]) == pytest.approx(0.3**2 / 0.5, rel=1e-12)


def test_one_mu_den_hartogs_ratio_is_built_on_the_same_fraction():
    # absorber mass over main mass: m_a / (1 - m_a), from the one computation of m_a
    m = _absorber(b=0.3, J=0.5)
    f = modal.absorber_mass_fraction(m, ["th"])
    assert tuning.effective_mass_ratio(m, ["th"]) == pytest.approx(f / (1 - f), rel=1e-14)
    assert not hasattr(freqchange, "absorber_mass_ratio")


def test_tuned_joint_splits_the_mode_by_sqrt_m_a():
    # p = J w_e^2 (eq. 3.31): the undamped pair is w_e / sqrt(1 +- sqrt(m_a)), exactly
    k, b, J = 4.0, 0.3, 0.5
    m = _absorber(k, b, J)
    m_a = b * b / J
    r = freqchange.frequency_readings(m, ["th"], np.array([[J * k]]), np.array([[1e-9]]))
    w0 = np.sqrt(k)
    assert r["ref_locked"] == pytest.approx(w0)
    pair = sorted([w0 / np.sqrt(1 + np.sqrt(m_a)), w0 / np.sqrt(1 - np.sqrt(m_a))])
    assert min(abs(r["gains_springs_shape"] - p) for p in pair) < 1e-9
    assert r["gains_springs_order"] == pytest.approx(pair[0], rel=1e-9)
    # without D the closed-loop poles are the undamped pair
    assert min(abs(r["gains_abs_pole_shape"] - p) for p in pair) < 1e-6


def test_stiff_reference_tends_to_locked():
    m = _absorber()
    big = np.array([[1e8]])
    r = freqchange.frequency_readings(m, ["th"], np.array([[2.0]]), np.array([[0.3]]),
                                      reference_P=big, reference_D=np.array([[1e-3]]))
    assert r["ref_stiff_springs"] == pytest.approx(r["ref_locked"], rel=1e-6)
    assert np.isnan(freqchange.frequency_readings(m, ["th"], np.array([[2.0]]),
                                                  np.array([[0.3]]))["ref_stiff_springs"])
