"""Tests of mmlib.fitting (eq. 2.5 fits, DFT estimates, CRLB), the impact tables and CLI.

Ground truth is synthetic: decaying sinusoids with known parameters in seeded
white Gaussian noise, sampled like the impact records (100 Hz, 10 s).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from mmlib import fitting, paths
from mmlib.fitting import (DecayingSinusoids, crlb, dft_peaks, fit_decaying_sinusoid,
                           fit_decaying_sinusoids, zeta_from)
from mmlib.testing import assert_abs_close, assert_rel_close

FS, T = 100.0, 10.0
FREQ = np.array([0.53, 2.79])
ZETA = np.array([0.007, 0.0033])
AMP = np.array([15.0, 30.0])
PHASE = np.array([0.3, -1.0])


def _t():
    return np.arange(0.0, T, 1.0 / FS)


def _truth(freq=FREQ, zeta=ZETA, amp=AMP, phase=PHASE):
    w = 2 * np.pi * np.asarray(freq)
    k = np.asarray(zeta) * w / np.sqrt(1 - np.asarray(zeta) ** 2)
    return DecayingSinusoids.from_modes(amp, k, freq, phase)


def _record(seed, sigma, **kw):
    model, theta = _truth(**kw)
    t = _t()
    g = model(t, theta)
    return t, g + sigma * np.random.default_rng(seed).standard_normal(t.size), theta


# -- model ----------------------------------------------------------------------
def test_model_and_jacobian_against_finite_differences():
    model, theta = _truth()
    t = _t()
    J = model.jacobian(t, theta)
    h = 1e-6
    for j in range(theta.size):
        d = np.zeros_like(theta)
        d[j] = h
        fd = (model(t, theta + d) - model(t, theta - d)) / (2 * h)
        assert_abs_close(J[:, j], fd, 1e-5 * max(1.0, np.abs(fd).max()),
                         f"dg/d{model.param_names[j]}")
    assert model.param_names == ["A1", "k1", "omega1", "phi1", "A2", "k2", "omega2", "phi2"]
    with pytest.raises(ValueError, match="8 entries"):
        model(t, theta[:-1])


def test_zeta_from_pole():
    w = 2 * np.pi * 3.0
    assert_rel_close(zeta_from(0.1 * w / np.sqrt(0.99), w), 0.1, 1e-12, "zeta")


# -- DFT initial estimates ---------------------------------------------------------
def test_dft_peaks_interpolate_far_below_the_bin_spacing():
    t, y, theta = _record(0, 0.5)
    pk = dft_peaks(t, y, 2)
    # bin spacing 1/T = 0.1 Hz (19 % of the first frequency); interpolation: < 0.002 Hz
    assert_abs_close(pk.freq_hz, FREQ, 0.002, "DFT peak frequencies")
    assert np.all(pk.decay_per_s > 0.1 * (ZETA * 2 * np.pi * FREQ).min())
    assert_rel_close(pk.decay_per_s, theta[[1, 5]], 0.6, "DFT decay estimates (rough start)")


def test_dft_peaks_reject_side_lobes():
    model, theta = _truth()
    t = _t()
    with pytest.raises(ValueError, match="no decaying peaks: only 2"):
        dft_peaks(t, model(t, theta), 3)  # noise free: only side lobes beyond two modes


# -- fits recover the truth -----------------------------------------------------
def test_noise_free_two_mode_fit_is_exact():
    model, theta = _truth()
    t = _t()
    f = fit_decaying_sinusoids(t, model(t, theta))
    assert_rel_close(f.params, theta, 1e-8, "eq. 2.5 parameters, noise free")
    assert_rel_close(f.zeta, ZETA, 1e-8, "damping ratios")
    assert f.r2 == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noisy_two_mode_fit_within_a_few_crlb(seed):
    sigma = 2.0  # 2 microstrain, SNR about 20 dB
    t, y, theta = _record(seed, sigma)
    f = fit_decaying_sinusoids(t, y, 2)
    b = crlb(t, theta, sigma)
    # each estimate within 4 bound standard deviations of the truth
    assert_abs_close(f.freq_hz, FREQ, 4 * b.freq_hz_std, "fitted frequencies")
    assert_abs_close(f.decay_per_s, theta[[1, 5]], 4 * b.decay_std, "fitted decay rates")
    assert_abs_close(f.zeta, ZETA, 4 * b.zeta_std, "fitted damping ratios")
    # standard errors from the Jacobian agree with the bound at the true sigma
    assert_rel_close(f.freq_stderr_hz, b.freq_hz_std, 0.15, "stderr of f vs CRLB")
    assert_rel_close(f.decay_stderr_per_s, b.decay_std, 0.15, "stderr of k vs CRLB")
    assert_rel_close(f.sigma, sigma, 0.1, "residual standard deviation")
    assert 0.95 < f.r2 < 1.0
    assert_abs_close(f.predict(t), y, 5 * sigma, "prediction")


def test_monte_carlo_spread_close_to_crlb():
    sigma = 2.0
    est = np.array([fit_decaying_sinusoids(*_record(100 + i, sigma)[:2]).params[[2, 6]]
                    for i in range(40)])
    b = crlb(_t(), _truth()[1], sigma)
    ratio = est.std(axis=0, ddof=1) / (2 * np.pi) / b.freq_hz_std
    assert np.all(ratio < 1.5), ratio  # least squares is near-efficient at SNR >= 20 dB
    assert np.all(ratio > 0.6), ratio  # and not suspiciously below the bound


def test_one_mode_form():
    t, y, theta = _record(7, 0.2, freq=[1.3], zeta=[0.02], amp=[5.0], phase=[2.0])
    f = fit_decaying_sinusoid(t, y)
    b = crlb(t, theta, 0.2)
    assert f.n_modes == 1
    assert_abs_close(f.freq_hz, [1.3], 4 * b.freq_hz_std, "one-mode frequency")
    assert_abs_close(f.zeta, [0.02], 4 * b.zeta_std, "one-mode damping ratio")
    assert_abs_close(f.amplitude, [5.0], 4 * b.std[0], "one-mode amplitude")


def test_three_mode_form_with_offset():
    model, theta = _truth(freq=[0.45, 2.6, 8.1], zeta=[0.006, 0.004, 0.01],
                          amp=[20.0, 30.0, 5.0], phase=[0.1, 1.0, -2.0])
    t = _t()
    y = model(t, theta) + 1.5 + 0.3 * np.random.default_rng(8).standard_normal(t.size)
    f = fit_decaying_sinusoids(t, y, 3, offset=True)
    b = crlb(t, np.append(theta, 1.5), 0.3, offset=True)
    assert_abs_close(f.freq_hz, [0.45, 2.6, 8.1], 4 * b.freq_hz_std, "three-mode frequencies")
    assert_abs_close(f.offset, 1.5, 4 * b.std[-1], "offset")


def test_fit_window_keeps_the_time_origin():
    t, y, theta = _record(9, 0.5)
    f = fit_decaying_sinusoids(t, y, t_start=0.02)
    assert f.t_start == pytest.approx(0.02)
    assert f.n == 998
    b = crlb(t, theta, 0.5)
    assert_abs_close(f.phase, PHASE, 5 * b.std[[3, 7]], "phases referred to t = 0")


# -- CRLB -------------------------------------------------------------------------
def test_crlb_matches_the_classical_frequency_bound():
    """Undamped single sinusoid: var(f) >= 12 / ((2 pi)^2 eta N (N^2 - 1)) fs^2 (Kay 1993)."""
    t = _t()
    A, sigma = 3.0, 0.5
    b = crlb(t, [A, 0.0, 2 * np.pi * 2.0, 0.0], sigma)
    N, eta = t.size, A ** 2 / (2 * sigma ** 2)
    ref = np.sqrt(12 / ((2 * np.pi) ** 2 * eta * N * (N ** 2 - 1))) * FS
    assert_rel_close(b.freq_hz_std[0], ref, 0.01, "CRLB of f vs Kay eq. 3.41")
    with pytest.raises(ValueError, match="sigma"):
        crlb(t, [A, 0.0, 1.0, 0.0], 0.0)


# -- refusals -----------------------------------------------------------------------
def test_refuses_short_record():
    t, y, _ = _record(10, 0.5)
    with pytest.raises(ValueError, match="too short"):
        fit_decaying_sinusoids(t[:20], y[:20])
    with pytest.raises(ValueError, match=r"too short: 1\.\d+ cycles"):
        fit_decaying_sinusoids(t[:300], y[:300])  # 3 s: 1.6 cycles of 0.53 Hz


def test_refuses_clipped_record():
    t, y, _ = _record(11, 0.5)
    with pytest.raises(ValueError, match="clipped"):
        fit_decaying_sinusoids(t, np.clip(y, -30.0, 30.0))


def test_refuses_non_finite_and_bad_time():
    t, y, _ = _record(12, 0.5)
    y[5] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        fit_decaying_sinusoids(t, y)
    with pytest.raises(ValueError, match="same length"):
        fit_decaying_sinusoids(t, y[:-1])
    y[5] = 0.0
    with pytest.raises(ValueError, match="strictly increasing"):
        fit_decaying_sinusoids(t[::-1], y)
    with pytest.raises(ValueError, match="uniformly sampled"):
        fit_decaying_sinusoids(np.concatenate([t[:500], t[500:] + 0.005]), y)


def test_refuses_records_without_decaying_peaks():
    t = _t()
    rng = np.random.default_rng(13)
    with pytest.raises(ValueError, match="no decaying peaks"):
        fit_decaying_sinusoids(t, rng.standard_normal(t.size))  # noise only
    with pytest.raises(ValueError, match="no decaying peaks"):
        fit_decaying_sinusoids(t, np.zeros_like(t))
    grow, th = DecayingSinusoids.from_modes([1.0], [-0.2], [1.0], [0.0])
    with pytest.raises(ValueError, match="no decaying peaks: mode at 1 Hz grows"):
        fit_decaying_sinusoid(t, grow(t, th) + 0.05 * rng.standard_normal(t.size))
    with pytest.raises(ValueError, match="no decaying|ran away"):
        fit_decaying_sinusoid(t, 10 * np.exp(-t) + 0.1 * rng.standard_normal(t.size))


# -- the impact records: Table 2.5, claims, CLI ------------------------------------
def test_table_2_5_from_the_records():
    from mmlib import thesis
    from mmlib.results import ch2

    tab = ch2.table_2_5()
    assert list(tab.columns[:7]) == ["config", "gauge", "mode1_hz", "mode2_hz", "zeta1",
                                     "zeta2", "r2"]
    assert len(tab) == 20 and set(tab.gauge) == {"S1", "S2", "S3", "S4", "avg"}
    for cfg, (f1, f2) in thesis.TABLE_2_5_AVG_HZ.items():
        sub = tab[tab.config == cfg]
        avg = sub[sub.gauge == "avg"].iloc[0]
        assert_rel_close(avg.mode1_hz, sub[sub.gauge != "avg"].mode1_hz.mean(), 1e-12, "avg")
        # synthetic records from a truth model calibrated to these printed values (largest
        # residual 0.79 %, notebook T), each printed to 0.01 Hz: 1 % plus the rounding
        for fit, printed in ((avg.mode1_hz, f1), (avg.mode2_hz, f2)):
            assert abs(fit - printed) <= 0.01 * printed + 0.005, f"Table 2.5 {cfg} avg"
    assert (tab.zeta1 < 0.06).all() and (tab.zeta2 < 0.01).all()
    assert (tab.r2 > 0.95).all()
    meas = ch2.measured_frequencies()
    assert list(meas.index) == ["I", "II", "III", "IV"]
    claims = ch2.table_2_5_claims()
    assert {"claim", "source", "unit", "thesis", "reproduced", "rel_diff", "verdict",
            "note", "claim_key"} == set(claims[0])
    assert {c["claim_key"] for c in claims if c["source"] == "Table 2.5"} == {"Table 2.5"}


def test_cli_fit_impact_json_and_plot(tmp_path, capsys):
    from mmlib.cli import main

    rec = str(paths.DATA_RAW / "impact" / "impact_IV")
    assert main(["fit-impact", rec, rec + ".csv.gz", "--json", "--gauges", "S3", "--modes", "2",
                 "--start", "pulse"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 2
    assert {"record", "gauge", "channel", "unit", "quantity", "mode1_hz", "mode2_hz", "zeta1",
            "zeta2", "offset", "offset_unit", "r2", "flag", "ok", "start_s", "start_rule",
            "modes", "pencil_freq_hz", "close_modes"} <= set(rows[0])
    assert rows[0]["record"] == "impact_IV" and rows[0]["gauge"] == "S3"
    assert rows[0]["flag"] == "ok" and rows[0]["start_s"] == pytest.approx(0.015)
    # the JSON's numbers are the library's (Table 2.5's reading: two modes from the pulse end)
    from mmlib.impact import fit_impact_record
    (s3,) = fit_impact_record(rec, ["S3"], start="pulse")
    assert rows[0]["mode2_hz"] == pytest.approx(float(s3.fit.freq_hz[1]), rel=1e-9)
    out = tmp_path / "fig29.png"
    assert main(["fit-impact", rec + ".json", "--plot", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "impact_IV  S4" in text and "zeta2" in text
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_fit_impact_errors(tmp_path, capsys):
    from mmlib.cli import main

    assert main(["fit-impact", str(tmp_path / "missing")]) == 1
    assert "file not found" in capsys.readouterr().err
    rec = str(paths.DATA_RAW / "impact" / "impact_IV")
    assert main(["fit-impact", rec, "--modes", "3"]) == 1  # no third peak 20 dB above noise
    assert "channel S1_microstrain: no decaying peaks" in capsys.readouterr().err
    assert main(["fit-impact", rec, rec, "--plot", "--out", str(tmp_path / "a.png")]) == 2


def test_module_constants():
    assert fitting.MIN_PEAK_DB == 20.0 and fitting.PAD_FACTOR >= 8
