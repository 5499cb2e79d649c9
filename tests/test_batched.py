"""Issue 24, item 1: batched plants and designs give the per-configuration numbers.

The OLS models of a stack of SARA configurations (:func:`mmlib.models.ols_batch`), the
batched gain designs (:func:`mmlib.gainmethods.design_im_batch`,
:func:`mmlib.gainmethods.design_pped_batch`, through :func:`mmlib.recipes.ols_gain_stacks`)
and the batched κ of :func:`mmlib.sweeps.ols_kappa_grid` against the per-configuration path
(:func:`mmlib.models.ols`, :func:`mmlib.recipes.ols_gain_sets`,
:func:`mmlib.performance.ols_study`), 1e-10 relative.

Absolute tolerances are set from the scale of what is compared: 1e-14 of the largest entry
of the matrix (an entry that is exactly zero in one path may be a rounding residue of the
larger entries in the other: a sum of products of the largest entries, ~1e-16 of them), and
for κ = -2 Re s 1e-12 of the pole's magnitude |s| (the rounding of a computed eigenvalue is
absolute, about 1e-16 |s| times its condition, so a nearly undamped pole, ζ ~ 1e-6, has only
an absolute accuracy).
"""

import numpy as np
import pytest

from mmlib import gainmethods, gains, grids, models, recipes, sweeps
from mmlib import performance as pf

#: 60 deg grid (-180 ... 120) plus +180 (the same configuration as -180 by another angle)
#: and 90 (cos 90 deg: the round-off zeros of eq. 3.20); theta_S2 = +-180 folds the arm.
AXIS = np.concatenate([grids.circle(60.0), [180.0, 90.0]])
S1, S2 = np.repeat(AXIS, len(AXIS)), np.tile(AXIS, len(AXIS))


def _close(got, ref, *, rtol=1e-10, rel_atol=1e-14):
    """``assert_allclose`` with an absolute floor of ``rel_atol`` times the scale of ``ref``."""
    ref = np.asarray(ref, float)
    scale = max(np.abs(ref).max(), 1e-300)
    np.testing.assert_allclose(got, ref, rtol=rtol, atol=rel_atol * scale)


@pytest.mark.parametrize("sara", ["full", "locked", "base"])
@pytest.mark.parametrize("theta_s3", [0.0, -75.0])
def test_ols_batch_is_ols(sara, theta_s3):
    st = models.ols_batch(S1, S2, theta_s3, sara=sara)
    assert len(st) == len(S1)
    for i in range(len(S1)):
        m = models.ols(S1[i], S2[i], theta_s3, sara=sara)
        assert st.names == m.names
        _close(st.M[i], m.M)
        _close(st.K[i], m.K)
    assert st.info["theta_S"].shape == (len(S1), 3)


def test_ols_batch_broadcasts_and_drops_like_a_model():
    st = models.ols_batch(30.0, [0.0, 45.0, 90.0], params=models.OLSParameters(), degrees=True)
    assert st.M.shape == (3, 5, 5)
    locked = st.drop(models.SARA_JOINTS)
    m = models.ols(30.0, 45.0).drop(models.SARA_JOINTS)
    assert locked.names == m.names
    _close(locked.M[1], m.M)
    one = st.model(2)
    _close(one.M, models.ols(30.0, 90.0).M)
    rad = models.ols_batch(np.radians(30.0), np.radians(45.0), degrees=False)
    _close(rad.M[0], st.M[1])
    with pytest.raises(ValueError, match="finite"):
        models.ols_batch([0.0, np.nan], 0.0)


def test_every_method_has_a_batched_design():
    for name in gainmethods.names():
        assert gainmethods.get(name).design_batch is not None, name


@pytest.mark.parametrize("diagonal", [True, False])
def test_batched_designs_are_the_per_configuration_designs(diagonal):
    diag = {m: diagonal for m in recipes.METHODS["ols"]}
    stacks = recipes.ols_gain_stacks(S1, S2, 0.0, diagonal=diag)
    for i in range(len(S1)):
        sets = recipes.ols_gain_sets(S1[i], S2[i], 0.0, diagonal=diag)
        for meth, st in stacks.items():
            g = sets[meth]
            assert (st.method, st.joints, st.locked) == (g.method, g.joints, g.locked)
            _close(st.P[i], g.P)
            _close(st.D[i], g.D)
            plant = st.plant()
            _close(plant.M[i], g.plant().M)
            _close(plant.K[i], g.plant().K)
            one = st.gain_set(i)
            _close(one.P, g.P)
            assert one.plant().names == g.plant().names
            if meth == "im":
                _close(st.info["omega_tuned"][i], g.info["omega_tuned"])
            else:
                _close(st.info["design"].J_cm[i], g.info["design"].J_cm)
                # the exact zeros of eq. 3.20 stay exact (a joint without gain is free)
                assert np.array_equal(st.P[i] == 0.0, g.P == 0.0)


def test_batched_kappa_is_the_study_kappa():
    b = sweeps.ols_kappa_grid(AXIS, AXIS, progress=False)
    ref = pf.ols_study(AXIS, AXIS, time_history=False, progress=False)
    assert list(b.method) == list(ref.method)
    np.testing.assert_array_equal(b.theta_s1_deg, ref.theta_s1_deg)
    np.testing.assert_array_equal(b.theta_s2_deg, ref.theta_s2_deg)
    s_abs = np.hypot(b.kappa_per_s / 2.0, 2.0 * np.pi * b.freq_hz)  # |s| of the chosen pole
    got, want = b.kappa_per_s.to_numpy(), ref.kappa_per_s.to_numpy()
    assert np.all(np.abs(got - want) <= 1e-10 * np.abs(want) + 1e-12 * s_abs)


def test_batched_tuning_frequencies_are_modes():
    locked = models.ols_batch(S1, S2).drop(models.SARA_JOINTS)
    w = gains.im_tuning_frequencies_batch(locked, 2, reduction=0.07)
    for i in range(len(S1)):
        _close(w[i], gains.im_tuning_frequencies(locked.model(i), 2, reduction=0.07))


def test_the_formulas_take_a_stack():
    rng = np.random.default_rng(3)
    X = rng.standard_normal((6, 2, 2))
    M = X @ np.swapaxes(X, 1, 2) + 0.5 * np.eye(2)
    w1 = rng.uniform(2.0, 4.0, 6)
    w2 = w1 * rng.uniform(3.0, 6.0, 6)
    for root in ("rule_of_thumb", "printed", "other"):
        P, D = gains.im_gains_diagonal(M, w1, w2, 0.3, root=root)
        for i in range(6):
            p, d = gains.im_gains_diagonal(M[i], w1[i], w2[i], 0.3, root=root)
            _close(P[i], p)
            _close(D[i], d)
    P, D = gains.im_gains_full(M, w1, 0.5)
    p, d = gains.im_gains_full(M[4], w1[4], 0.5)
    _close(P[4], p)
    _close(D[4], d)
    ang = rng.uniform(-180.0, 180.0, (6, 3))
    J = gains.virtual_jacobian([0.3, 0.2, 0.05], ang, degrees=True)
    K_r, C_r = np.diag([0.0, 7.0]), np.diag([0.0, 2.0])
    P, D = gains.pped_joint_gains(J, K_r, C_r, diagonal=True)
    for i in range(6):
        Ji = gains.virtual_jacobian([0.3, 0.2, 0.05], ang[i], degrees=True)
        _close(J[i], Ji)
        p, d = gains.pped_joint_gains(Ji, K_r, C_r, diagonal=True)
        _close(P[i], p)
        _close(D[i], d)


def test_a_stack_names_the_configuration_without_diagonal_im():
    M = np.stack([np.eye(2), [[1.0, 0.5], [0.5, 1.0]]])  # coupled: eq. 3.37 may have no root
    with pytest.raises(ValueError, match="configuration 1: no real diagonal IM gains"):
        gains.im_gains_diagonal(M, [1.0, 1.0], [5.0, 1.01])
    with pytest.raises(ValueError, match=r"omega_1\[1\] must be positive"):
        gains.im_gains_diagonal(M, [1.0, -1.0], [5.0, 5.0])
    bad = M.copy()
    bad[1, 0, 1] = 5.0
    with pytest.raises(ValueError, match=r"M_rr\[1\] is not symmetric"):
        gains.im_gains_full(bad, [1.0, 2.0])
