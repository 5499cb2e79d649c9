"""The regeneration check: records compared by what they mean, within measured tolerances.

The tolerances of :mod:`mmlib.testbed.compare` come from the jitter ensemble of
:mod:`mmlib.testbed.sensitivity` (table ``regeneration_sensitivity``); these tests
check that a jittered regeneration passes, a 1 % gain error fails, a doctored
record fails naming its channel, and that the tolerances cover the committed
table's measured spread.
"""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from mmlib import data
from mmlib.paths import DATA_RAW, TABLES
from mmlib.testbed import compare, records, sensitivity
from mmlib.testbed.campaign import all_specs
from mmlib.testbed.experiments import Perturbation, simulate

REC = "deploy_L2+060_im_S1-045_S2-090"
needs_records = pytest.mark.skipif(not (DATA_RAW / records.MANIFEST).exists(),
                                   reason="no committed records")


def _committed(rid, kind="deployment"):
    return records.record_path(DATA_RAW, rid, kind)[0]


def _copy(tmp_path, rid, kind="deployment"):
    c, j = records.record_path(DATA_RAW, rid, kind)
    d = tmp_path / kind
    d.mkdir(parents=True, exist_ok=True)
    shutil.copy(c, d)
    shutil.copy(j, d)
    return d / c.name, d / j.name


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    # one batched loop: the record jittered as another machine would compute it, and
    # the same record with its damping gains 1 % off
    spec = next(s for s in all_specs() if s.record_id == REC)
    recs = simulate([spec, spec], perturb=[Perturbation(1e-12, 1), Perturbation(0.0, 0, 1.01)],
                    **records.default_settings())
    out = []
    for i, r in enumerate(recs):
        root = tmp_path_factory.mktemp(f"regen{i}")
        out.append(records.write_record(root, r, **records.default_settings())[0])
    return out


@needs_records
def test_a_jittered_regeneration_is_within_tolerance(regenerated):
    c = compare.compare_records(_committed(REC), regenerated[0])
    assert c.status == "within tolerance", c.problems
    assert c.differences["S3_microstrain"] > 0  # not identical: the check had work to do
    assert "equal within tolerance" in c.line()


@needs_records
def test_a_one_percent_gain_error_fails(regenerated):
    c = compare.compare_records(_committed(REC), regenerated[1])
    assert c.status == "differs"
    # the sidecar's gains give it away, and so do the data alone: κ and a channel
    assert any("P_Nm_per_rad" in p for p in c.problems)
    data_problems = [p for p in c.problems if not p.startswith("sidecar")]
    assert any(p.startswith("kappa_se") for p in data_problems), c.problems
    assert "DIFFERS" in c.line()


@needs_records
def test_a_doctored_channel_fails_naming_it(tmp_path):
    csv, _ = _copy(tmp_path, REC)
    df = pd.read_csv(csv)
    df.loc[1000, "S3_microstrain"] += 200.0  # one sample, 3x the linear regime's tolerance
    df.to_csv(csv, index=False, compression={"method": "gzip", "mtime": 0})
    c = compare.compare_records(_committed(REC), csv)
    assert c.status == "differs"
    assert any(p.startswith("S3_microstrain: differs by 200") for p in c.problems), c.problems


@needs_records
def test_sidecar_numbers_compared_relatively_and_text_exactly(tmp_path):
    csv, js = _copy(tmp_path, REC)
    meta = json.loads(js.read_text())
    P = meta["controller"]["damping"]["P_Nm_per_rad"]
    P[0][0] *= 1 + 1e-11  # as another machine computes it: within META_RTOL
    js.write_text(json.dumps(meta))
    assert compare.compare_records(_committed(REC), csv).status == "within tolerance"
    P[0][0] *= 1 + 1e-6
    meta["testbed_version"] = "0.0.0"
    js.write_text(json.dumps(meta))
    c = compare.compare_records(_committed(REC), csv)
    assert c.status == "differs"
    assert any("P_Nm_per_rad[0][0]" in p for p in c.problems)
    assert any("testbed_version" in p for p in c.problems)


@needs_records
def test_identical_files_are_reported_identical():
    c = compare.compare_records(_committed(REC), _committed(REC), identical=True)
    assert c.status == "identical" and c.line().endswith("identical")


# -- the tolerances against the committed ensemble ------------------------------------
@pytest.fixture(scope="module")
def sens():
    path = TABLES / "regeneration_sensitivity.csv"
    if not path.exists():
        pytest.skip("regeneration_sensitivity not written")
    return pd.read_csv(path)


def test_every_tolerance_covers_the_measured_spread_with_its_margin(sens):
    assert set(sens.regime) == set(compare.REGIMES)
    for r in sens.itertuples():
        tol = compare.TOLERANCES[r.regime].get(r.quantity)
        if r.quantity == "time_s":
            assert r.spread == 0.0  # the time stamps are not computed from the plant
            continue
        assert tol is not None, (r.regime, r.quantity)
        assert tol >= compare.MARGIN * r.spread, (r.regime, r.quantity, tol, r.spread)
        assert tol >= sensitivity.resolution(r.quantity)
        # and not looser than the rounding up to one significant digit needs
        assert tol <= 2 * r.derived_tolerance + 1e-15, (r.regime, r.quantity, tol)
        assert r.tolerance == pytest.approx(tol, rel=1e-12)  # the table is current
    # the typed constants are the rule applied to the committed table, nothing else
    assert sensitivity.derived_tolerances(sens) == compare.TOLERANCES


def test_round_up_to_one_significant_digit():
    assert [sensitivity.round_up(x) for x in (0.63, 3.18, 9.2, 0.00504, 4.0, 0.0)] == [
        0.7, 4.0, 10.0, 0.006, 4.0, 0.0]


def test_regime_of_committed_records():
    rec = data.read_record(_committed(REC), verify=False)
    assert compare.regime(rec) == "linear"
    # 0.88 of its samples after the switch have a SARA torque at its limit
    sat = data.read_record(_committed("deploy_L2-015_pped_S1+000_S2-045"), verify=False)
    assert compare.regime(sat) == "saturated"
    full = next(s for s in all_specs() if s.series == "full")
    assert compare.regime(data.read_record(_committed(full.record_id), verify=False)) == "marginal"
    imp = data.read_record(_committed("impact_I", "impact"), verify=False)
    assert compare.regime(imp) == "impact"


def test_every_series_is_sampled():
    specs = sensitivity.ensemble_specs()
    got = {(s.kind, s.series, s.method, s.theta_L2) for s in specs}
    want = {(s.kind, s.series, s.method, s.theta_L2) for s in all_specs()}
    assert got == want
    assert sum(s.kind == "impact" for s in specs) == 4
    # the special series and the saturated grid P-PED records are sampled whole
    ids = {s.record_id for s in specs}
    special = [s for s in all_specs() if s.series == "special"]
    assert special and all(s.record_id in ids for s in special)
    sat = [r for r in DATA_RAW.glob("deployment/deploy_*_pped_S1*.csv.gz")
           if compare.regime(data.read_record(r, verify=False)) == "saturated"]
    assert sat and all(r.name[:-len(".csv.gz")] in ids for r in sat)


@pytest.mark.parametrize("size", [1, 5, 6, 8, 9, 38, 39, 64])
@pytest.mark.parametrize("n", [1, 3, 8, 52])
def test_spread_picks_distinct_members_in_order(size, n):
    g = list(range(size))
    got = sensitivity._spread(g, n)
    assert len(got) == min(n, size) and len(set(got)) == len(got) and got == sorted(got)
    if n >= size:
        assert got == g


def test_perturbation_rejects_nonsense():
    with pytest.raises(ValueError, match="rel"):
        Perturbation(-1.0)
    with pytest.raises(ValueError, match="gain_scale"):
        Perturbation(1e-12, 1, 0.0)


def test_a_record_of_the_other_kind_or_length_is_a_difference(tmp_path):
    a = data.read_record(_committed("impact_I", "impact"), verify=False)
    b = data.read_record(_committed("impact_II", "impact"), verify=False)
    short = data.Record(name=b.name, csv_path=b.csv_path, json_path=b.json_path, meta=b.meta,
                        frame=b.frame.iloc[:-1], verified=False)
    c = compare.compare_records(a, short)
    assert c.status == "differs" and any("rows differ" in p for p in c.problems)
    assert json.loads(json.dumps(c.as_dict()))["status"] == "differs"


@needs_records
def test_the_ensemble_tells_its_progress_per_batch(monkeypatch):
    import io

    from mmlib.testbed import experiments, sensitivity

    spec = next(s for s in all_specs() if s.record_id == REC)
    # the batches and their progress lines do not depend on the record's length: records
    # end 3 s after the switch instead of 20 s (jobs=1 runs the batch in this process)
    monkeypatch.setattr(experiments, "DEPLOYMENT_END_S", 3.0)
    out = io.StringIO()
    ens = sensitivity.sensitivity_ensemble([spec], members=1, gain_error=0.0, jobs=1,
                                           progress=out)
    lines = out.getvalue().splitlines()  # 2 runs: one batch, told once
    assert len(lines) == 1 and "deployment batches: 1/1" in lines[0]
    assert set(ens.member) == {1} and (ens.record == REC).all()
