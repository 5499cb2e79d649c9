"""Tests of the test-bed diagnostics (mmlib.testbed.diagnostics) and saturation shares."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from mmlib import experiment, gains, kappa, paths, thesis
from mmlib.data import Record
from mmlib.models import SARA_JOINTS, laura_sara
from mmlib.results import ch6
from mmlib.testbed import diagnostics as dg
from mmlib.testbed import experiments
from mmlib.testbed.experiments import StiffPD
from mmlib.testbed.instruments import Instruments

CFG = (60.0, 0.0, 0.0)


def test_stiff_reference_is_the_test_beds():
    s = StiffPD()
    assert ch6.STIFF_REFERENCE == (s.freq_hz, s.zeta)


def test_the_stiff_hold_keeps_a_6_db_gain_margin_in_the_discrete_loop():
    # StiffPD's rule: the largest zeta (0.01 steps) at 5 Hz with which the discrete loop
    # (FIR rate filter, 4000 Hz) stays stable at every grid configuration with both hold
    # gains doubled; one step more loses it, and so did test bed 1.2's zeta = 0.7 unscaled
    s = StiffPD()
    assert experiments.HOLD_GAIN_MARGIN == 2.0 and s.freq_hz == 5.0
    # The rule over the whole 45 deg grid at both LAURA angles is the test bed's row of the
    # committed rate_filter_options (mmlib.testbed.rate_filters.rate_filter_study, which
    # `make check` regenerates): hold_doubled_radius_max is the largest radius of this hold
    # with both gains doubled (budget.hold_radius(s, HOLD_GAIN_MARGIN).max() per angle) and
    # hold_zeta_limit the rule's zeta (rf.hold_zeta_limit; test_rate_filters checks it
    # against the upward scan). Read, not rebuilt: the two doubled holds over the grid are
    # 256 eigen-decompositions of the 270-state discrete loop (about 15 s).
    from mmlib.testbed import rate_filters as rf

    t = pd.read_csv(paths.TABLES / "rate_filter_options.csv")
    tb = t[t.test_bed.astype(bool)]
    assert sorted(tb.laura2_deg) == sorted(float(a) for a in experiments.TABLE_6_1)
    assert set(tb.option) == {o for o, i in rf.rate_filter_options().items()
                              if i == Instruments()}  # the records' rate estimate
    assert (tb.hold_doubled_radius_max < 1.0).all()  # stable at every configuration
    # zeta + 0.01 is unstable somewhere: the limit is the hold's zeta, not above it
    assert np.allclose(tb.hold_zeta_limit, s.zeta, rtol=0, atol=1e-12)
    assert not tb.hold_zeta_capped.astype(bool).any()
    # test bed 1.2's hold, unscaled: unstable at most of the 128 configurations (counted
    # here until 64 are found: the same statement without the remaining eigenvalues)
    old = StiffPD(5.0, 0.7)
    grid = [(float(a), s1, s2) for a in experiments.TABLE_6_1 for s1 in experiments.GRID_DEG
            for s2 in experiments.GRID_DEG]
    assert len(grid) == 128
    unstable = 0
    for c in grid:
        unstable += int(dg.hold_spectral_radius(old, scale=1.0, configurations=[c])[0] > 1.0)
        if unstable >= 64:
            break
    assert unstable >= 64  # most of the 128 configurations


def test_design_equivalent_truth_loop_equals_the_design_model():
    # additions off: the continuous truth loop has the design model's first-mode pole
    g = dg.deployment_gains("im", *CFG)
    tp = dg.budget_params("none", "on")
    A, M, K = dg.truth_closed_loop(*CFG, g.P, g.D, params=tp)
    m = laura_sara(*CFG, 0.0)
    cl = gains.closed_loop(m.M, m.K, g.P, g.D, m.index(list(SARA_JOINTS)))
    k_truth = kappa.kappa_from_poles(A, M, K).kappa
    k_design = kappa.kappa_from_poles(cl, m.M, m.K).kappa
    assert k_truth == pytest.approx(k_design, rel=1e-6)


def test_discrete_loop_tends_to_the_continuous_one():
    # without the FIR and at a fast clock the discrete first-mode pole is the continuous one
    g = dg.deployment_gains("im", *CFG)
    tp = dg.budget_params("none", "on")
    inst = Instruments(control_rate_hz=20000.0, fir_order=0)
    kd, rho = dg.discrete_kappa(*CFG, g.P, g.D, params=tp, inst=inst)
    kc, _ = dg.first_mode_kappa(*CFG, g.P, g.D, params=tp)
    assert rho < 1.0 + 1e-5  # the design model has undamped modes: marginal at most
    assert kd == pytest.approx(kc, rel=0.01)


def test_delay_margin_shrinks_with_the_derivative_gain():
    # more derivative gain: higher crossover, less delay margin
    g = dg.deployment_gains("im", *CFG)
    m1 = dg.delay_margin(*CFG, g.P, g.D, omega=dg.MARGIN_OMEGA[::3])
    m2 = dg.delay_margin(*CFG, g.P, 4 * g.D, omega=dg.MARGIN_OMEGA[::3])
    assert 0 < m2 < m1 < np.inf


def test_delay_margin_reads_a_response_computed_once():
    # the plant's response does not depend on the gains: passing it gives the same margin
    w = dg.MARGIN_OMEGA[::3]
    G = dg.sara_response(*CFG, omega=w)
    assert G.shape == (w.size, 3, 3)
    for meth in ("im", "pped"):
        g = dg.deployment_gains(meth, *CFG)
        for ctl in ("continuous", "discrete"):
            m = dg.delay_margin(*CFG, g.P, g.D, omega=w, controller=ctl)
            assert dg.delay_margin(*CFG, g.P, g.D, omega=w, controller=ctl,
                                   response=G) == pytest.approx(m, rel=1e-12)
    with pytest.raises(ValueError, match="response of shape"):
        dg.delay_margin(*CFG, g.P, g.D, omega=w[:-1], response=G)


def test_full_pped_has_a_direction_without_gains():
    # P = J^T K J with a 2 x 3 Jacobian (eq. 3.24): rank 2 at most
    g = dg.deployment_gains("pped", -15.0, 45.0, 90.0, matrices="full")
    assert np.linalg.matrix_rank(g.P, tol=1e-9 * np.abs(g.P).max()) <= 2


def _record(tau):
    t = np.arange(-5.0, 20.0, 0.01)
    f = pd.DataFrame({"time_s": t})
    for j, v in zip(("S1", "S2", "S3"), tau(t)):
        f[f"tau_{j}_Nm"] = v
    return Record("x", None, None, {}, f)


def test_saturation_share_counts_samples_at_the_limit():
    lim = thesis.SARA_MAX_TORQUE_NM
    rec = _record(lambda t: (np.where(t < 0, lim[0], 0.0), np.where(t >= 10, -lim[1], 0.1),
                             np.zeros_like(t)))
    s = experiment.saturation_share(rec)
    assert s["sat_before_S1_share"] == 1.0
    assert s["sat_after_S1_share"] == 0.0
    assert s["sat_after_share"] == pytest.approx(0.5, abs=0.01)


def test_record_budget_switches_exactly_one_effect_off():
    # each record-budget case is the calibrated test bed with one instrument effect off
    from mmlib.testbed import budget as tb
    from mmlib.testbed.truth import TruthParameters

    tp0, inst0 = tb.record_variant("none")
    assert tp0 == TruthParameters.calibrated() and inst0 == Instruments()
    tp, inst = tb.record_variant("torque_limits")
    assert not tp.torque_limits and tp == replace(tp0, torque_limits=False) and inst == inst0
    tp, inst = tb.record_variant("encoder_quantisation")
    assert tp == tp0 and min(inst.encoder_ppr.values()) >= 2 ** 48
    assert replace(inst, encoder_ppr=inst0.encoder_ppr) == inst0
    tp, inst = tb.record_variant("gauge_noise")
    assert tp == tp0 and inst == replace(inst0, gauge_noise_microstrain=0.0)
    assert len(tb.record_budget_specs()) == 254  # the whole grid, both methods


def test_a_record_without_gauge_noise_is_the_committed_one_minus_its_noise():
    # the premise: the noise is added after the loop and never fed back, so switching it off
    # changes the strains by exactly experiments.gauge_noise and nothing else
    from mmlib.testbed import budget as tb

    spec = next(s for s in tb.record_budget_specs() if s.theta_L2 == 60.0 and s.method == "im")
    tp, quiet = tb.record_variant("gauge_noise")
    noisy, = experiments.simulate([spec], params=tp, inst=Instruments())
    clean, = experiments.simulate([spec], params=tp, inst=quiet)
    cols = [c for c in noisy.data.columns if c.endswith("_microstrain")]
    others = [c for c in noisy.data.columns if c not in cols]
    assert len(cols) == 4
    noise = experiments.gauge_noise(spec, Instruments(), len(noisy.data))
    np.testing.assert_allclose(noisy.data[cols].to_numpy() - clean.data[cols].to_numpy(),
                               noise, rtol=0, atol=1e-9)
    pd.testing.assert_frame_equal(noisy.data[others], clean.data[others])
    assert noise.std() == pytest.approx(Instruments().gauge_noise_microstrain
                                        / np.sqrt(Instruments().decimation), rel=0.05)
    # the budget's noise-free record: the committed one minus that noise, each rounded to
    # the record's 0.01 ue (so within one digit), every other channel as committed
    rec = tb.noise_free_record(spec)
    committed = tb.read_record(tb.tb_records.record_path(paths.DATA_RAW, spec.record_id,
                                                         spec.kind)[0])
    assert np.abs(committed.frame[cols].to_numpy() - rec.frame[cols].to_numpy()
                  - noise).max() <= 0.0101
    pd.testing.assert_frame_equal(rec.frame[others], committed.frame[others])
