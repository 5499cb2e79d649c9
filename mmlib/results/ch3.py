"""Chapter 3 tables: Table 3.1, eq. 3.25, Appendix B and example gain matrices.

Registered tables
-----------------
``table_3_1``
    Modes of LAURA + SARA base, complete against Guyan-reduced (§3.3.4).
``eq_3_25``
    The LAURA link's cantilever tip stiffness from the beam element.
``appendix_b``
    The absorber optimum of Appendix B, analytic (eq. B.5-B.8) against numeric.
``gains_examples``
    P-PED and Impedance Matching gain matrices (full and diagonal) at example
    configurations of LAURA-SARA and OLS.

Scorecard groups ``ch3.table_3_1``, ``ch3.eq_3_25`` and ``ch3.appendix_b``
(Appendix B and eq. 5.2).

References
----------
Van Vliet (1997), Chapter 3 (§3.3.4, eq. 3.25), Appendix B, eq. 5.2.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import thesis
from ..studies.chapter3 import (APPENDIX_B_RATIOS, GAIN_EXAMPLE_CONFIGS, appendix_b_checks,
                                appendix_b_optimum, base_modes, gain_example_sets,
                                link_tip_stiffness)
from .registry import register
from .scorecard import agrees, claim, claims_group

__all__ = ["APPENDIX_B_RATIOS", "GAIN_EXAMPLE_CONFIGS", "table_3_1", "eq_3_25", "appendix_b",
           "gain_example_sets", "gains_examples"]


@register("table_3_1", description="Table 3.1: modes of LAURA + SARA base, complete vs "
          "Guyan-reduced, in the SARA base frame")
def table_3_1() -> pd.DataFrame:
    """Table 3.1: frequencies and unit-norm base mode shapes (``y_S0 > 0``)."""
    return base_modes().copy()


@register("eq_3_25", description="eq. 3.25: LAURA link cantilever tip stiffness")
def eq_3_25() -> pd.DataFrame:
    """eq. 3.25 from the beam element with the default link section and E."""
    return link_tip_stiffness()


@register("appendix_b", description="Appendix B: analytic (eq. B.5-B.8) vs numerical "
          "(max-min damping) optimal absorber gains, m_b = k_b = 1, both sides of m_r = 4 m_b")
def appendix_b() -> pd.DataFrame:
    """Appendix B optimum over mass ratios (``m_b = 1`` kg, ``k_b = 1`` N/m).

    ``min_damping_ratio`` and ``slowest_decay_analytic_per_s`` belong to the
    B.5-B.8 design; the numeric design maximises the least damping ratio and,
    where every pole can be made real (``m_r >= 4 m_b``), the slowest decay.
    """
    return appendix_b_optimum().copy()


@register("gains_examples", description="example P-PED and IM joint gain matrices (full and "
          "diagonal) for LAURA-SARA and OLS configurations")
def gains_examples() -> pd.DataFrame:
    """Tidy gain matrices: one row per matrix entry.

    Columns ``manipulator, method, matrices (diagonal/full), config, row, col``
    (joint names), ``p`` (Nm/rad), ``d`` (Nm s/rad).  LAURA-SARA gains are
    computed as the experimenters did (P-PED with both base translations; IM
    with the 7 % reduction), OLS gains as the simulations (no reduction).
    """
    rows = []
    for ex in gain_example_sets():
        g = ex["gains"]
        for i, ri in enumerate(g.joints):
            for j, cj in enumerate(g.joints):
                rows.append(dict(manipulator=ex["manipulator"], method=g.method,
                                 matrices="diagonal" if ex["diagonal"] else "full",
                                 config=ex["config"], row=ri, col=cj, p=g.P[i, j], d=g.D[i, j]))
    return pd.DataFrame(rows)


@claims_group("ch3.table_3_1")
def table_3_1_claims() -> list[dict]:
    """Scorecard rows of Table 3.1 (frequencies and base mode shapes)."""
    out = []
    t31 = base_modes().set_index(["laura2_deg", "mode", "model"])
    for (a, mode, model), ref in thesis.TABLE_3_1.items():
        row = t31.loc[(a, mode, model)]
        out.append(claim(f"Table 3.1 {a} deg mode {mode} {model} freq", "Table 3.1", "Hz",
                         ref[0], float(row.freq_hz), quantity="frequency", key="Table 3.1"))
        for j, c in enumerate(("x_S0", "y_S0", "theta_S0")):
            val = float(row[c])
            note, misprint = "", False
            if (a, mode, c) == (-15, 2, "x_S0"):
                note = ("sign of x_S0 printed negative; the printed K_b (eq. 6.1) makes the "
                        "printed modes 1 and 2 non-orthogonal unless x_S0 of mode 2 is positive "
                        "(see notebook C-Guyan-Reduction)")
                misprint = (agrees(abs(ref[j + 1]), abs(val), "mode_shape")
                            and np.sign(val) != np.sign(ref[j + 1]))
            out.append(claim(f"Table 3.1 {a} deg mode {mode} {model} {c}", "Table 3.1", "-",
                             ref[j + 1], val, quantity="mode_shape", misprint=misprint,
                             note=note, key="Table 3.1"))
    return out


@claims_group("ch3.eq_3_25")
def eq_3_25_claims() -> list[dict]:
    """Scorecard rows of eq. 3.25 (the link's tip stiffness)."""
    units = dict(k_xx="N/m", k_yy="N/m", k_ytheta="N/rad", k_thetatheta="Nm/rad")
    k325 = eq_3_25().iloc[0]
    return [claim(f"eq. 3.25 {c}", "eq. 3.25", units[c], ref, float(k325[c]),
                  quantity="stiffness", note="E = 70.05 GPa is implied by eq. 3.25 itself",
                  key="eq. 3.25")
            for c, ref in thesis.EQ_3_25.items()]


@claims_group("ch3.appendix_b")
def appendix_b_claims() -> list[dict]:
    """Scorecard rows of Appendix B and eq. 5.2."""
    out = []
    ab = appendix_b_optimum()
    sub = ab[ab.m_r < 4 * ab.m_b]
    rel = np.maximum(np.abs(sub.k_r_numeric / sub.k_r_analytic - 1),
                     np.abs(sub.c_r_numeric / sub.c_r_analytic - 1)).max()
    out.append(claim("App. B: B.7-B.8 gains identical to the iterative (numerical) optimum, "
                     "m_r < 4 m_b, max relative difference", "App. B.3", "-", 0.0, float(rel),
                     quantity="numerical", note="the largest relative difference of k_r and c_r"))
    chk = appendix_b_checks(30.0)
    out.append(claim("App. B: m_r = 4 m_b critically damped (least damping ratio)", "App. B.3",
                     "-", 1.0, chk["critical_min_damping_ratio"], quantity="numerical",
                     resolution=0.0,
                     note="critically damped: a least damping ratio of exactly 1"))
    over = ab[ab.m_r > 4 * ab.m_b]
    gain = float((over.slowest_decay_numeric_per_s / over.slowest_decay_analytic_per_s).min())
    out.append(claim("App. B: repeated-pole design optimal also for m_r > 4 m_b "
                     "(numeric / analytic slowest decay, minimum over ratios)",
                     "App. B.1/B.3", "-", 1.0, gain, kind="bound", resolution=0.0, error=gain > 1.01,
                     note="all poles real for m_r > 4 m_b; a triple pole decays faster than the "
                     "two double poles of eq. B.5-B.6 (notebook 03); the error verdict needs "
                     "the numeric design at least 1 % faster"))
    wrong = chk["b2_entries_differing"]
    out.append(claim("App. B: printed system matrix eq. B.2 consistent with eq. B.3 "
                     "(entries that differ from the derived matrix)", "eq. B.2", "-", 0.0,
                     float(wrong), kind="qualitative", holds=wrong == 0, misprint=wrong > 0,
                     note="sign errors in rows 3-4 of B.2; B.3 is right (notebook 03)"))
    th = 30.0
    for (name, var), v in chk["eq_5_2"].items():
        out.append(claim(f"eq. 5.2 p_{var[-1].upper()} ({name}, theta_r = {th:g} deg)",
                         "eq. 5.2", "Nm/rad", v["expected"], v["built"], quantity="identity",
                         resolution=0.0, evidence="by construction", key="eq. 5.2",
                         note="not a printed value: 'thesis' is eq. 5.2 evaluated with the "
                         "App. B k_ry, 'reproduced' the gain the code builds; checks the code"))
    return out
