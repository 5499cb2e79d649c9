"""The conclusions of Chapter 7, each checked against the compendium's numbers.

Every row states one conclusion of the thesis, the evidence computed here
(quoted from the other derived tables, never retyped) and whether it supports
the conclusion.  A conclusion about the models and simulations is judged
``"yes"``, ``"partly"`` or ``"no"``.  A conclusion about the laboratory
experiments (§6.2-6.3) can only be compared with the virtual test bed's
synthetic records, which cannot refute a laboratory observation: it reads
``"consistent with the test bed"``, ``"partly consistent with the test bed"`` or
``"not consistent with the test bed"`` (:data:`TEST_BED`).  Conclusion 1 is
judged twice, on the thesis's own printed errors and on this compendium's model.

References
----------
Van Vliet (1997), Chapter 7.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import thesis
from ..stats import r2
from ..studies import chapter5, chapter6
from .registry import build, register

__all__ = ["conclusions", "TEST_BED", "TRUNCATION", "TRUNCATION_SENSITIVITY",
           "truncation_verdict"]

#: "Truncated" central performance (§5.2.2): the ADM and MIM predict their peak at the
#: straight-out configuration (0, 0); IM performance there below this share of its maximum
#: counts as truncated (:data:`mmlib.studies.chapter6.TRUNCATION`, a reading: the thesis
#: prints no cut-off).
TRUNCATION = chapter6.TRUNCATION
#: The cut-offs over which a truncation verdict must hold to be stated firmly
#: (:data:`mmlib.studies.chapter6.TRUNCATION_SENSITIVITY`).
TRUNCATION_SENSITIVITY = chapter6.TRUNCATION_SENSITIVITY


def truncation_verdict(share: float, cuts=TRUNCATION_SENSITIVITY) -> tuple[bool | None, str]:
    """Whether a centre of IM κ at ``share`` of the peak is truncated, over every cut-off.

    Returns ``(True, text)`` when it is below every cut-off of ``cuts``, ``(False, text)``
    when below none, and ``(None, text)`` when the verdict depends on the cut-off (the thesis
    prints none, so such a verdict is not stated as firm); ``text`` names the cut-offs at
    which it is truncated.
    """
    below = [c for c in cuts if share < c]
    above = [c for c in cuts if share >= c]

    def fmt(cs):
        return ", ".join(f"{c:.2f}" for c in cs)

    if not below:
        return False, f"truncated at none of the cut-offs {fmt(cuts)}"
    if not above:
        return True, f"truncated at every cut-off {fmt(cuts)}"
    return None, f"truncated at the cut-offs {fmt(below)}, not at {fmt(above)}"


#: The verdicts on a conclusion about the laboratory experiments, judged on test-bed records.
TEST_BED = ("consistent with the test bed", "partly consistent with the test bed",
            "not consistent with the test bed")


def _row(conclusion, evidence, supported):
    return dict(conclusion=conclusion, evidence=evidence, supported=supported)


def _bed(ok: bool | None) -> str:
    """A test-bed verdict: True consistent, False not consistent, None partly."""
    return TEST_BED[1] if ok is None else TEST_BED[0] if ok else TEST_BED[2]


@register("conclusions", description="Chapter 7: each conclusion of the thesis and whether this "
          "compendium's numbers support it")
def conclusions() -> pd.DataFrame:
    """``conclusion, evidence, supported`` (see module notes)."""
    out = []
    t26 = build("table_2_6")
    avg = t26.groupby("mode").compliant_error_vs_thesis_pct.mean()
    bound = thesis.MODEL_ERROR_BOUND_PCT

    def under(a, b):
        return "yes" if max(a, b) < bound else ("partly" if min(a, b) < bound else "no")

    t1, t2 = thesis.TABLE_2_6_TEXT["avg_err_mode1"], thesis.TABLE_2_6_TEXT["avg_err_mode2"]
    out.append(_row("The model's average frequency errors for the first two modes were under 8 % "
                    "(judged on the thesis's own printed errors).",
                    f"Table 2.6 as printed: {t1:.1f} % (mode 1), {t2:.1f} % (mode 2)",
                    under(t1, t2)))
    out.append(_row("The model's average frequency errors for the first two modes were under 8 % "
                    "(judged on this compendium's model).",
                    f"compliant model vs the printed Table 2.5 averages: {avg[1]:.1f} % (mode 1), "
                    f"{avg[2]:.1f} % (mode 2)", under(avg[1], avg[2])))
    ab = build("appendix_b")
    under = ab[ab.m_r < 4 * ab.m_b]
    rel = float(np.maximum(np.abs(under.k_r_numeric / under.k_r_analytic - 1),
                           np.abs(under.c_r_numeric / under.c_r_analytic - 1)).max())
    over = ab[ab.m_r > 4 * ab.m_b]
    gain = float((over.slowest_decay_numeric_per_s / over.slowest_decay_analytic_per_s).min())
    out.append(_row("Torres' iterative P-PED gains are replaced by a direct analytical solution "
                    "(Appendix B).",
                    f"analytic = numerical optimum to {rel:.0e} for m_r < 4 m_b; for m_r > 4 m_b a "
                    f"triple pole decays at least {gain:.2f}x faster than the analytic design",
                    "partly"))
    vs = chapter5.vs_results()
    m = vs.groupby(["system", "method"]).kappa_per_s.mean().unstack()
    ratio = float((m.im / m[["pped_a", "pped_b"]].max(axis=1)).min())
    out.append(_row("On the VS manipulators IM damped much better than P-PED.",
                    f"mean IM kappa at least {ratio:.2f}x the better P-PED's on every VS system",
                    "yes" if ratio > 1.3 else "partly"))
    o = chapter5.ols_results()
    om = o.groupby("method").kappa_per_s.mean()
    out.append(_row("On the OLS manipulator the two methods were comparable.",
                    "mean kappa " + ", ".join(f"{k} {v:.3f} 1/s" for k, v in om.items()),
                    "yes" if om.max() / om.min() < 1.3 else "no"))
    im = o[o.method == "im"]
    centre = float(im[(im.theta_s1_deg == 0) & (im.theta_s2_deg == 0)].kappa_per_s.iloc[0])
    tr, tr_text = truncation_verdict(centre / im.kappa_per_s.max())
    out.append(_row("IM on OLS (and VS2) shows truncated performance near the straight-out "
                    "configuration.",
                    f"OLS IM kappa at (0, 0): {centre:.3f} 1/s, peak {im.kappa_per_s.max():.3f} 1/s "
                    f"({centre / im.kappa_per_s.max():.2f} of the peak, where the ADM/MIM peak: "
                    f"{tr_text} of the peak); "
                    f"largest frequency drop {100 * im.freq_change.abs().max():.0f} %",
                    "yes" if tr else "no" if tr is False else "partly"))
    r5 = build("fig_5_5")
    r12 = build("fig_5_12")
    cm = max(r5[r5["map"] == "cm"].r2.max(), r12[r12["map"] == "cm"].r2.max())
    out.append(_row("The Coupling Map was a very poor predictor throughout the simulations.",
                    f"largest CM r2: VS {r5[r5['map'] == 'cm'].r2.max():.2f}, "
                    f"OLS {r12[r12['map'] == 'cm'].r2.max():.3f}",
                    "partly" if cm > 0.3 else "yes"))
    vim = r5[(r5.method == "im") & r5["map"].isin(["adm", "mim"])].r2
    oim = r12[(r12.method == "im") & r12["map"].isin(["adm", "mim"])].r2
    out.append(_row("ADM and MIM gave similar predictions that correlate well with IM.",
                    f"r2 against IM: VS {vim.min():.2f}-{vim.max():.2f}, OLS "
                    f"{oim.min():.2f}-{oim.max():.2f}",
                    "yes" if vim.min() > 0.6 and oim.min() > 0.4 else "partly"))
    mse = max(vs[vs.method == "im"].mode_shape_error.max(), im.mode_shape_error.max())
    out.append(_row("The dominant mode shape changes little when joint compliance is introduced, "
                    "so the MIM holds whatever the gains.",
                    f"largest mode-shape error (sine of the angle): {mse:.3f}",
                    "yes" if mse < 0.1 else "no"))
    k0 = chapter6.measured_kappa()
    k = chapter6.judged(k0)
    n_sat = int(k0[(k0.flag == "ok") & (k0.method == "pped")].saturated.sum())
    km = k.groupby(["laura2_deg", "method"]).kappa_per_s.mean().unstack()
    out.append(_row("On LAURA-SARA, P-PED performed very poorly and IM significantly better.",
                    "mean measured kappa (test-bed records) P-PED / IM: "
                    + ", ".join(f"{a:g} deg {r.pped:.3f} / {r.im:.3f} 1/s" for a, r in km.iterrows())
                    + f" ({n_sat} saturated P-PED records left out)",
                    _bed(bool((km.pped < 0.5 * km.im).all()))))
    tc = build("truncated_centre").set_index("source")
    rec = tc.loc[["records"]]
    pred = tc.loc[["predicted_poles"]]
    # "absent from the experiments": the centre is not truncated at either LAURA angle
    deep = float(rec.share.min())
    tr, tr_text = truncation_verdict(deep)
    out.append(_row("The truncated region of the OLS simulations is absent from the LAURA-SARA "
                    "experiments.",
                    "measured IM kappa at (0, 0) relative to the peak: "
                    + ", ".join(f"{r.laura2_deg:g} deg {r.share:.2f}" for r in rec.itertuples())
                    + f" (the deeper centre is {tr_text} of the peak; the thesis prints no "
                    f"cut-off, {TRUNCATION:.2f} is the compendium's reading); the design model "
                    "predicts "
                    + ", ".join(f"{r.laura2_deg:g} deg {r.share:.2f}" for r in pred.itertuples())
                    + ", with its dominant frequency dropping "
                    + ", ".join(f"{r.freq_change_centre_pct:.0f} %" for r in pred.itertuples())
                    + " at (0, 0) as on OLS (truncated_centre, fig_6_6_readings)",
                    _bed(None if tr is None else not tr)))
    f = build("fig_6_10")
    fi = f[(f.method == "im") & f["map"].isin(["adm", "mim"])].r2
    fp = f[f.method == "pped"].r2
    out.append(_row("On LAURA-SARA, MIM and ADM resemble the IM results; no map predicts P-PED.",
                    f"r2 against measured IM {fi.min():.2f}-{fi.max():.2f}; against P-PED at most "
                    f"{fp.max():.2f}",
                    _bed(True if fi.min() > 0.7 and fp.max() < 0.1 else None)))
    g = chapter6.map_grid()
    adm = g[g["map"] == "adm"].set_index(["laura2_deg", "theta_s1_deg", "theta_s2_deg"]).value
    mim = g[g["map"] == "mim"].set_index(["laura2_deg", "theta_s1_deg", "theta_s2_deg"]).value
    sim = r2(adm.sort_index(), mim.sort_index())
    out.append(_row("Either the ADM or the MIM can pick the configurations at which IM should be "
                    "used.",
                    f"ADM and MIM maps agree with each other (r2 {sim:.2f} on LAURA-SARA); they "
                    f"explain {fi.min():.0%}-{fi.max():.0%} of the test bed's IM surfaces",
                    _bed(None)))
    return pd.DataFrame(out)
