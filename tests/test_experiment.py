"""Experimental kappa from deployment records (mmlib.experiment) and ``python -m mmlib kappa``.

(b) compares the records with the truth model of the test bed; the analysis modules
themselves must not import the test bed, which (d) checks.
"""

import gzip
import json
import shutil

import numpy as np
import pytest

from mmlib import paths
from mmlib.cli import main
from mmlib.data import read_record
from mmlib.experiment import experiment_kappa, record_strain_energy
from mmlib.experiment import KAPPA_WINDOW

DEPLOY = paths.DATA_RAW / "deployment"
REC0 = "deploy_L2+060_im_S1+000_S2+000"
#: Table 2.1 SARA maximum torques (Nm): shoulder, elbow, wrist.
SARA_LIMITS = np.array([1.36, 0.85, 0.85])


@pytest.fixture(scope="module")
def rec0():
    return read_record(DEPLOY / REC0)


# -- (a) strain energy ----------------------------------------------------------
def test_record_strain_energy_hand_calculation(rec0):
    # LAURA links (Table 2.2 / §2.3.1): aluminium bar 50 x 6.35 mm, E = 70.05 GPa, L = 0.5 m
    E, b, h, L = 70.05e9, 0.050, 0.00635, 0.5
    EI = E * b * h**3 / 12.0
    c = h / 2.0
    V = record_strain_energy(rec0)
    assert V.shape == rec0.t.shape and np.all(V >= -1e-12 * V.max())
    gp = rec0.meta["gauge_positions"]
    assert {g: (gp[g]["link"], gp[g]["position_m"]) for g in gp} == {
        "S1": ("link1", 0.1), "S2": ("link1", 0.4), "S3": ("link2", 0.1), "S4": ("link2", 0.4)}
    assert {lk["name"]: (lk["flexible_length_m"], lk["EI_Nm2"])
            for lk in rec0.meta["links"]} == {n: (L, pytest.approx(EI)) for n in ("link1", "link2")}
    assert gp["S1"]["half_thickness_m"] == pytest.approx(c)
    i = int(np.argmin(np.abs(rec0.t - 0.5)))  # a sample with the links well deflected
    total = 0.0
    for g1, g2 in (("S1", "S2"), ("S3", "S4")):
        x1, x2 = gp[g1]["position_m"], gp[g2]["position_m"]
        # eps = -c * curvature; one Euler-Bernoulli element: curvature linear along the link
        k1 = -rec0.channel(g1)[i] * 1e-6 / c
        k2 = -rec0.channel(g2)[i] * 1e-6 / c
        kx = lambda x: k1 + (k2 - k1) * (x - x1) / (x2 - x1)
        # U = EI/2 int_0^L curvature^2 dx; Simpson's rule is exact for the quadratic integrand
        total += 0.5 * EI * L / 6.0 * (kx(0.0) ** 2 + 4 * kx(L / 2) ** 2 + kx(L) ** 2)
    assert total > 1e-6  # not a trivially zero sample
    assert V[i] == pytest.approx(total, rel=1e-10)


# -- (b) record kappa vs the truth model's closed-loop pole ------------------------
#: Records whose SARA torques stay below half of the Table 2.1 limits after the switch
#: (peak |tau|/limit 0.14, 0.28, 0.28), lightly to moderately damped: kappa 0.08 (IM), 0.06
#: (P-PED), 0.30 (IM).
LINEAR_RECORDS = ("deploy_L2+060_im_S1+090_S2-180", "deploy_L2+060_pped_S1+090_S2+135",
                  "deploy_L2+060_im_S1+090_S2+135")


def _truth_kappa(rec):
    """kappa of the first-mode pole of the truth model's continuous closed loop."""
    from mmlib.kappa import kappa_from_poles
    from mmlib.testbed.truth import truth_model

    cfg, ctl = rec.meta["configuration"], rec.meta["controller"]
    plant = truth_model(cfg["theta_L2_deg"], cfg["theta_S1_deg"], cfg["theta_S2_deg"],
                        cfg["theta_S3_deg"], sara="full")
    assert ctl["sara_joints"] == ["S1", "S2", "S3"]
    PL = ctl["laura_P_Nm_per_rad"]
    # Structural stiffness as in the design model: links, couplers, harmonic drives and the
    # LAURA position gains (which hold LAURA; the design model has them in K).  The SARA
    # joints have zero rows, so kappa_from_poles takes every other coordinate as elastic and
    # its "first mode" is the first mode with SARA locked (§3.4.1).
    K = plant.stiffness_with_gains({"L1": PL[0], "L2": PL[1]})
    P = np.array(ctl["damping"]["P_Nm_per_rad"])   # damping gains after t = 0 (wrist: stiff PD)
    D = np.array(ctl["damping"]["D_Nm_s_per_rad"])
    BS = plant.B[:, [plant.actuators.index(j) for j in ctl["sara_joints"]]]
    ES = plant.E[[plant.encoders.index(j) for j in ctl["sara_joints"]]]
    Kc = K + BS @ P @ ES                # tau_S = -P theta_S - D theta_S'
    Cc = plant.C + BS @ D @ ES          # with the truth model's passive damping
    n = plant.n
    Minv = np.linalg.inv(plant.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kc, -Minv @ Cc]])
    return kappa_from_poles(A, plant.M, K, dominant="first_mode")


@pytest.mark.parametrize("name", LINEAR_RECORDS)
def test_record_kappa_matches_truth_closed_loop(name):
    rec = read_record(DEPLOY / name)
    after = rec.t > 0
    tau = np.column_stack([rec.channel(f"tau_S{i}_Nm")[after] for i in (1, 2, 3)])
    assert np.all(np.abs(tau).max(axis=0) < 0.5 * SARA_LIMITS), "not well inside the limits"
    r = experiment_kappa(rec, KAPPA_WINDOW)
    assert r.flag == "ok"
    pk = _truth_kappa(rec)
    assert pk.freq_hz == pytest.approx(0.5, abs=0.1)  # the ~0.5 Hz first mode of §6.2
    # The fit's stderr is purely statistical (1e-5..1e-4 1/s, < 0.05 % of kappa) and is far
    # below the systematic differences between a recorded kappa and the continuous pole:
    #  * the discrete controller (4000 Hz, zero-order hold, backward difference, FIR(50)
    #    rate filter = ~6.4 ms delay on the damping torque) moves the pole: the exact
    #    discrete closed loop gives kappa 0.0789 / 0.0608 / 0.3039 against the continuous
    #    0.0790 / 0.0610 / 0.3058 (-0.1 .. -0.6 %, growing with the active damping);
    #  * the window starts at t = 1 s, when the faster strain-carrying poles (2.4 Hz,
    #    kappa ~ 3 1/s) still hold a few % of V: the fit gives 0.2989 at t_start = 1 s,
    #    0.3037 at 3 s, 0.3040 at 5 s for the third record, converging to the discrete pole.
    # Hence the 3-sigma term never governs and the 5 % term is the defensible bound; it holds
    # for lightly and moderately damped records.  Heavily damped IM records (kappa > ~0.4)
    # fall 3-7 % low for the same two reasons, and near S2 = 0 (kappa ~ 0.8) the second
    # structural mode (2.4 Hz, kappa ~ 1) is as slow as the first and the single-decay fit
    # blends them (up to +20 %), so those are not used here.
    tol = max(3 * r.stderr, 0.05 * pk.kappa)
    assert abs(r.kappa - pk.kappa) <= tol, (name, r.kappa, r.stderr, pk.kappa)


# -- (c) the kappa subcommand ------------------------------------------------------
def _copy_record(name, dest):
    for suffix in (".json", ".csv.gz"):
        shutil.copy(DEPLOY / (name + suffix), dest / (name + suffix))
    return dest / name


def test_cli_kappa_json(capsys):
    assert main(["kappa", REC0, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out, list) and len(out) == 1
    row = out[0]
    assert set(row) == {"record", "kappa_per_s", "kappa_stderr", "r2", "freq_hz", "flag",
                        "reason", "links"}
    assert row["flag"] == "ok" and row["reason"] is None and row["links"] == "record"
    assert row["record"] == REC0
    r = experiment_kappa(read_record(DEPLOY / REC0), KAPPA_WINDOW)
    assert row["kappa_per_s"] == pytest.approx(r.kappa)
    assert row["kappa_stderr"] == pytest.approx(r.stderr)


def test_cli_kappa_text_and_t_start(capsys):
    assert main(["kappa", str(DEPLOY / (REC0 + ".csv.gz")), "--t-start", "2"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["record", "kappa_per_s", "stderr", "r2", "flag"]
    assert out[1].startswith(REC0)
    from dataclasses import replace

    r = experiment_kappa(read_record(DEPLOY / REC0), replace(KAPPA_WINDOW, t_start=2.0))
    assert float(out[1].split()[1]) == pytest.approx(r.kappa, abs=1e-4)


def test_cli_kappa_usage_errors(capsys):
    assert main(["kappa"]) == 2
    assert main(["kappa", REC0, "--t-start", "soon"]) == 2
    assert main(["kappa", REC0, "--t-start", "nan"]) == 2


def test_cli_kappa_nan_in_csv(tmp_path, capsys):
    base = _copy_record(REC0, tmp_path)
    csv = tmp_path / (REC0 + ".csv.gz")
    with gzip.open(csv, "rt") as fh:
        lines = fh.read().splitlines()
    cols = lines[0].split(",")
    j = cols.index("S3_microstrain")
    row = lines[700].split(",")
    row[j] = "nan"
    lines[700] = ",".join(row)
    with gzip.open(csv, "wt") as fh:
        fh.write("\n".join(lines) + "\n")
    # the corrupted copy fails, the good record is still processed
    assert main(["kappa", str(base), REC0, "--json"]) == 1
    cap = capsys.readouterr()
    assert "S3_microstrain" in cap.err and str(csv) in cap.err
    assert [r["record"] for r in json.loads(cap.out)] == [REC0]


def test_cli_kappa_wrong_sampling_rate(tmp_path, capsys):
    base = _copy_record(REC0, tmp_path)
    side = tmp_path / (REC0 + ".json")
    meta = json.loads(side.read_text())
    meta["sampling_rate_hz"] = 200.0
    side.write_text(json.dumps(meta))
    assert main(["kappa", str(side)]) == 1
    err = capsys.readouterr().err
    assert "sampling_rate_hz" in err and REC0 in err and str(base.parent) in err


def test_cli_kappa_missing_record(tmp_path, capsys):
    assert main(["kappa", str(tmp_path / "nope")]) == 1
    assert "nope.json" in capsys.readouterr().err


def test_kappa_table_reads_the_series_and_a_record_without_it_is_grid(tmp_path):
    from mmlib.experiment import kappa_table

    special = "deploy_L2-015_pped-special_S1+015_S2-015"
    _copy_record(special, tmp_path)
    plain = _copy_record(REC0, tmp_path)
    side = plain.with_suffix(".json")
    meta = json.loads(side.read_text())
    del meta["configuration"]["series"]  # a laboratory record that never heard of series
    side.write_text(json.dumps(meta))
    k = kappa_table([tmp_path / (special + ".json"), side], progress=False)
    assert list(k.series) == ["special", "grid"]
    assert list(k.method) == ["pped", "im"]
    only = kappa_table([tmp_path / (special + ".json"), side], series="grid", progress=False)
    assert list(only.record) == [REC0]


def test_kappa_table_of_several_windows_is_one_table_per_window(tmp_path):
    # several windows are fitted on each record as it is read: the rows of each window are
    # what a table of that window alone holds
    import pandas as pd

    from mmlib.experiment import KappaWindow, kappa_table

    recs = [_copy_record(REC0, tmp_path),
            _copy_record("deploy_L2-015_pped-special_S1+015_S2-015", tmp_path)]
    ws = [KappaWindow(t_start=0.5), KappaWindow(t_start=2.0)]
    both = kappa_table(recs, ws, progress=False)
    assert list(both.window_t_start_s) == [0.5, 2.0, 0.5, 2.0]
    for w in ws:
        one = kappa_table(recs, w, progress=False)
        got = both[both.window_t_start_s == w.t_start].drop(columns="window_t_start_s")
        pd.testing.assert_frame_equal(got.reset_index(drop=True), one)
    assert "window_t_start_s" not in one


def test_other_experiments_pair_each_record_with_its_grid_twin():
    # On the committed tables (`make check` ties them to the code within tolerance):
    # building them here would fit every one of the 469 records.
    import pandas as pd

    from mmlib.results import ch6

    o = pd.read_csv(paths.TABLES / "pped_other_experiments.csv")
    ids = {p.name[:-5] for p in DEPLOY.glob("*.json") if "-" in p.name.split("_")[2]}
    assert set(o.record) == ids and len(o) == len(ids)
    assert set(o.series) == set(ch6.OTHER_SERIES)
    keys = ["laura2_deg", "theta_s1_deg", "theta_s2_deg"]
    g = pd.read_csv(paths.TABLES / "fig_6_4_6_5.csv")
    g = g[g.method == "pped"]
    on = o[o.series != "special"].merge(g, on=keys, suffixes=("", "_twin"))
    assert len(on) == (o.series != "special").sum()
    # the same fits of the same records, within the tolerance the two committed tables keep
    # with their regeneration (they may come from different runs: `make check`)
    from mmlib.results import check

    rtol, atol = check.tolerance_of("fig_6_4_6_5").of("kappa_per_s")
    np.testing.assert_allclose(on.kappa_grid_per_s, on.kappa_per_s_twin, rtol=2 * rtol,
                               atol=2 * atol)
    # the special configurations lie off the 45 degree grid: no twin
    assert o[o.series == "special"].kappa_grid_per_s.isna().all()


@pytest.mark.parametrize("field, value", [("series", 5), ("method", None), ("theta_S1_deg", "x")])
def test_kappa_table_names_the_file_and_field_of_a_bad_configuration(tmp_path, field, value):
    from mmlib.data import DataError
    from mmlib.experiment import kappa_table

    side = _copy_record(REC0, tmp_path).with_suffix(".json")
    meta = json.loads(side.read_text())
    if value is None:
        del meta["configuration"][field]
    else:
        meta["configuration"][field] = value
    side.write_text(json.dumps(meta))
    with pytest.raises(DataError, match=f"configuration.{field}") as e:
        kappa_table([side], progress=False)
    assert str(side) in str(e.value)


def test_kappa_table_of_a_series_reads_no_other_records_data(tmp_path):
    """series= selects on the sidecar before the data are read: another series' record is not
    read (its damaged data do not stop the table), while a record of the series is read and
    checked in full, and a sidecar whose series cannot be read is read in full and refused."""
    from mmlib.data import DataError
    from mmlib.experiment import kappa_table

    special = "deploy_L2-015_pped-special_S1+015_S2-015"
    other = _copy_record(special, tmp_path)
    grid = _copy_record(REC0, tmp_path)
    (tmp_path / (special + ".csv.gz")).write_bytes(b"not gzip")   # the special record's data
    only = kappa_table([other, grid], series="grid", progress=False)
    assert list(only.record) == [REC0]
    with pytest.raises(DataError):                       # the damage is found when it is read
        kappa_table([other], progress=False)
    (tmp_path / (special + ".json")).write_text("{")     # a sidecar that does not say its series
    with pytest.raises(DataError, match="sidecar"):
        kappa_table([other], series="grid", progress=False)
