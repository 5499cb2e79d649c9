"""Tests of the rate estimates of the test bed (Instruments.rate_estimate, §2.5.2) and their study."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.signal import tf2ss

from mmlib.testbed import diagnostics as dg
from mmlib.testbed import experiments
from mmlib.testbed import rate_filters as rf
from mmlib.testbed.instruments import Instruments, rate_filter, rate_filter_taps
from mmlib.testbed.truth import TruthParameters

CFG = (60.0, -45.0, -90.0)

#: One instrument per option (a short FIR keeps the independent realisation well conditioned).
OPTIONS = {
    "fir": Instruments(fir_order=4, fir_cutoff_hz=200.0),
    "difference_lowpass": Instruments(rate_estimate="difference_lowpass",
                                      lowpass_cutoff_hz=100.0),
    "difference": Instruments(rate_estimate="difference"),
}


def test_default_is_the_fir_of_the_records():
    inst = Instruments()
    assert inst.rate_estimate == "fir"
    b, a = rate_filter(inst)
    assert b.size == inst.fir_order + 1 and a.size == 1
    np.testing.assert_array_equal(b, rate_filter_taps(inst))
    # the committed sidecars describe the instruments without the new fields
    assert set(inst.describe()) == {"control_rate_hz", "record_rate_hz", "encoder_ppr",
                                    "fir_order", "fir_cutoff_hz", "gauge_noise_microstrain"}
    lp = Instruments(rate_estimate="difference_lowpass", lowpass_cutoff_hz=50.0).describe()
    assert lp["rate_estimate"] == "difference_lowpass" and lp["lowpass_cutoff_hz"] == 50.0


def test_unknown_rate_estimate_or_cutoff_is_refused():
    with pytest.raises(ValueError, match="rate_estimate"):
        Instruments(rate_estimate="kalman")
    with pytest.raises(ValueError, match="lowpass_cutoff_hz"):
        Instruments(rate_estimate="difference_lowpass", lowpass_cutoff_hz=2500.0)


@pytest.mark.parametrize("opt", sorted(OPTIONS))
def test_every_filter_has_unit_dc_gain(opt):
    h0 = dg.rate_filter_response(OPTIONS[opt], np.array([1.0]))[0]
    assert abs(h0 - 1.0) < 1e-12


def test_tustin_lowpass_is_3_db_down_at_its_prewarped_cutoff():
    fc = 100.0
    inst = Instruments(rate_estimate="difference_lowpass", lowpass_cutoff_hz=fc)
    h = dg.rate_filter_response(inst, np.exp(-2j * np.pi * fc * inst.dt))
    assert abs(abs(h) - 1 / np.sqrt(2)) < 1e-12
    # the recursion's pole is the bilinear image of the analogue pole -w_c
    b, a = rate_filter(inst)
    c = np.tan(np.pi * fc * inst.dt)
    assert -a[1] == pytest.approx((1 - c) / (1 + c), rel=1e-14)


def test_delays_are_the_analytic_ones():
    # linear-phase FIR of order N after the backward difference: (N + 1) / 2 samples at any
    # frequency; the Tustin low-pass, pre-warped: T / (2 tan(pi fc T)) (about 1 / (2 pi fc))
    # at low frequency, plus half a sample
    inst = Instruments()
    f = np.array([0.5, 2.8])
    d = rf.rate_delay_s(inst, f)
    np.testing.assert_allclose(d, (inst.fir_order + 1) / 2 * inst.dt, rtol=1e-9)
    lp = Instruments(rate_estimate="difference_lowpass", lowpass_cutoff_hz=100.0)
    d = rf.rate_delay_s(lp, np.array([0.5]))
    T = lp.dt
    assert d[0] == pytest.approx(T / (2 * np.tan(np.pi * 100.0 * T)) + 0.5 * T, rel=1e-4)
    d = rf.rate_delay_s(Instruments(rate_estimate="difference"), np.array([0.5, 10.0]))
    np.testing.assert_allclose(d, 0.5 * lp.dt, rtol=1e-6)


def test_rate_noise_formula_matches_quantised_encoder_data():
    # the model's assumption made true: readings of an angle that moves by many quanta at
    # random between samples, so that the quantisation errors are independent; the noise
    # is the estimate of the readings minus the estimate of the true angle (linear filter)
    from scipy.signal import lfilter

    rng = np.random.default_rng(7)
    for inst in (Instruments(), Instruments(rate_estimate="difference_lowpass",
                                            lowpass_cutoff_hz=100.0),
                 Instruments(rate_estimate="difference")):
        q = inst.resolution("S1")
        theta = 0.1 + q * rng.uniform(0.0, 1000.0, 100000)
        meas = np.round(theta / q) * q
        b, a = rate_filter(inst)
        err = lfilter(b, a, np.diff(meas - theta) / inst.dt)[5000:]
        assert np.std(err) == pytest.approx(rf.rate_noise_sd(inst, "S1"), rel=0.03)


def _independent_loop(inst, P, D, params):
    """The same discrete loop assembled from a transfer-function realisation of the rate."""
    Phi, Gam, E = dg.discrete_plant(*CFG, params=params, inst=inst)
    n = Phi.shape[0] // 2
    b, a = rate_filter(inst)
    num = np.convolve([1.0, -1.0], b) / inst.dt  # (1 - z^-1) / T * B(z^-1)
    m = max(num.size, a.size)
    Ac, Bc, Cc, Dc = tf2ss(np.pad(num, (0, m - num.size)), np.pad(a, (0, m - a.size)))
    nc = Ac.shape[0]
    I3 = np.eye(3)
    Ac3, Bc3, Cc3, Dc3 = (np.kron(I3, Ac), np.kron(I3, Bc), np.kron(I3, Cc), Dc[0, 0] * I3)
    Es, El = E[2:5], E[:2]
    Cq = np.hstack([Es, np.zeros((3, n))])  # SARA angles from [q, q']
    Fx = np.zeros((5, 2 * n))
    Fx[:2, :n] = -np.diag(experiments.LAURA_GAINS) @ El
    Fx[2:] = -P @ Cq - D @ Dc3 @ Cq
    Fc = np.zeros((5, 3 * nc))
    Fc[2:] = -D @ Cc3
    top = np.hstack([Phi + Gam @ Fx, Gam @ Fc])
    bottom = np.hstack([Bc3 @ Cq, Ac3])
    return np.vstack([top, bottom])


@pytest.mark.parametrize("opt", sorted(OPTIONS))
def test_discrete_loop_eigenvalues_equal_an_independent_construction(opt):
    inst = OPTIONS[opt]
    tp = TruthParameters.calibrated(n_elements=1)
    g = dg.deployment_gains("pped", *CFG)
    Ad, _ = dg.discrete_closed_loop(*CFG, g.P, g.D, params=tp, inst=inst)
    ref = np.linalg.eigvals(_independent_loop(inst, g.P, g.D, tp))
    mine = np.linalg.eigvals(Ad)
    big_ref = ref[np.abs(ref) > 1e-6]
    big = mine[np.abs(mine) > 1e-6]
    # the state of discrete_closed_loop is not minimal: only zero eigenvalues are extra
    assert big.size == big_ref.size
    for z in big_ref:
        assert np.min(np.abs(big - z)) < 1e-8, z


@pytest.mark.parametrize("opt", sorted(OPTIONS))
def test_linear_simulation_of_the_loop_matches_the_records_loop(opt, monkeypatch):
    # experiments.simulate without quantisation (2^48 pulses), noise and limits, over a
    # shortened deployment, against z_{k+1} = Ad z_k + G dev_k from discrete_closed_loop
    monkeypatch.setattr(experiments, "DEPLOY_TIMES", (-0.3, -0.2, 0.0))
    monkeypatch.setattr(experiments, "DEPLOYMENT_END_S", 0.4)
    inst = replace(OPTIONS[opt], encoder_ppr={j: 2 ** 48 for j in Instruments().encoder_ppr},
                   gauge_noise_microstrain=0.0)
    tp = TruthParameters.calibrated(n_elements=1, torque_limits=False)
    tL2, s1, s2 = CFG
    spec = experiments.Spec("x", "deployment", 0, tL2, s1, s2, 0.0, method="im")
    rec = experiments.simulate([spec], params=tp, inst=inst)[0]
    gm = rec.meta["gains"]
    plant = dg.discrete_plant(tL2, s1, s2, params=tp, inst=inst)
    Phi, Gam, E = plant
    n = Phi.shape[0] // 2
    A_hold, _ = dg.discrete_loop_matrix(plant, gm["stiff_P"], gm["stiff_D"], inst=inst)
    A_damp, _ = dg.discrete_loop_matrix(plant, gm["P"], gm["D"], inst=inst)
    ns = A_hold.shape[0]
    from mmlib.testbed.truth import truth_model
    tm = truth_model(tL2, s1, s2, 0.0, sara="full", params=tp)
    L1s, L1f, L2s, L2f = experiments.TABLE_6_1[int(tL2)]
    dev0 = np.radians([L1s - L1f, L2s - L2f])
    PL = np.array(experiments.LAURA_GAINS)
    Kc = tm.stiffness_with_gains({"L1": PL[0], "L2": PL[1]})
    for i in range(3):
        Kc = Kc + gm["stiff_P"][i, i] * np.outer(tm.B[:, 2 + i], tm.E[2 + i])
    z = np.zeros(ns)
    z[:n] = np.linalg.solve(Kc, tm.B[:, :2] @ (PL * dev0))
    z[2 * n:2 * n + 3] = E[2:5] @ z[:n]
    Gref = np.zeros((ns, 2))
    Gref[:2 * n] = Gam[:, :2] @ np.diag(PL)
    dt, dec = inst.dt, inst.decimation
    t0, t1, t2 = experiments.DEPLOY_TIMES
    k_first = int(round(t0 / dt))
    k_last = int(round(experiments.DEPLOYMENT_END_S / dt))
    out = []
    for k in range(k_first - dec + 1, k_last + 1):
        t = k * dt
        if k >= k_first and (k - k_first) % dec == 0:
            out.append(E @ z[:n])
        frac = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        z = (A_hold if t < t2 else A_damp) @ z + Gref @ (dev0 * (1.0 - frac))
    out = np.degrees(np.array(out))
    nominal = np.array([L1f, L2f, s1, s2, 0.0])
    names = ["L1", "L2", "S1", "S2", "S3"]
    got = np.column_stack([rec.data[f"theta_{nm}_deg"] for nm in names]) - nominal
    assert got.shape == out.shape
    scale = np.abs(out).max(axis=0)
    assert scale[2:].min() > 1e-3  # the SARA joints move (deg)
    np.testing.assert_allclose(got, out, rtol=0, atol=1e-9 * scale.max() + 1e-10)


def test_hold_zeta_limit_equals_the_upward_scan_of_the_rule():
    # the bisection with probes and verification against the scan of StiffPD's rule
    # (0.01 steps upward until one configuration is unstable), on four configurations
    inst = Instruments(fir_order=10)
    cfgs = [(-15.0, 45.0, 90.0), (-15.0, 0.0, 0.0), (60.0, -45.0, -90.0), (60.0, 135.0, 45.0)]
    plants = [dg.discrete_plant(*c, inst=inst) for c in cfgs]
    holds = [(g.stiff_P, g.stiff_D) for g in (dg.deployment_gains("pped", *c) for c in cfgs)]
    m = experiments.HOLD_GAIN_MARGIN
    z0 = experiments.StiffPD().zeta

    def stable(zeta):
        return all(dg.spectral_radius(dg.discrete_loop_matrix(
            p, m * P, m * D * zeta / z0, inst=inst)[0]) < 1.0 + 1e-9
            for p, (P, D) in zip(plants, holds))

    i = 0
    while i < 100 and stable((i + 1) * rf.ZETA_STEP):
        i += 1
    # a bad order: the least critical configuration first (the verification must catch it)
    zeta, capped = rf.hold_zeta_limit(plants, holds, inst, np.array([3, 1, 2, 0]))
    assert not capped and i < 100
    assert zeta == pytest.approx(i * rf.ZETA_STEP, abs=1e-12)
