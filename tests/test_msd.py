"""Tests for mmlib.msd (thesis Appendix B, eq. B.1-B.8)."""

from functools import lru_cache

import numpy as np
import pytest

from mmlib import msd

RNG = np.random.default_rng(1997)


@lru_cache(maxsize=None)
def _numeric(mb, mr, kb):
    return msd.optimal_gains_numeric(mb, mr, kb)


def _rand_params(n=20):
    return [tuple(np.exp(RNG.uniform(-2, 2, 5))) for _ in range(n)]


@pytest.mark.parametrize("params", _rand_params())
def test_det_sI_minus_A_is_B3(params):
    A = msd.system_matrix(*params)
    np.testing.assert_allclose(np.poly(A), msd.characteristic_polynomial(*params), rtol=1e-10, atol=1e-12)
    # and the polynomial is det(sI - A) at random complex s
    for s in RNG.normal(size=3) + 1j * RNG.normal(size=3):
        det = np.linalg.det(s * np.eye(4) - A)
        np.testing.assert_allclose(det, np.polyval(msd.characteristic_polynomial(*params), s), rtol=1e-9)


@pytest.mark.parametrize("params", _rand_params(5))
def test_printed_B2_does_not_match_B3(params):
    B2 = msd.printed_system_matrix_B2(*params)
    p = np.poly(B2)
    b3 = msd.characteristic_polynomial(*params)
    assert not np.allclose(p, b3, rtol=1e-3)
    mb, mr, kb, kr, cr = params
    # s^3 coefficient has the wrong sign: -c_r(1/m_b + 1/m_r)
    np.testing.assert_allclose(p[1], -cr * (1 / mb + 1 / mr), rtol=1e-10)
    # only the three documented entries differ from the derived matrix
    diff = np.argwhere(~np.isclose(B2, msd.system_matrix(*params)))
    assert sorted(map(tuple, diff)) == [(2, 1), (2, 3), (3, 3)]


def test_system_matrix_newton_energy():
    """Free response: total energy decays at rate c_r * (relative velocity)^2."""
    mb, mr, kb, kr, cr = 1.3, 0.7, 2.0, 0.5, 0.2
    A = msd.system_matrix(mb, mr, kb, kr, cr)
    x = np.array([0.3, -0.1, 0.2, 0.5])
    yb, yr, vb, vr = x
    xd = A @ x
    # d/dt of E = 1/2 m_b vb^2 + 1/2 m_r (vb+vr)^2 + 1/2 k_b yb^2 + 1/2 k_r yr^2
    dE = mb * vb * xd[2] + mr * (vb + vr) * (xd[2] + xd[3]) + kb * yb * vb + kr * yr * vr
    assert dE == pytest.approx(-cr * vr**2, rel=1e-12)


MASS_RATIOS_UNDER = [0.05, 0.1, 0.3, 1.0, 2.0, 3.5]


@pytest.mark.parametrize("ratio", MASS_RATIOS_UNDER)
@pytest.mark.parametrize("kb", [1.0, 4.0e4])
def test_analytic_matches_numeric_under_damped(ratio, kb):
    mb = 2.5
    a = msd.optimal_gains_analytic(mb, ratio * mb, kb)
    n = _numeric(mb, ratio * mb, kb)
    assert a.regime == n.regime == "under-damped"
    assert n.k_r == pytest.approx(a.k_r, rel=1e-6)
    assert n.c_r == pytest.approx(a.c_r, rel=1e-6)
    # closed forms of B.7-B.8 and damping ratio sqrt(m_r/4m_b)
    mr = ratio * mb
    assert a.k_r == pytest.approx(kb * mb * mr / (mb + mr) ** 2, rel=1e-12)
    assert a.c_r == pytest.approx(2 * np.sqrt(kb * mb) * (mr / (mb + mr)) ** 1.5, rel=1e-12)
    assert a.min_damping_ratio == pytest.approx(np.sqrt(ratio / 4), rel=1e-6)


@pytest.mark.parametrize("ratio", MASS_RATIOS_UNDER + [3.9])
def test_B5_B8_poles_are_repeated_pairs(ratio):
    mb, kb = 1.7, 30.0
    s1, s2 = msd.repeated_poles_B5_B6(mb, ratio * mb, kb)
    assert s1 == pytest.approx(np.conj(s2), rel=1e-12)
    assert s1.real < 0 and abs(s1.imag) > 0
    a = msd.optimal_gains_analytic(mb, ratio * mb, kb)
    assert isinstance(a.k_r, float) and isinstance(a.c_r, float)
    # characteristic polynomial is exactly (s - s1)^2 (s - s2)^2  (eq. B.4)
    target = np.poly([s1, s1, s2, s2]).real
    np.testing.assert_allclose(msd.characteristic_polynomial(mb, ratio * mb, kb, a.k_r, a.c_r), target, rtol=1e-10)
    # eigenvalues: two coincident conjugate pairs (to sqrt(eps) accuracy)
    p = a.poles
    assert np.abs(p - np.where(p.imag > 0, s1 if s1.imag > 0 else s2, s2 if s1.imag > 0 else s1)).max() < 1e-6 * abs(s1)


def test_critical_mass_ratio_quadruple_real_pole():
    mb, kb = 3.0, 12.0
    a = msd.optimal_gains_analytic(mb, 4 * mb, kb)
    assert a.regime == "critical"
    s1, s2 = msd.repeated_poles_B5_B6(mb, 4 * mb, kb)
    wc = np.sqrt(kb / (5 * mb))
    assert s1 == pytest.approx(-wc, rel=1e-14) and s2 == pytest.approx(-wc, rel=1e-14)
    np.testing.assert_allclose(
        msd.characteristic_polynomial(mb, 4 * mb, kb, a.k_r, a.c_r), np.poly([-wc] * 4), rtol=1e-12
    )
    # quadruple root: eigvals only resolve it to ~eps**(1/4)
    assert np.abs(a.poles + wc).max() < 1e-3 * wc
    assert a.min_damping_ratio > 1 - 1e-6
    n = _numeric(mb, 4 * mb, kb)
    assert n.regime == "critical"
    assert n.k_r == pytest.approx(a.k_r, rel=1e-6) and n.c_r == pytest.approx(a.c_r, rel=1e-6)


@pytest.mark.parametrize("ratio", [5.0, 8.0, 20.0])
def test_over_damped_B5_B8_is_not_the_optimum(ratio):
    """Finding: for m_r > 4 m_b, B.5-B.8 gives real, stable double poles (all
    damping ratios 1, tied for the max of the ratio criterion) but NOT the
    fastest slowest pole among all-real designs; the numeric optimum is a
    slow triple pole, strictly better."""
    mb, kb = 1.0, 9.0
    mr = ratio * mb
    wb = np.sqrt(kb / mb)
    s1, s2 = msd.repeated_poles_B5_B6(mb, mr, kb)
    assert max(abs(s1.imag), abs(s2.imag)) <= 1e-12 * abs(s2) and s2.real < s1.real < -1e-6 * wb
    a = msd.optimal_gains_analytic(mb, mr, kb)
    assert a.regime == "over-damped" and a.method == "B.5-B.8"
    assert a.min_damping_ratio == pytest.approx(1.0, abs=1e-8)
    np.testing.assert_allclose(
        msd.characteristic_polynomial(mb, mr, kb, a.k_r, a.c_r), np.poly([s1, s1, s2, s2]).real, rtol=1e-10
    )
    assert a.slowest_decay_rate == pytest.approx(-s1.real, rel=1e-6)

    n = _numeric(mb, mr, kb)
    assert n.regime == "over-damped"
    assert n.min_damping_ratio == pytest.approx(1.0, abs=1e-8)  # all poles real
    assert n.slowest_decay_rate > 1.2 * a.slowest_decay_rate  # strictly (much) better

    t = msd.optimal_gains_analytic(mb, mr, kb, branch="optimal")
    k_r, c_r, r, w = msd.triple_root_gains(mb, mr, kb)
    assert t.method == "triple-root" and (t.k_r, t.c_r) == (k_r, c_r)
    assert 0 < r < w
    np.testing.assert_allclose(
        msd.characteristic_polynomial(mb, mr, kb, k_r, c_r), np.poly([-r, -r, -r, -w]), rtol=1e-10
    )
    # the independent numeric search converges to the triple-root design
    assert n.k_r == pytest.approx(k_r, rel=1e-3) and n.c_r == pytest.approx(c_r, rel=1e-3)
    # eigvals resolves a near-triple root only to ~eps**(1/3) relative to the
    # perturbation, so the decay read off the poles is looser than the gains
    assert n.slowest_decay_rate == pytest.approx(r, rel=1e-2)
    assert n.slowest_decay_rate <= r * (1 + 1e-6)
    print(ratio, a.slowest_decay_rate / wb, r / wb)


def test_optimal_branch_equals_repeated_when_not_over_damped():
    for ratio in (0.5, 4.0):
        a = msd.optimal_gains_analytic(1.0, ratio, 1.0)
        b = msd.optimal_gains_analytic(1.0, ratio, 1.0, branch="optimal")
        assert (a.k_r, a.c_r, a.method) == (b.k_r, b.c_r, b.method)
    with pytest.raises(ValueError, match="branch"):
        msd.optimal_gains_analytic(1.0, 1.0, 1.0, branch="best")
    with pytest.raises(ValueError, match="m_r"):
        msd.triple_root_gains(1.0, 2.0, 1.0)


def test_damping_ratio_definition():
    z = msd.damping_ratios(np.array([-1.0, -1 + 1j, 1j, 0.5, 0.0]))
    np.testing.assert_allclose(z, [1.0, np.sqrt(0.5), 0.0, -1.0, 0.0])


BAD = [-1.0, 0.0, np.nan, np.inf, -np.inf]


@pytest.mark.parametrize("name", ["m_b", "m_r", "k_b"])
@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize(
    "func",
    [msd.optimal_gains_analytic, msd.optimal_gains_numeric, msd.repeated_poles_B5_B6],
)
def test_bad_inputs_raise_naming_argument(func, name, bad):
    kw = dict(m_b=1.0, m_r=0.5, k_b=2.0)
    kw[name] = bad
    with pytest.raises(ValueError, match=name):
        func(**kw)


@pytest.mark.parametrize("name", ["m_b", "m_r", "k_b"])
def test_bad_inputs_system_matrix(name):
    kw = dict(m_b=1.0, m_r=0.5, k_b=2.0, k_r=0.1, c_r=0.1)
    kw[name] = -1.0
    with pytest.raises(ValueError, match=f"{name} must be positive, got -1.0"):
        msd.system_matrix(**kw)
    with pytest.raises(ValueError, match=name):
        msd.characteristic_polynomial(**kw)
    kw[name] = 1.0
    kw["c_r"] = np.nan
    with pytest.raises(ValueError, match="c_r"):
        msd.system_matrix(**kw)
