"""Tests of the virtual test bed (mmlib.testbed) and of the committed records."""

from __future__ import annotations

import gzip
import json
import re
import shutil
import subprocess

from dataclasses import replace

import numpy as np
import pytest

from mmlib.closedloop import discrete_verdict
from mmlib import models
from mmlib.models import laura_sara
from mmlib.paths import DATA_RAW
from mmlib.thesis import IMPACT_CONFIGS, TABLE_2_5_AVG_HZ
from mmlib.testbed import calibrate, campaign, experiments, records
from mmlib.testbed import truth as truth_module
from mmlib.testbed.truth import CALIBRATED, TruthParameters, truth_frequencies, truth_model


# -- truth model ----------------------------------------------------------------
@pytest.mark.parametrize("sara", ["full", "locked"])
@pytest.mark.parametrize("angles", [(0, 0, 0, 0), (45, 180, -30, 20), (-15, -45, -90, 0)])
@pytest.mark.parametrize("joints", ["compliant", "rigid"])
def test_additions_off_equal_design_model(sara, angles, joints, monkeypatch):
    # both models build the chain of Figure 2.6 with models.laura_sara_frames (the
    # design model never imports the test bed); with the truth model's additions
    # off and the LAURA gains as springs, M and K are the same to the last bit
    calls, shared = [], models.laura_sara_frames

    def spy(*args, **kw):
        calls.append(kw)
        return shared(*args, **kw)

    monkeypatch.setattr(models, "laura_sara_frames", spy)
    monkeypatch.setattr(truth_module, "laura_sara_frames", spy)
    p = models.LauraSaraParameters()
    design = laura_sara(*angles, sara=sara, joints=joints)
    plant = truth_model(*angles, sara=sara, params=TruthParameters.design_equivalent())
    monkeypatch.undo()
    assert len(calls) == 2
    assert calls[0]["P"] == ((p.shoulder.P_compliant, p.elbow.P_compliant)
                             if joints == "compliant" else (p.P_rigid, p.P_rigid))
    assert calls[1]["P"] == (0.0, 0.0) and calls[1]["link"] is not None
    assert plant.names == design.names
    gains = dict(zip(("L1", "L2"), calls[0]["P"]))
    np.testing.assert_array_equal(plant.stiffness_with_gains(gains), design.K)
    np.testing.assert_array_equal(plant.M, design.M)
    np.testing.assert_array_equal(plant.F_elbow, design.frames["L2i"].T[:2].T)
    np.testing.assert_array_equal(plant.base, design.frames["S0"].T)
    assert np.all(plant.C == 0)


def test_truth_model_is_richer():
    plant = truth_model(-15, 45, -90)
    # 8 elements per link: 7 interior nodes x 3 coordinates each, plus 2 couplers
    assert plant.n == 13 + 2 * 21 + 2
    assert np.all(np.linalg.eigvalsh(plant.C) > -1e-9)


def test_calibrated_frequencies_close_to_table_2_5():
    f = calibrate.frequency_table()
    meas = calibrate.MEASURED_HZ
    design = calibrate.frequency_table(TruthParameters.design_equivalent())
    r = f / meas - 1
    # within 1.1 % of every average, against 6-10 % for the design model: the adopted
    # link-root calibration's largest residual is 1.07 % (II mode 1, 0.0054 Hz), about the
    # +-1.0-1.2 % that the printing to 0.01 Hz alone allows on the first modes
    assert np.abs(r).max() < 0.011
    assert np.abs(design / meas - 1).min() > 0.05
    # and the truth model is closer than the design model everywhere
    assert np.all(np.abs(r) < np.abs(design / meas - 1))


def test_rounding_intervals_contain_the_printed_averages():
    lo, hi = calibrate.rounding_intervals()
    meas = calibrate.MEASURED_HZ
    assert np.all((lo <= meas) & (meas <= hi))
    assert np.all(hi - lo <= 0.01 + 1e-12)
    # IV mode 1: gauges 0.53, 0.53, 0.52, 0.52 and avg 0.52 -> 0.520-0.525 Hz
    assert (lo[3, 0], hi[3, 0]) == pytest.approx((0.520, 0.525))


def test_lateral_offset_acts_at_second_order_when_the_elbow_is_straight():
    # mirror symmetry of configurations I and II: +d and -d give the same
    # frequencies; with the elbow bent (III, IV) they differ at first order
    tp = TruthParameters.calibrated()
    f = {d: calibrate.frequency_table(replace(tp, sara0_cg_lateral=d)) for d in (-0.03, 0.03)}
    np.testing.assert_allclose(f[-0.03][:2], f[0.03][:2], rtol=1e-6)  # sin(180 deg) round-off
    assert np.all(np.abs(f[-0.03][2:] / f[0.03][2:] - 1) > 2e-3)
    # and the mirrored bend with the mirrored offset is the same system
    for c in ("III", "IV"):
        tL2, tS1 = IMPACT_CONFIGS[c]
        a = truth_frequencies((tL2, tS1), params=replace(tp, sara0_cg_lateral=0.03))
        b = truth_frequencies((-tL2, tS1), params=replace(tp, sara0_cg_lateral=-0.03))
        np.testing.assert_allclose(a, b, rtol=1e-6)


@pytest.fixture(scope="module")
def fits():
    from mmlib.testbed import budget

    return budget.calibration_alternatives()  # fit_alternatives(TruthParameters()), computed once


def test_offsets_are_needed_and_couplers_alone_fall_short(fits):
    # the first calibration (two couplers) could not reach 1 %; neither can
    # one SARA correction alone; both together can, within their bounds
    assert fits["distal couplers"].max_abs > 0.015
    assert fits["all four couplers"].max_abs > 0.015
    assert fits["distal couplers + SARA arm shift"].max_abs > 0.012
    assert fits["distal couplers + SARA base lateral"].max_abs > 0.012
    best = fits[calibrate.PREVIOUS_ADOPTED]  # the distal calibration of test beds 1.1-1.3
    assert calibrate.ALTERNATIVES[calibrate.PREVIOUS_ADOPTED] == calibrate.FITTED_DISTAL
    assert best.max_abs < 0.01
    for k, (lo, hi) in calibrate.OFFSET_BOUNDS.items():
        assert lo < best.values[k] < hi, k  # not at a bound


@pytest.fixture(scope="module")
def adopted_refit():
    from mmlib.testbed import budget

    return budget.adopted_refit()  # calibrate.fit_member(ADOPTED), about 4 s, computed once


def test_calibration_reproduces_stored_values(adopted_refit):
    # the objective is flat along some directions, so a re-fit (another machine, another
    # BLAS kernel) may stop elsewhere in the valley: it must reach the stored calibration's
    # objective, the same Table 2.5 residuals within RESIDUAL_TOLERANCE (measured: 1.6e-4
    # on an AMD EPYC re-fit of test bed 1.3's calibration), and parameters within their
    # identifiability band
    assert calibrate.FAMILY[calibrate.ADOPTED].fields == calibrate.FITTED
    fit = adopted_refit.fit
    assert adopted_refit.plausible
    stored = calibrate.stored_fit()
    assert set(stored.values) == set(calibrate.FITTED)
    for f in calibrate.COUPLERS:  # the distal couplers are rigid in the adopted calibration
        assert (f in calibrate.FITTED) == np.isfinite(CALIBRATED[f]), f
    # the optimum's rms: second order in the move along the valley (measured 5e-7)
    assert fit.rms == pytest.approx(stored.rms, abs=1e-5)
    assert fit.max_abs == pytest.approx(stored.max_abs, abs=calibrate.RESIDUAL_TOLERANCE)
    np.testing.assert_allclose(fit.residuals, stored.residuals, rtol=0,
                               atol=calibrate.RESIDUAL_TOLERANCE)
    band = calibrate.identifiability_band(stored)
    for k, move in calibrate.parameter_moves(fit.values).items():
        assert abs(move) <= band[k], (k, move, band[k])
    c = calibrate.fit_air_bearing_drag(TruthParameters.calibrated())
    assert c == pytest.approx(CALIBRATED["c_air_bearing"], rel=1e-4)


def test_identifiability_band_is_where_the_residuals_do_not_tell():
    # at the edge of a parameter's band (the others following the valley) the residual
    # vector has moved by eps; the same move of that parameter alone moves it by more
    stored = calibrate.stored_fit()
    band, moves = calibrate.identifiability_band(stored, directions=True)
    tp = TruthParameters.calibrated()

    def moved(changes):
        vals = {k: (CALIBRATED[k] * np.exp(d) if k not in calibrate.OFFSET_BOUNDS
                    else CALIBRATED[k] + d) for k, d in changes.items()}
        r = calibrate.stored_fit(replace(tp, **vals)).residuals
        return np.linalg.norm(r - stored.residuals)

    eps = calibrate.RESIDUAL_TOLERANCE
    for k, b in band.items():
        assert moves[k][k] == pytest.approx(b, rel=1e-9)
        assert moved(moves[k]) == pytest.approx(eps, rel=0.05), k  # linearisation error
        assert moved({k: b}) >= 0.95 * eps, k


def test_fit_rejects_unknown_fields():
    with pytest.raises(ValueError, match="k_lock_sara"):
        calibrate.fit_table_2_5(which=("k_lock_sara",))


def test_structural_damping_consistent_with_thesis():
    k1 = []
    for a in IMPACT_CONFIGS.values():
        kappa, z1, z2 = calibrate.kappa_locked(a)
        assert z1 < 0.06 and z2 < 0.01  # §2.4.2
        k1.append(kappa)
    assert np.mean(k1) == pytest.approx(calibrate.KAPPA_STRUCTURAL, rel=1e-3)  # §6.2


def test_bad_parameters_name_the_field():
    with pytest.raises(ValueError, match="n_elements"):
        TruthParameters(n_elements=0)
    with pytest.raises(ValueError, match="gauge_positions"):
        TruthParameters(gauge_positions=(0.1, 0.4, 0.1, 0.7))


# -- simulation ---------------------------------------------------------------
def test_batch_does_not_change_a_record(monkeypatch):
    monkeypatch.setattr(experiments, "DEPLOYMENT_END_S", -4.0)
    specs = [s for s in campaign.all_specs() if s.kind == "deployment"][:3]
    together = experiments.simulate(specs)
    alone = experiments.simulate([specs[1]])
    np.testing.assert_array_equal(together[1].data.to_numpy(), alone[0].data.to_numpy())


def test_impact_record_shows_the_two_modes():
    rec = experiments.simulate([s for s in experiments.impact_specs() if s.config == "IV"])[0]
    x = rec.data["S3_microstrain"].to_numpy()
    f = np.fft.rfftfreq(x.size, 0.01)
    X = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    lo = f[(f > 0.2) & (f < 1.5)][np.argmax(X[(f > 0.2) & (f < 1.5)])]
    hi = f[(f > 1.5) & (f < 5)][np.argmax(X[(f > 1.5) & (f < 5)])]
    assert lo == pytest.approx(TABLE_2_5_AVG_HZ["IV"][0], abs=0.1)
    assert hi == pytest.approx(TABLE_2_5_AVG_HZ["IV"][1], abs=0.1)


# -- committed records ----------------------------------------------------------
needs_records = pytest.mark.skipif(not (DATA_RAW / records.MANIFEST).exists(),
                                   reason="no committed records")


@needs_records
def test_manifest_matches_committed_records():
    assert records.check_manifest(DATA_RAW) == []


@needs_records
@pytest.mark.skipif(shutil.which("sha256sum") is None, reason="sha256sum not installed")
def test_manifest_is_sha256sum_format():
    out = subprocess.run(["sha256sum", "--quiet", "-c", records.MANIFEST], cwd=DATA_RAW,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


@needs_records
def test_records_small_enough():
    # 476 records of about 100 kB: the §6.1 grid (258) and §6.2.1's other P-PED series
    # (218, test bed 1.4); the bound keeps an accidental finer grid or longer record out
    total = sum(p.stat().st_size for p in DATA_RAW.rglob("*") if p.is_file())
    assert total < 55e6


@needs_records
@pytest.mark.parametrize("rid", ["impact_IV", "deploy_L2+060_im_S1-045_S2-090"])
def test_regenerating_one_record_agrees_with_the_committed_one(rid, capsys):
    # through the command line, in this process (make's single-threaded BLAS). Bytes are
    # equal only on a machine whose BLAS kernel rounds as the one that wrote the records
    # did; elsewhere the record must agree within the measured tolerances
    # (mmlib.testbed.compare), and the JSON must say what the text says
    from mmlib.cli import main

    code = main(["testbed", "--only", rid, "--jobs", "1", "--json"])
    out = capsys.readouterr()
    assert code == 0, out.out[-2000:] + out.err[-2000:]
    rep = json.loads(out.out)
    assert rep["ok"] and rep["problems"] == []
    (r,) = rep["records"]
    assert r["record"] == rid and r["status"] in ("identical", "within tolerance")
    line = f"{rid}: identical" if r["status"] == "identical" else f"{rid}: equal within tolerance"
    assert line in out.err  # the per-record lines go to stderr with --json
    assert "regenerated records agree with the committed ones" in rep["summary"]


@needs_records
def test_read_record_and_schema():
    data, meta = records.read_record(DATA_RAW / "impact" / "impact_IV.csv.gz")
    assert meta["provenance"] == "synthetic"
    assert meta["sampling_rate_hz"] == 100.0
    assert len(data) == 1000 and data["time_s"].iloc[-1] == pytest.approx(9.99)
    assert list(data.columns)[:5] == ["time_s"] + [f"S{i}_microstrain" for i in range(1, 5)]
    assert all(re.fullmatch(r"[A-Za-z0-9]+(_[A-Za-z0-9]+)*_(s|microstrain|deg|Nm)", c)
               for c in data.columns)
    data, meta = records.read_record(DATA_RAW / "deployment"
                                     / "deploy_L2-015_pped_S1+045_S2-090.json")
    assert data["time_s"].iloc[0] == pytest.approx(-5.0)
    assert meta["configuration"]["method"] == "pped"
    assert np.asarray(meta["controller"]["damping"]["P_Nm_per_rad"]).shape == (3, 3)


@needs_records
def test_corrupted_or_truncated_record_detected(tmp_path):
    rel = "impact/impact_II.csv.gz"
    (tmp_path / "impact").mkdir()
    shutil.copy(DATA_RAW / rel, tmp_path / rel)
    shutil.copy(DATA_RAW / "impact" / "impact_II.json", tmp_path / "impact" / "impact_II.json")
    man = DATA_RAW / records.MANIFEST
    only = {rel, "impact/impact_II.json"}
    assert records.check_manifest(tmp_path, man, only=only) == []
    raw = bytearray((tmp_path / rel).read_bytes())
    raw[len(raw) // 2] ^= 0x01
    (tmp_path / rel).write_bytes(bytes(raw))
    assert any("checksum" in p for p in records.check_manifest(tmp_path, man, only=only))
    (tmp_path / rel).write_bytes((DATA_RAW / rel).read_bytes()[:-100])
    assert any("checksum" in p for p in records.check_manifest(tmp_path, man, only=only))
    with pytest.raises(records.RecordError, match="impact_II.csv.gz"):
        records.read_record(tmp_path / rel)


@needs_records
def test_bad_sidecar_names_file_and_field(tmp_path):
    (tmp_path / "impact").mkdir()
    shutil.copy(DATA_RAW / "impact" / "impact_I.csv.gz", tmp_path / "impact")
    meta = json.loads((DATA_RAW / "impact" / "impact_I.json").read_text())
    del meta["gauge_positions"]
    (tmp_path / "impact" / "impact_I.json").write_text(json.dumps(meta))
    with pytest.raises(records.RecordError, match=r"impact_I\.json.*gauge_positions"):
        records.read_record(tmp_path / "impact" / "impact_I.csv.gz")


def test_gzip_output_is_deterministic():
    import pandas as pd

    df = pd.DataFrame({"time_s": [0.0, 0.01], "S1_microstrain": [1.234, -0.001]})
    a = records._csv_bytes(df)
    assert a == records._csv_bytes(df)
    assert gzip.decompress(a).decode() == "time_s,S1_microstrain\n0.00,1.23\n0.01,0.00\n"


# -- the two-gauge strain-energy reconstruction (notebook 06) against the truth ----------------
def test_gauge_energy_exact_for_one_element_links():
    # With one beam element per link the curvature is linear along the link, which is what the
    # two-gauge reconstruction assumes: it must return the links' strain energy (up to their
    # small axial share, which the gauges do not see).
    tp = TruthParameters.calibrated(n_elements=1)
    c = experiments.strain_energy_check(60.0, -45.0, -90.0, "im", params=tp, duration=10.0)
    r = c.ratio[c.t >= 1.0]
    assert np.all(np.abs(r - 1.0) < 1e-3)
    assert c.kappa_gauges == pytest.approx(c.kappa_truth, rel=1e-4)


def test_gauge_energy_close_on_the_truth_model():
    # The calibrated truth model has 8 elements per link: the reconstruction is an
    # approximation, but with one dominant mode the gauges see a fixed share of the energy,
    # so the fitted kappa barely moves (the claim notebook 06 relies on).
    c = experiments.strain_energy_check(60.0, -45.0, -90.0, "im", duration=10.0)
    r = c.ratio[c.t >= 1.0]
    assert np.median(np.abs(r - 1.0)) < 0.02
    assert c.kappa_gauges == pytest.approx(c.kappa_truth, rel=0.01)


# -- the campaign: §6.2.1's other experiments ----------------------------------------
def test_campaign_keeps_the_grid_seeds_and_unique_ids():
    specs = campaign.all_specs()
    ids = [s.record_id for s in specs]
    assert len(ids) == len(set(ids))
    base = experiments.impact_specs() + experiments.deployment_specs()
    # the grid records keep the seed index (position) they had before the new series
    assert [s.record_id for s in specs[:len(base)]] == [s.record_id for s in base]
    assert [s.index for s in specs] == list(range(len(specs)))
    assert {s.series for s in specs[len(base):]} == {"special", "full", "undecoupled"}
    assert all(s.method == "pped" for s in specs[len(base):])


def test_special_configurations_have_the_smallest_stiff_share():
    # the special points are chosen on the gain design alone; each has a smaller stiff
    # share than every 45 degree grid configuration of its LAURA angle
    from mmlib import recipes

    sp = campaign.special_configurations()
    assert len(sp) == 2 * campaign.N_SPECIAL
    for tL2 in experiments.TABLE_6_1:
        grid = [recipes.pped_stiff_share(recipes.laura_sara_gains("pped", tL2, a, b))
                for a in experiments.GRID_DEG for b in experiments.GRID_DEG]
        mine = [c[3] for c in sp if c[0] == tL2]
        assert max(mine) <= min(grid) + 1e-12


def test_pinned_special_configurations_follow_the_rule_up_to_ties():
    # the pinned choice is N_SPECIAL of the configurations the rule may pick on this
    # machine (the smallest shares, ties of 1e-9 included), and the ties are real: more
    # candidates than places at one angle at least
    rule = campaign.rule_special_configurations()
    extra = 0
    for tL2, (thr, cands) in rule.items():
        pinned = [(s1, s2) for a, s1, s2 in campaign.SPECIAL_CONFIGURATIONS if a == tL2]
        assert len(pinned) == campaign.N_SPECIAL
        assert set(pinned) <= {(s1, s2) for s1, s2, _ in cands}, tL2
        extra += len(cands) - campaign.N_SPECIAL
    assert extra > 0


def test_full_pped_records_sit_where_the_loop_is_marginal_not_stable():
    # eq. 3.24's P and D have rank 2 of 3: the discrete loop keeps an eigenvalue on the
    # unit circle, so the "stable" configurations of the full series are all marginal
    from mmlib.testbed import diagnostics as dg

    full = campaign.full_specs()
    assert 0 < len(full) < 128
    for s in full[::15]:
        g = dg.deployment_gains("pped", s.theta_L2, s.theta_S1, s.theta_S2, matrices="full")
        Ad, _ = dg.discrete_closed_loop(s.theta_L2, s.theta_S1, s.theta_S2, g.P, g.D)
        rho = dg.spectral_radius(Ad)
        assert 1.0 - 1e-9 < rho and discrete_verdict(rho) == "marginal"


@needs_records
def test_other_series_sidecars_say_what_they_are():
    for rid, series, diagonal, decoupled in (
            ("deploy_L2-015_pped-special_S1+015_S2-015", "special", True, True),
            (campaign.full_specs()[0].record_id, "full", False, True),
            ("deploy_L2+060_pped-undecoupled_S1+045_S2-090", "undecoupled", True, False)):
        _, meta = records.read_record(DATA_RAW / "deployment" / f"{rid}.csv.gz")
        assert meta["configuration"]["series"] == series
        d = meta["controller"]["damping"]
        assert (d["diagonal"], d["decoupled"]) == (diagonal, decoupled)
        P = np.asarray(d["P_Nm_per_rad"])
        assert np.count_nonzero(P - np.diag(np.diag(P))) == (0 if diagonal else 6)
