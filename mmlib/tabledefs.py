"""Definitions of the derived tables behind ``python -m mmlib tables``.

Each function is registered with :func:`mmlib.tables.register` and returns a
tidy :class:`pandas.DataFrame` computed from the model (never typed in).  The
scorecard sets every reproduced number beside the thesis's printed value
(:mod:`mmlib.thesis`).

Tables of this module (thesis Chapter 2, §3.3.4, §6.2.1, Appendix C):

``table_2_6``, ``table_3_1``, ``table_6_2``, ``stiffness_6_1_to_6_4``,
``eq_3_25``, ``appendix_c``, ``appendix_c_sweep``; Chapter 3 and Appendix B:
``appendix_b``, ``gains_examples``; and ``scorecard``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd

from . import gains, msd, paths, thesis
from .modal import decouple_translations, guyan_model, modes
from .models import SARA_BASE, VS_SYSTEMS, FlexibleLink, laura_sara, vs_manipulator
from .structures import cantilever_tip_stiffness
from .tables import register

#: Grid of Appendix C (Figures C.1-C.4): SARA shoulder and elbow angles (deg).
APPENDIX_C_GRID_DEG = np.arange(-180.0, 180.0 + 1e-9, 15.0)
#: LAURA elbow angles of Figures C.1-C.4 (deg).
APPENDIX_C_LAURA2_DEG = (0.0, 45.0)
#: theta_L2 sweep of Figure C.5 (deg).
APPENDIX_C_SWEEP_DEG = np.arange(-90.0, 90.0 + 1e-9, 2.5)


def _pct(new, ref):
    return 100.0 * (np.asarray(new, float) / np.asarray(ref, float) - 1.0)


# --------------------------------------------------------------------------
# Table 2.6
# --------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _table_2_6() -> pd.DataFrame:
    from .tabledefs_impact import measured_frequencies

    measured = measured_frequencies()
    rows = []
    for cfg, (tL2, tS1) in thesis.IMPACT_CONFIGS.items():
        f = {j: modes(laura_sara(tL2, tS1, joints=j, sara="locked")).freq_hz[:2]
             for j in ("rigid", "compliant")}
        for k in (0, 1):
            meas = float(measured.loc[cfg, f"mode{k + 1}_hz"])
            printed = thesis.TABLE_2_5_AVG_HZ[cfg][k]
            rows.append(dict(config=cfg, mode=k + 1, measured_hz=meas,
                             rigid_hz=f["rigid"][k], rigid_error_pct=_pct(f["rigid"][k], meas),
                             compliant_hz=f["compliant"][k],
                             compliant_error_pct=_pct(f["compliant"][k], meas),
                             thesis_measured_hz=printed,
                             rigid_error_vs_thesis_pct=_pct(f["rigid"][k], printed),
                             compliant_error_vs_thesis_pct=_pct(f["compliant"][k], printed)))
    return pd.DataFrame(rows)


@register("table_2_6", description="Table 2.6: predicted (rigid / compliant joints) vs "
          "measured frequencies, SARA locked, configurations I-IV")
def table_2_6() -> pd.DataFrame:
    """Table 2.6 of the thesis, recomputed.

    ``measured_hz`` is the average over the four gauges of the two-mode fits of
    the impact records (``table_2_5``; the records come from the virtual test
    bed); errors are ``100 (predicted / measured - 1)``.  The ``*_vs_thesis``
    columns measure against the printed Table 2.5 averages instead, for
    comparison with the thesis's error columns and §2.4.4.
    """
    return _table_2_6().copy()


# --------------------------------------------------------------------------
# Table 3.1, Table 6.2, eq. 6.1-6.4
# --------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _table_3_1() -> pd.DataFrame:
    rows = []
    for a in (-15, 60):
        m = laura_sara(a, sara="base")
        res = {"complete": modes(m), "reduced": modes(guyan_model(m, SARA_BASE))}
        for k in (0, 1):
            for name, r in res.items():
                v = r.shape(k, SARA_BASE, sign="y_S0")
                rows.append(dict(laura2_deg=a, mode=k + 1, model=name, freq_hz=r.freq_hz[k],
                                 x_S0=v[0], y_S0=v[1], theta_S0=v[2]))
    return pd.DataFrame(rows)


@register("table_3_1", description="Table 3.1: modes of LAURA + SARA base, complete vs "
          "Guyan-reduced, in the SARA base frame")
def table_3_1() -> pd.DataFrame:
    """Table 3.1: frequencies and unit-norm base mode shapes (``y_S0 > 0``)."""
    return _table_3_1().copy()


@register("table_6_2", description="Table 6.2: first mode shape at the SARA base, SARA "
          "locked straight out")
def table_6_2() -> pd.DataFrame:
    """Table 6.2: first mode, full manipulator with SARA locked at zero."""
    rows = []
    for a in (-15, 60):
        v = modes(laura_sara(a, sara="locked")).shape(0, SARA_BASE, sign="y_S0")
        rows.append(dict(laura2_deg=a, x_S0=v[0], y_S0=v[1], theta_S0=v[2]))
    return pd.DataFrame(rows)


@lru_cache(maxsize=None)
def _stiffness() -> pd.DataFrame:
    rows = []
    for a in (-15, 0, 60):
        g = guyan_model(laura_sara(a, sara="base"), SARA_BASE)
        K = g.K
        d = decouple_translations(g.M, g.K)
        rows.append(dict(laura2_deg=a, k_xx=K[0, 0], k_xy=K[0, 1], k_xtheta=K[0, 2],
                         k_yy=K[1, 1], k_ytheta=K[1, 2], k_thetatheta=K[2, 2],
                         khat_1=d.k_hat[0], khat_2=d.k_hat[1],
                         condition_number=d.condition_number))
    return pd.DataFrame(rows)


@register("stiffness_6_1_to_6_4", description="eq. 6.1-6.4: Guyan-reduced LAURA stiffness "
          "at the SARA base, decoupled translational stiffness, condition number")
def stiffness_6_1_to_6_4() -> pd.DataFrame:
    """eq. 6.1-6.4 (units N/m, N/rad, Nm/rad; compliant joints, LAURA + SARA base)."""
    return _stiffness().copy()


@register("eq_3_25", description="eq. 3.25: LAURA link cantilever tip stiffness")
def eq_3_25() -> pd.DataFrame:
    """eq. 3.25 from the beam element with the default link section and E."""
    fl = FlexibleLink("link", 0.0, 0.0)
    K = cantilever_tip_stiffness(fl.E, fl.A, fl.I, fl.length)
    return pd.DataFrame([dict(k_xx=K[0, 0], k_yy=K[1, 1], k_ytheta=K[1, 2],
                              k_thetatheta=K[2, 2], E_pa=fl.E, length_m=fl.length)])


# --------------------------------------------------------------------------
# Appendix C
# --------------------------------------------------------------------------
def _guyan_pair(tL2, s1=0.0, s2=0.0):
    m = laura_sara(tL2, s1, s2, sara="locked")
    return modes(m).freq_hz[:2], modes(guyan_model(m, SARA_BASE)).freq_hz[:2]


@lru_cache(maxsize=None)
def _appendix_c() -> pd.DataFrame:
    rows = []
    for tL2 in APPENDIX_C_LAURA2_DEG:
        for s1 in APPENDIX_C_GRID_DEG:
            for s2 in APPENDIX_C_GRID_DEG:
                e, r = _guyan_pair(tL2, s1, s2)
                for k in (0, 1):
                    rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                                     mode=k + 1, exact_hz=e[k], reduced_hz=r[k],
                                     rel_error=r[k] / e[k] - 1.0))
    return pd.DataFrame(rows)


@register("appendix_c", description="Appendix C, Figures C.1-C.4: exact vs Guyan-reduced "
          "frequencies over the 15 deg SARA grid, theta_L2 = 0 and 45 deg")
def appendix_c() -> pd.DataFrame:
    """Exact vs reduced (onto the SARA base) first two frequencies, SARA locked.

    ``rel_error`` is ``reduced / exact - 1`` (a fraction).  The grid runs
    -180..180 deg inclusive, so the +-180 deg rows repeat one configuration
    (kept for closed surface plots like the thesis's).
    """
    return _appendix_c().copy()


@register("appendix_c_sweep", description="Appendix C, Figure C.5: exact vs reduced second "
          "frequency over theta_L2, SARA locked straight")
def appendix_c_sweep() -> pd.DataFrame:
    """Figure C.5: second frequency over a ``theta_L2`` sweep, SARA straight."""
    rows = []
    for tL2 in APPENDIX_C_SWEEP_DEG:
        e, r = _guyan_pair(tL2)
        rows.append(dict(laura2_deg=tL2, mode=2, exact_hz=e[1], reduced_hz=r[1],
                         rel_error=r[1] / e[1] - 1.0))
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------
# Chapter 3 and Appendix B
# --------------------------------------------------------------------------
#: Mass ratios m_r / m_b of the Appendix B table, both sides of m_r = 4 m_b.
APPENDIX_B_RATIOS = (0.1, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 8.0, 20.0)


@lru_cache(maxsize=None)
def _appendix_b() -> pd.DataFrame:
    rows = []
    m_b, k_b = 1.0, 1.0
    for ratio in APPENDIX_B_RATIOS:
        m_r = ratio * m_b
        a = msd.optimal_gains_analytic(m_b, m_r, k_b)
        n = msd.optimal_gains_numeric(m_b, m_r, k_b)
        rows.append(dict(m_b=m_b, m_r=m_r, k_b=k_b, regime=a.regime, k_r_analytic=a.k_r,
                         c_r_analytic=a.c_r, k_r_numeric=n.k_r, c_r_numeric=n.c_r,
                         min_damping_ratio=a.min_damping_ratio,
                         slowest_decay_analytic_per_s=a.slowest_decay_rate,
                         slowest_decay_numeric_per_s=n.slowest_decay_rate))
    return pd.DataFrame(rows)


@register("appendix_b", description="Appendix B: analytic (eq. B.5-B.8) vs numerical "
          "(max-min damping) optimal absorber gains, m_b = k_b = 1, both sides of m_r = 4 m_b")
def appendix_b() -> pd.DataFrame:
    """Appendix B optimum over mass ratios (``m_b = 1`` kg, ``k_b = 1`` N/m).

    ``min_damping_ratio`` and ``slowest_decay_analytic_per_s`` belong to the
    B.5-B.8 design; the numeric design maximises the least damping ratio and,
    where every pole can be made real (``m_r >= 4 m_b``), the slowest decay.
    """
    return _appendix_b().copy()


#: Configurations of the gain examples: (theta_S1, theta_S2) in degrees.
GAIN_EXAMPLE_CONFIGS = {"laura_sara": [(-15.0, 45.0, -90.0), (60.0, -45.0, -90.0)],
                        "ols": [(45.0, -90.0), (0.0, 90.0)]}


def gain_example_sets() -> list[dict]:
    """The gain sets behind ``gains_examples``, with their models.

    Returns
    -------
    list of dict
        Keys ``manipulator``, ``config`` (label), ``diagonal``, ``gains``
        (:class:`mmlib.gains.GainSet`) and ``model`` (the full linear model
        of that configuration, for closed loops).
    """
    from .models import ols

    out = []
    for cfg in GAIN_EXAMPLE_CONFIGS["laura_sara"]:
        label = f"theta_L2={cfg[0]:g} theta_S1={cfg[1]:g} theta_S2={cfg[2]:g}"
        model = laura_sara(*cfg)
        for meth in ("pped", "im"):
            for diagonal in (True, False):
                out.append(dict(manipulator="laura_sara", config=label, diagonal=diagonal,
                                gains=gains.laura_sara_gains(meth, *cfg, diagonal=diagonal),
                                model=model))
    for cfg in GAIN_EXAMPLE_CONFIGS["ols"]:
        label = f"theta_S1={cfg[0]:g} theta_S2={cfg[1]:g}"
        model = ols(*cfg)
        for meth in ("pped_a", "pped_b", "im"):
            for diagonal in (True, False):
                out.append(dict(manipulator="ols", config=label, diagonal=diagonal,
                                gains=gains.ols_gains(meth, *cfg, diagonal=diagonal),
                                model=model))
    return out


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


def chapter3_claims() -> list[dict]:
    """Scorecard rows for Appendix B and eq. 5.2."""
    out = []
    ab = _appendix_b()
    sub = ab[ab.m_r < 4 * ab.m_b]
    rel = np.maximum(np.abs(sub.k_r_numeric / sub.k_r_analytic - 1),
                     np.abs(sub.c_r_numeric / sub.c_r_analytic - 1)).max()
    out.append(dict(claim="App. B: B.7-B.8 gains identical to the iterative (numerical) optimum, "
                    "m_r < 4 m_b, max relative difference", source="App. B.3", unit="-",
                    thesis=0.0, reproduced=float(rel), rel_diff=np.nan,
                    verdict="reproduced" if rel <= 1e-6 else "differs",
                    note="tolerance 1e-6 relative (issue 3)"))
    crit = msd.optimal_gains_analytic(1.0, 4.0, 1.0)
    out.append(_claim("App. B: m_r = 4 m_b critically damped (least damping ratio)", "App. B.3",
                      "-", 1.0, crit.min_damping_ratio, 1e-6, absolute=True))
    over = ab[ab.m_r > 4 * ab.m_b]
    gain = float((over.slowest_decay_numeric_per_s / over.slowest_decay_analytic_per_s).min())
    out.append(dict(claim="App. B: repeated-pole design optimal also for m_r > 4 m_b "
                    "(numeric / analytic slowest decay, minimum over ratios)",
                    source="App. B.1/B.3", unit="-", thesis=1.0, reproduced=gain,
                    rel_diff=gain - 1.0, verdict="thesis error" if gain > 1.01 else "reproduced",
                    note="all poles real for m_r > 4 m_b; a triple pole decays faster than the "
                    "two double poles of eq. B.5-B.6 (notebook 03)"))
    A = msd.system_matrix(1.0, 2.0, 3.0, 0.7, 0.4)
    B = msd.printed_system_matrix_B2(1.0, 2.0, 3.0, 0.7, 0.4)
    wrong = int(np.sum(~np.isclose(A, B)))
    out.append(dict(claim="App. B: printed system matrix eq. B.2 consistent with eq. B.3 "
                    "(entries that differ from the derived matrix)", source="eq. B.2", unit="-",
                    thesis=0.0, reproduced=float(wrong), rel_diff=np.nan,
                    verdict="thesis misprint" if wrong else "reproduced",
                    note="sign errors in rows 3-4 of B.2; B.3 is right (notebook 03)"))
    for name, p in VS_SYSTEMS.items():
        th = 30.0
        k_b = vs_manipulator(name, base_only=True).K[0, 0]
        opt = msd.optimal_gains_analytic(p.m_b, p.m_r, k_b)
        for var, factor in (("pped_a", np.cos(np.radians(th)) ** 2), ("pped_b", 1.0)):
            g = gains.vs_gains(var, name, th)
            out.append(_claim(f"eq. 5.2 p_{var[-1].upper()} ({name}, theta_r = {th:g} deg)",
                              "eq. 5.2", "Nm/rad", 0.25 * opt.k_r * p.L_r**2 * factor,
                              float(g.P[0, 0]), 1e-9,
                              note="thesis value = eq. 5.2 evaluated with the App. B k_ry"))
    return out


# --------------------------------------------------------------------------
# scorecard
# --------------------------------------------------------------------------
#: Tolerances the compendium holds itself to (relative unless noted), from
#: the issue that specified each table; a claim outside is "differs".
TOLERANCES = dict(table_2_6=0.015, table_3_1_freq=0.006, table_3_1_shape_abs=0.002,
                  eq_6=0.003, condition=0.01, table_6_2_abs=0.002, eq_3_25=0.001)


def _claim(claim, source, unit, ref, val, tol, *, absolute=False, note="", verdict=None):
    rel = (val - ref) / abs(ref) if ref != 0 else np.nan
    diff = abs(val - ref) if absolute else abs(rel)
    if verdict is None:
        verdict = "reproduced" if diff <= tol else "differs"
    return dict(claim=claim, source=source, unit=unit, thesis=ref, reproduced=val,
                rel_diff=rel, verdict=verdict, note=note)


def _misprint_note_3_1():
    return ("sign of x_S0 printed negative; the printed K_b (eq. 6.1) makes the printed "
            "modes 1 and 2 non-orthogonal unless x_S0 of mode 2 is positive "
            "(see notebook C-Guyan-Reduction)")


def chapter2_claims() -> list[dict]:
    """Scorecard rows for Chapter 2, §3.3.4, §6.2.1 and Appendix C."""
    out = []
    t26 = _table_2_6().set_index(["config", "mode"])
    for (cfg, mode), ref in thesis.TABLE_2_6.items():
        for col, key in (("rigid_hz", "rigid"), ("compliant_hz", "compliant")):
            val = float(t26.loc[(cfg, mode), col])
            note, verdict = "", None
            if (cfg, mode, key) == ("II", 2, "rigid"):
                implied = ref["meas"] * (1 + ref["rigid_err"] / 100)
                note = (f"likely misprint: the printed error {ref['rigid_err']}% with measured "
                        f"{ref['meas']} Hz implies {implied:.3f} Hz, not {ref[key]} Hz")
                verdict = "thesis misprint" if abs(val / implied - 1) <= TOLERANCES["table_2_6"] \
                    else None
            out.append(_claim(f"Table 2.6 {cfg} mode {mode} {key}", "Table 2.6", "Hz", ref[key],
                              val, TOLERANCES["table_2_6"], note=note, verdict=verdict))
    t31 = _table_3_1().set_index(["laura2_deg", "mode", "model"])
    for (a, mode, model), ref in thesis.TABLE_3_1.items():
        row = t31.loc[(a, mode, model)]
        out.append(_claim(f"Table 3.1 {a} deg mode {mode} {model} freq", "Table 3.1", "Hz",
                          ref[0], float(row.freq_hz), TOLERANCES["table_3_1_freq"]))
        for j, c in enumerate(("x_S0", "y_S0", "theta_S0")):
            val = float(row[c])
            note, verdict = "", None
            if (a, mode, c) == (-15, 2, "x_S0"):
                note = _misprint_note_3_1()
                verdict = ("thesis misprint"
                           if abs(abs(val) - abs(ref[j + 1])) <= TOLERANCES["table_3_1_shape_abs"]
                           and np.sign(val) != np.sign(ref[j + 1]) else None)
            out.append(_claim(f"Table 3.1 {a} deg mode {mode} {model} {c}", "Table 3.1",
                              "-", ref[j + 1], val, TOLERANCES["table_3_1_shape_abs"],
                              absolute=True, note=note, verdict=verdict))
    t62 = table_6_2().set_index("laura2_deg")
    for a, ref in thesis.TABLE_6_2.items():
        for j, (c, u) in enumerate((("x_S0", "m"), ("y_S0", "m"), ("theta_S0", "rad"))):
            out.append(_claim(f"Table 6.2 {a} deg {c}", "Table 6.2", u, ref[j],
                              float(t62.loc[a, c]), 0.0015, absolute=True,
                              note="printed to 3 decimals: tolerance 0.0015"))
    st = _stiffness().set_index("laura2_deg")
    units = dict(k_xx="N/m", k_xy="N/m", k_xtheta="N/rad", k_yy="N/m", k_ytheta="N/rad",
                 k_thetatheta="Nm/rad")
    for a, ref in thesis.EQ_6_1_6_2.items():
        eq = "eq. 6.1" if a == -15 else "eq. 6.2"
        for c, v in ref.items():
            out.append(_claim(f"{eq} K_b {c} ({a} deg)", eq, units[c], v, float(st.loc[a, c]),
                              TOLERANCES["eq_6"]))
    for a, (k1, k2) in thesis.EQ_6_3_6_4.items():
        eq = "eq. 6.3" if a == -15 else "eq. 6.4"
        out.append(_claim(f"{eq} khat_1 ({a} deg)", eq, "N/m", k1, float(st.loc[a, "khat_1"]),
                          TOLERANCES["eq_6"]))
        out.append(_claim(f"{eq} khat_2 ({a} deg)", eq, "N/m", k2, float(st.loc[a, "khat_2"]),
                          TOLERANCES["eq_6"]))
    for a, ref in thesis.CONDITION_NUMBERS.items():
        out.append(_claim(f"condition number of K_hat ({a} deg)", "§6.2.1", "-", ref,
                          float(st.loc[a, "condition_number"]), TOLERANCES["condition"]))
    k325 = eq_3_25().iloc[0]
    for c, ref in thesis.EQ_3_25.items():
        out.append(_claim(f"eq. 3.25 {c}", "eq. 3.25", units.get(c, "N/m"), ref,
                          float(k325[c]), TOLERANCES["eq_3_25"],
                          note="E = 70.05 GPa is implied by eq. 3.25 itself"))
    ac = _appendix_c()
    for tL2, ref in thesis.APPENDIX_C["mode1_max_err_pct"].items():
        sel = ac[(ac.laura2_deg == tL2) & (ac["mode"] == 1)]
        out.append(_claim(f"App. C max mode-1 error, theta_L2 = {tL2:g} deg", "§C.2.1", "%",
                          ref, 100 * float(sel.rel_error.abs().max()), 0.05, absolute=True,
                          note="'tiny' over-estimate; agreement means |diff| <= 0.05 points"))
    for tL2, ref in thesis.APPENDIX_C["mode2_max_err_pct"].items():
        sel = ac[(ac.laura2_deg == tL2) & (ac["mode"] == 2)]
        out.append(_claim(f"App. C max mode-2 error, theta_L2 = {tL2:g} deg", "§C.2.2", "%",
                          ref, 100 * float(sel.rel_error.abs().max()), 0.1, absolute=True,
                          note="'only 0.16%'; agreement means |diff| <= 0.1 points"))
    sel = ac[(ac.laura2_deg == 0) & (ac["mode"] == 2)]
    lo, hi = thesis.APPENDIX_C["mode2_err_range_pct_at_0"]
    for lab, ref, val in (("min", lo, 100 * sel.rel_error.min()),
                          ("max", hi, 100 * sel.rel_error.max())):
        out.append(_claim(f"App. C {lab} mode-2 error, theta_L2 = 0 deg", "§C.2.2", "%", ref,
                          float(val), 1.0, absolute=True,
                          note="thesis: 'between 14% and 23%' (whole percent): |diff| <= 1 point"))
    return out


#: Column order of the scorecard.
SCORECARD_COLUMNS = ["claim", "source", "unit", "thesis", "reproduced", "rel_diff", "verdict",
                     "note"]


def claims(*parts: str) -> pd.DataFrame:
    """Scorecard rows of the named parts (all when none is named).

    Parameters
    ----------
    *parts : str
        ``"ch2"`` (Chapter 2, §3.3.4, §6.2.1, Appendix C), ``"impact"`` (the
        impact-record fits, §2.4.2), ``"ch3"`` (Appendix B, eq. 5.2), ``"maps"``
        (Chapter 4 tables), ``"ch5"``, ``"ch6"``.  Building only the parts a
        notebook shows avoids running every study.
    """
    from .tabledefs_ch5 import chapter5_claims
    from .tabledefs_ch6 import chapter6_claims
    from .tabledefs_impact import impact_claims
    from .tabledefs_maps import maps_claims

    funcs = {"ch2": chapter2_claims, "impact": impact_claims, "ch3": chapter3_claims,
             "maps": maps_claims, "ch5": chapter5_claims, "ch6": chapter6_claims}
    unknown = [p for p in parts if p not in funcs]
    if unknown:
        raise ValueError(f"unknown claim parts {unknown}; available: {list(funcs)}")
    rows = []
    for name in (parts or funcs):
        rows += funcs[name]()
    return pd.DataFrame(rows, columns=SCORECARD_COLUMNS)


@register("scorecard", description="every reproduced number beside the thesis's printed value",
          default_dir=paths.DATA_DERIVED)
def scorecard() -> pd.DataFrame:
    """All claims: ``claim, source, unit, thesis, reproduced, rel_diff, verdict, note``.

    ``rel_diff`` is ``(reproduced - thesis) / |thesis|``; the verdict uses the
    tolerance stated for each group (:data:`TOLERANCES` and the notes;
    absolute where the note says so): ``reproduced``, ``differs``,
    ``thesis misprint`` / ``thesis error`` (with the evidence in a notebook),
    or ``finding`` (a number the thesis does not state).
    """
    return claims()


# tables of Chapter 4 (prediction maps, kappa) register themselves on import
from . import tabledefs_ch5, tabledefs_ch6, tabledefs_ch7, tabledefs_impact, tabledefs_maps  # noqa: E402,F401,E501
