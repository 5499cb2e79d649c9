"""The results package: the scorecard's one claim helper and policy, and Chapter 7."""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest

from mmlib import paths, thesis
from mmlib.results import ch2, ch7, scorecard
from mmlib.results.scorecard import QUANTITIES, agrees, claim, printed_resolution


# -- the rounding interval of printed digits ---------------------------------------------------
@pytest.mark.parametrize("value, res", [
    (0.43, 0.005), (3.12, 0.005), (0.7073, 0.00005), (-0.0516, 0.00005), (1.648e5, 50.0),
    (22550.0, 5.0), (46320.0, 5.0), (4.448e7, 5000.0), (14.0, 0.5), (5.0, 0.5), (0.985, 0.0005),
    (1.23, 0.005), (45.3, 0.05), (0.0, 0.0), (float("nan"), 0.0)])
def test_printed_resolution(value, res):
    assert printed_resolution(value) == pytest.approx(res, rel=1e-12, abs=0.0)


def test_every_printed_value_has_a_sensible_resolution():
    # A value typed from the thesis has at most 5 significant digits: its rounding interval
    # is at least 5e-6 of the value (a retyped computed number would fail this).
    printed = [v for t in thesis.TABLE_3_1.values() for v in t]
    printed += [v for d in thesis.EQ_6_1_6_2.values() for v in d.values()]
    printed += list(thesis.EQ_3_25.values()) + list(thesis.CONDITION_NUMBERS.values())
    for v in printed:
        assert printed_resolution(v) >= 5e-6 * abs(v), v


# -- the kinds of agreement ------------------------------------------------------------------
def test_relative_claim_uses_rounding_plus_model_tolerance():
    tol = QUANTITIES["frequency"].value
    edge = 0.43 * (1 + tol) + 0.005
    assert claim("f", "s", "Hz", 0.43, edge - 1e-9, quantity="frequency")["verdict"] == "reproduced"
    assert claim("f", "s", "Hz", 0.43, edge + 1e-6, quantity="frequency")["verdict"] == "differs"
    row = claim("f", "s", "Hz", 0.43, 0.44, quantity="frequency")
    assert row["rel_diff"] == pytest.approx(0.01 / 0.43)
    assert list(row) == scorecard.COLUMNS


def test_absolute_claim():
    assert agrees(0.7142, 0.7142 + 0.00204, "mode_shape")
    assert not agrees(0.7142, 0.7142 + 0.00206, "mode_shape")


def test_bound_gets_rounding_only():
    # 'a peak r2 of only 0.07': 0.0749 is within its rounding, 0.08 is not, whatever the
    # r2 model tolerance (0.10) would allow
    assert claim("b", "s", "-", 0.07, 0.0749, kind="bound")["verdict"] == "reproduced"
    assert claim("b", "s", "-", 0.07, 0.08, kind="bound")["verdict"] == "differs"
    assert claim("b", "s", "-", 0.07, 0.06, kind="bound", side="lower")["verdict"] == "differs"


def test_qualitative_misprint_error_finding():
    q = claim("q", "s", "-", 1.0, 3.0, kind="qualitative", holds=False)
    assert q["verdict"] == "differs" and math.isnan(q["rel_diff"])
    # a qualitative claim has no printed number: the thesis column is empty
    assert math.isnan(q["thesis"]) and q["reproduced"] == 3.0
    assert claim("m", "s", "Hz", 4.01, 4.07, quantity="frequency",
                 misprint=True)["verdict"] == "thesis misprint"
    assert claim("e", "s", "-", 1.0, 1.3, kind="bound", error=True)["verdict"] == "thesis error"
    assert claim("x", "s", "-", np.nan, 0.9, kind="finding")["verdict"] == "finding"


def test_evidence_kinds_relabel_agreement_only():
    ok = dict(quantity="frequency")
    assert claim("f", "s", "Hz", 0.43, 0.43, evidence="by construction", **ok)["verdict"] == \
        "by construction"
    # a by-construction check that fails is a plain difference: the code is wrong
    assert claim("f", "s", "Hz", 0.43, 0.60, evidence="by construction", **ok)["verdict"] == \
        "differs"
    assert claim("f", "s", "Hz", 0.43, 0.43, evidence="test bed", **ok)["verdict"] == \
        "test bed agrees"
    assert claim("f", "s", "Hz", 0.43, 0.60, evidence="test bed", **ok)["verdict"] == \
        "test bed differs"
    assert claim("m", "s", "Hz", 4.01, 4.07, misprint=True, evidence="test bed",
                 **ok)["verdict"] == "thesis misprint"
    with pytest.raises(ValueError, match="unknown evidence"):
        claim("f", "s", "Hz", 0.43, 0.43, evidence="lab", **ok)


def test_group_evidence_keeps_row_evidence():
    def rows():
        return [claim("a", "s", "Hz", 0.43, 0.43, quantity="frequency"),
                claim("b", "s", "Hz", 0.43, 0.60, quantity="frequency"),
                claim("c", "s", "Hz", 0.43, 0.43, quantity="frequency",
                      evidence="by construction")]
    saved = dict(scorecard._GROUPS)
    try:
        wrapped = scorecard.claims_group("test.bed", evidence="test bed")(rows)
        assert [r["verdict"] for r in wrapped()] == ["test bed agrees", "test bed differs",
                                                     "by construction"]
        assert list(scorecard.claims("test.bed").verdict) == [r["verdict"] for r in wrapped()]
    finally:
        scorecard._GROUPS.clear()
        scorecard._GROUPS.update(saved)


def test_display_reads_qualitative_claims_as_words():
    import pandas as pd
    sc = pd.DataFrame([claim("q", "s", "deg", 1.0, 60.0, kind="qualitative", holds=True,
                             note="|theta_r| of the peak"),
                       claim("r", "s", "-", 1.0, 0.71, kind="qualitative", holds=False,
                             evidence="test bed"),
                       claim("f", "s", "Hz", 0.43, 0.4301, quantity="frequency")])
    d = scorecard.display(sc)
    assert list(d.reproduced) == ["holds: 60 deg", "does not hold: 0.71", "0.4301 Hz"]
    assert list(d.thesis) == ["states it", "states it", "0.43 Hz"]
    assert d.note.iloc[0] == "|theta_r| of the peak"


def test_headline_and_markdown_count_every_row():
    import pandas as pd
    sc = pd.DataFrame([claim("a", "Table 2.6", "Hz", 0.43, 0.43, quantity="frequency"),
                       claim("b", "§6.2", "Hz", 0.43, 0.43, quantity="frequency",
                             evidence="test bed"),
                       claim("c", "eq. 5.2", "Hz", 0.43, 0.43, quantity="frequency",
                             evidence="by construction"),
                       claim("d", "App. B.3", "Hz", 0.43, 0.6, quantity="frequency")])
    h = scorecard.headline(sc)
    assert h["claims"] == h["entries"] == 4 and h["independent reproductions"] == 1
    assert h["test bed agrees"] == h["by construction"] == h["differs"] == 1
    assert h["differs (entries)"] == 1
    md = scorecard.markdown(sc)
    assert "**1 of 4 claims reproduced independently** (1 of 4 entries" in md
    for head in ("## reproduced (1 entry)", "## test bed agrees (1 entry)", "### Chapter 6",
                 "### Appendix B"):
        assert head in md
    assert "Claims of several entries" not in md          # every row is a claim of its own
    assert md.count("\n| ") == 4 + 4  # four rows, four table headers


def _table(verdicts_of_values, key="Table 9.9"):
    """Rows of one synthetic printed table: printed 1.23 Hz against each reproduced value
    (reproduced within 1 % + 0.005 Hz)."""
    return [claim(f"entry {i}", "Table 9.9", "Hz", 1.23, v, quantity="frequency", key=key, **kw)
            for i, (v, kw) in enumerate(verdicts_of_values)]


def test_a_table_is_one_claim_judged_by_its_worst_entry():
    # three entries of one table, one outside the 1 % + rounding tolerance: one claim that
    # differs, three entries of which two reproduced
    rows = _table([(1.23, {}), (1.235, {}), (1.476, {})])
    rows.append(claim("alone", "§9.1", "Hz", 2.0, 2.0, quantity="frequency"))
    sc = pd.DataFrame(rows)
    assert list(sc.columns) == scorecard.COLUMNS
    h = scorecard.headline(sc)
    assert (h["claims"], h["entries"]) == (2, 4)
    assert (h["independent reproductions"], h["differs"]) == (1, 1)
    assert (h["independent reproductions (entries)"], h["differs (entries)"]) == (3, 1)
    bc = scorecard.by_claim(sc).set_index("claim_key")
    t = bc.loc["Table 9.9"]
    assert t.entries == 3 and t.verdict == "differs"
    assert t.entries_by_verdict == "2 reproduced, 1 differs"
    assert t.largest_abs_rel_diff == pytest.approx(0.2, rel=1e-9)
    assert bc.loc["alone"].entries == 1 and bc.loc["alone"].verdict == "reproduced"
    md = scorecard.markdown(sc)
    assert "**1 of 2 claims reproduced independently** (3 of 4 entries" in md
    assert "differs 1 (1)" in md
    assert "## Claims of several entries (1)" in md
    assert "| Table 9.9 | Table 9.9 | 3 | differs | 2 reproduced, 1 differs | 1 | 20.00% |" in md


def test_a_misprint_in_a_table_is_the_claims_verdict_unless_an_entry_differs():
    ok = _table([(1.23, {}), (1.6, dict(misprint=True)), (1.2423, {})])
    t = scorecard.by_claim(pd.DataFrame(ok)).iloc[0]
    assert t.verdict == "thesis misprint" and t.entries_by_verdict == \
        "2 reproduced, 1 thesis misprint"
    # the misprinted entry's 30 % is no error of the reproduction: left out of the largest
    assert t.largest_abs_rel_diff == pytest.approx(0.01, rel=1e-6)
    bad = _table([(1.23, {}), (1.6, dict(misprint=True)), (1.1, {})])
    assert scorecard.by_claim(pd.DataFrame(bad)).iloc[0].verdict == "differs"
    # all reproduced: the claim is reproduced
    good = _table([(1.23, {}), (1.231, {})])
    assert scorecard.by_claim(pd.DataFrame(good)).iloc[0].verdict == "reproduced"


def test_repeated_printed_values_are_counted_apart():
    # Table 3.1's complete and reduced rows print the same mode-1 numbers: entries that
    # repeat a printed value (and unit) are fewer distinct printed values
    rows = [claim("complete f", "Table 3.1", "Hz", 0.7073, 0.7078, quantity="frequency",
                  key="Table 3.1"),
            claim("reduced f", "Table 3.1", "Hz", 0.7073, 0.7079, quantity="frequency",
                  key="Table 3.1"),
            claim("complete x", "Table 3.1", "-", 0.7073, 0.7073, quantity="mode_shape",
                  key="Table 3.1"),
            claim("reduced f2", "Table 3.1", "Hz", 3.8912, 3.9052, quantity="frequency",
                  key="Table 3.1")]
    t = scorecard.by_claim(pd.DataFrame(rows)).iloc[0]
    assert (t.entries, t.distinct_printed_values) == (4, 3)


def test_model_vs_laboratory_is_never_an_independent_reproduction():
    ok = dict(quantity="kappa")
    agree = claim("peak", "§6.2.2", "1/s", 1.16, 1.10, evidence="laboratory", **ok)
    differ = claim("mean", "§6.2.2", "1/s", 0.43, 0.54, evidence="laboratory", **ok)
    assert agree["verdict"] == "model vs laboratory agrees"
    assert differ["verdict"] == "model vs laboratory differs"
    assert scorecard.holds(agree["verdict"]) and not scorecard.holds(differ["verdict"])
    # a misprint keeps its verdict whatever the evidence
    assert claim("m", "s", "Hz", 4.01, 4.07, quantity="frequency", misprint=True,
                 evidence="laboratory")["verdict"] == "thesis misprint"
    sc = pd.DataFrame([agree, differ])
    h = scorecard.headline(sc)
    assert h["independent reproductions"] == h["independent reproductions (entries)"] == 0
    assert h["model vs laboratory agrees"] == h["model vs laboratory differs"] == 1
    assert h["differs"] == 0
    md = scorecard.markdown(sc)
    assert "**0 of 2 claims reproduced independently**" in md
    assert "model vs laboratory agrees 1 (1)" in md and "## model vs laboratory agrees" in md
    # a group's evidence relabels its rows the same way
    saved = dict(scorecard._GROUPS)
    try:
        wrapped = scorecard.claims_group("test.lab", evidence="laboratory")(
            lambda: [claim("p", "§6.2.2", "1/s", 1.16, 1.16, **ok)])
        assert [r["verdict"] for r in wrapped()] == ["model vs laboratory agrees"]
    finally:
        scorecard._GROUPS.clear()
        scorecard._GROUPS.update(saved)


def test_every_verdict_has_a_rank_and_every_evidence_its_verdicts():
    assert sorted(scorecard._WORST) == sorted(scorecard.VERDICTS)
    assert set(scorecard._HOLDS) <= set(scorecard.VERDICTS)
    for evidence in scorecard.EVIDENCE:
        for reproduced in (0.43, 0.60):
            v = claim("f", "s", "Hz", 0.43, reproduced, quantity="frequency",
                      evidence=evidence)["verdict"]
            assert v in scorecard.VERDICTS
            assert (v in scorecard.INDEPENDENT) == (evidence == "independent"
                                                    and reproduced == 0.43)


def test_a_scorecard_without_claim_keys_counts_every_row():
    # a scorecard.csv written before the claim_key column: every row its own claim
    sc = pd.DataFrame(_table([(1.23, {}), (1.476, {})])).drop(columns="claim_key")
    h = scorecard.headline(sc)
    assert (h["claims"], h["entries"], h["independent reproductions"], h["differs"]) == \
        (2, 2, 1, 1)


def test_by_claim_refuses_an_unknown_verdict():
    sc = pd.DataFrame(_table([(1.23, {})])).assign(verdict="confirmed")
    with pytest.raises(ValueError, match="unknown verdicts"):
        scorecard.by_claim(sc)


@pytest.mark.parametrize("source, chapter", [
    ("Table 2.6", "Chapter 2"), ("eq. 3.25", "Chapter 3"), ("§5.1.3", "Chapter 5"),
    ("§4.4, §5.1.2", "Chapter 4"), ("App. B.1/B.3", "Appendix B"), ("eq. B.2", "Appendix B"),
    ("§C.2.1", "Appendix C"), ("§2.4.2, Figure 2.9", "Chapter 2"), ("nowhere", "other")])
def test_chapter_of_a_source(source, chapter):
    assert scorecard.chapter(source) == chapter


def test_claim_refuses_what_the_policy_cannot_judge():
    with pytest.raises(ValueError, match="needs a reason"):
        claim("c", "s", "-", 1.0, 1.0, quantity="kappa", tol=0.5)
    with pytest.raises(ValueError, match="needs holds"):
        claim("c", "s", "-", 1.0, 1.0, kind="qualitative")
    with pytest.raises(ValueError, match="unknown quantity"):
        claim("c", "s", "-", 1.0, 1.0, quantity="speed")
    with pytest.raises(ValueError, match="is relative"):
        claim("c", "s", "-", 1.0, 1.0, quantity="kappa", kind="absolute")
    with pytest.raises(ValueError, match="give a quantity or a kind"):
        claim("c", "s", "-", 1.0, 1.0)


def test_own_tolerance_reason_goes_into_the_note():
    row = claim("c", "s", "-", 1.0, 1.0, kind="qualitative", holds=True, note="n",
                why="'nearly' read as 10 %")
    assert row["note"] == "n; 'nearly' read as 10 %"


def test_claim_groups_select_by_module_and_part():
    assert scorecard.groups()[: len(scorecard.ORDER)] == list(scorecard.ORDER)
    rows = scorecard.claims("ch2.table_2_6")
    assert set(rows.source) == {"Table 2.6"} and len(rows) == 16
    with pytest.raises(ValueError, match="unknown claim group"):
        scorecard.claims("ch9")


# -- Chapter 7 ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def conclusions():
    # the committed table: `make check` rebuilds it and compares it with this file (text
    # exact), so what holds of it holds of the regenerated one; building it here would
    # build every study behind it
    return pd.read_csv(paths.TABLES / "conclusions.csv")


def test_conclusions_table_shape(conclusions):
    assert list(conclusions.columns) == ["conclusion", "evidence", "supported"]
    assert len(conclusions) == 13
    assert set(conclusions.supported) <= {"yes", "partly", "no"} | set(ch7.TEST_BED)
    # the experimental conclusions (§6.2-6.3) are judged on the test bed only, never "no"
    lab = conclusions[conclusions.conclusion.str.contains("LAURA-SARA")]
    assert len(lab) == 3 and set(lab.supported) <= set(ch7.TEST_BED)
    assert conclusions.supported.isin(ch7.TEST_BED).sum() == 4  # and the "either map" one


def test_conclusion_1_quotes_table_2_6(conclusions):
    # The evidence quotes the mean compliant-model errors against the printed Table 2.5
    # averages; the thesis prints 7.2 % and 7.8 % (§2.4.4) and the compliant frequencies
    # reproduce Table 2.6 within its rounding (0.005 Hz on ~0.5-3.8 Hz: <= 1.1 points).
    t26 = ch2.table_2_6()
    avg = t26.groupby("mode").compliant_error_vs_thesis_pct.mean()
    # judged twice: on the thesis's own printed averages (7.2 / 7.8 %: under 8 %) ...
    printed = [float(x) for x in re.findall(r"(\d+\.\d) %", conclusions.evidence.iloc[0])]
    assert printed == [thesis.TABLE_2_6_TEXT["avg_err_mode1"],
                       thesis.TABLE_2_6_TEXT["avg_err_mode2"]]
    assert conclusions.supported.iloc[0] == "yes"
    # ... and on ours
    text = conclusions.evidence.iloc[1]
    quoted = [float(x) for x in re.findall(r"(\d+\.\d) %", text)]
    assert quoted == [round(avg[1], 1), round(avg[2], 1)]
    for q, printed in zip(quoted, (thesis.TABLE_2_6_TEXT["avg_err_mode1"],
                                   thesis.TABLE_2_6_TEXT["avg_err_mode2"])):
        assert abs(q - printed) <= 1.1
    expected = ("yes" if max(quoted) < thesis.MODEL_ERROR_BOUND_PCT else
                "partly" if min(quoted) < thesis.MODEL_ERROR_BOUND_PCT else "no")
    assert conclusions.supported.iloc[1] == expected


def test_conclusions_agree_with_the_scorecard(conclusions):
    sc = pd.read_csv(paths.DATA_DERIVED / "scorecard.csv").set_index("claim")
    poor = sc.loc["P-PED 'in general very poor' (mean P-PED kappa below half of IM's at both "
                  "LAURA angles)", "verdict"]
    row = conclusions[conclusions.conclusion.str.startswith("On LAURA-SARA, P-PED")].iloc[0]
    assert (row.supported == ch7.TEST_BED[0]) == (poor == "test bed agrees")
