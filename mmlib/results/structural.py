"""Structural damping of the design model, and LAURA-SARA's slow strain mode.

The design model has no damping; the impact tests of §2.4 measured some (Table 2.5).  These
tables give LAURA-SARA's eigenvalue κ (Chapter 6's prediction cases: the 45 deg grid at both
LAURA angles, diagonal P-PED and diagonal IM with the 7 % reduction) with and without it,
identify the slowest strain-carrying pole IM leaves, and show what it does to the
time-history κ of the release (:mod:`mmlib.studies.structural`).

Registered tables
-----------------
``structural_damping``
    Per configuration, method and damping reading (``damping``: ``none``, ``modal``,
    ``modal_measured_modes``, ``rayleigh``, ``modal_printed_bound``;
    :data:`mmlib.studies.structural.DAMPING`): the κ of the first-mode pole
    (``kappa_per_s``, ``freq_hz``) and of the slowest strain-carrying pole
    (``kappa_slowest_per_s``, ``slowest_freq_hz``), ``stable``, and the kind of mode the
    slowest one is (``slow_class``, :func:`mmlib.damping.classify_mode`).
``structural_damping_means``
    Their means and medians per LAURA angle, method and reading, over the configurations
    where every reading has a κ.
``structural_damping_ratios``
    The damping ratio each reading gives the first six modes of the SARA-locked structure
    (the check of the option: which ζ per mode), at the release configurations.
``structural_slow_mode``
    IM's slowest strain-carrying pole without damping, on every configuration: frequency,
    κ, kind, the shares of its strain energy (links, joints) and kinetic energy (SARA
    bodies, links, LAURA joints), the coordinates that carry it, and the strain energy the
    releases put into it relative to the first-mode pole (and when it would overtake it).
``structural_beyond``, ``structural_beyond_bound``
    Every LAURA-SARA result notebook 08 prints (the ζ sweep, Den Hartog's tuning, IM
    retuning, the configuration choice, the Chapter 1 methods with their r² and process-noise
    sensitivity; ``_bound``: the best decentralised PD found) without (``value_none``) and
    with (``value_damped``) modal structural damping from Table 2.5
    (:func:`mmlib.studies.structural_beyond.beyond_comparison`), each over the
    configurations where both have it, with the κ it is stated in.
``structural_release``
    The time-history κ of the Chapter 6 prediction's release (1 cm of ``y_S0``) and of
    notebook 08's (the same with ``x_S0`` and ``theta_S0`` held) with and without damping at
    six configurations, both methods, with the first-mode pole's share of the strain energy
    at the start and end of the fit window and a flag.

Scorecard group ``structural`` (kind ``finding``).

References
----------
Van Vliet (1997), §2.4.1-2.4.3 (Table 2.5), §3.4.2, §4.4, §5.1.2, §6.1-6.2, Chapter 7.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..studies.structural import (DAMPING, LAURA2_DEG, RELEASE_CONFIGS, RELEASES,
                                  damping_ratios, kappa_means, release, slow_mode,
                                  structural_kappa, zeta_measured)
from ..studies.structural_beyond import BOUND_RESULT, beyond_comparison
from ..studies.structural_beyond import READING as BEYOND_READING
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["DAMPING", "LAURA2_DEG", "RELEASES", "RELEASE_CONFIGS", "structural_damping", "structural_damping_means", "structural_damping_ratios",
           "structural_slow_mode", "structural_release", "structural_beyond",
           "structural_beyond_bound", "structural_claims"]


@register("structural_damping", description="LAURA-SARA eigenvalue kappa (first-mode and "
          "slowest strain-carrying poles) without and with structural damping from Table 2.5 "
          "(modal, Rayleigh, the printed bounds), diagonal P-PED and IM (7 %), 45 deg grid")
def structural_damping() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method, damping, kappa_per_s, freq_hz,
    kappa_slowest_per_s, slowest_freq_hz, stable, slow_class``."""
    return structural_kappa().copy()


@register("structural_damping_means", description="Means and medians of the structural_damping "
          "kappa per LAURA angle, method and damping reading")
def structural_damping_means() -> pd.DataFrame:
    """``laura2_deg, method, damping, configurations, mean_kappa_per_s, median_kappa_per_s,
    mean_kappa_slowest_per_s, median_kappa_slowest_per_s, max_kappa_slowest_per_s``."""
    return kappa_means(structural_kappa())


@register("structural_damping_ratios", description="Damping ratio of the first six SARA-locked "
          "modes under each structural damping reading")
def structural_damping_ratios() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, damping, mode, freq_hz, zeta``."""
    return damping_ratios()


@register("structural_slow_mode", description="IM's slowest strain-carrying pole (no damping) "
          "identified: frequency, kappa, kind, strain and kinetic energy shares, coordinates, "
          "and how much of the release it carries")
def structural_slow_mode() -> pd.DataFrame:
    """See :func:`mmlib.studies.structural.slow_mode`."""
    return slow_mode().copy()


@register("structural_release", description="Time-history kappa of the Chapter 6 release with "
          "and without structural damping, with the first-mode share of the fit window")
def structural_release() -> pd.DataFrame:
    """See :func:`mmlib.studies.structural.release`."""
    return release().copy()


@register("structural_beyond", description="Notebook 08's LAURA-SARA results (zeta sweep, Den "
          "Hartog, IM retuning, configuration choice, Chapter 1 methods) without and with "
          "modal structural damping from Table 2.5, over the configurations where both have "
          "them, with the kappa each is stated in")
def structural_beyond() -> pd.DataFrame:
    """``result, quantity, laura2_deg, method, information, kappa, unit, configurations,
    value_none, value_damped`` (:func:`mmlib.studies.structural_beyond.beyond_comparison`)."""
    c = beyond_comparison(BEYOND_READING)
    return c[c.result != BOUND_RESULT].reset_index(drop=True)


@register("structural_beyond_bound", description="The best decentralised PD found on "
          "LAURA-SARA (slowest strain-carrying pole at IM's peak torque) without and with modal "
          "structural damping from Table 2.5")
def structural_beyond_bound() -> pd.DataFrame:
    """The ``structural_beyond`` columns for the best decentralised PD found."""
    c = beyond_comparison(BEYOND_READING)
    return c[c.result == BOUND_RESULT].reset_index(drop=True)


def _angles(values: dict, fmt: str = "{:.3f}") -> str:
    return ", ".join(f"{fmt.format(v)} at {a:g} deg" for a, v in values.items())


@claims_group("structural")
def structural_claims() -> list[dict]:
    """Findings of the structural-damping section of notebook 08 (kind ``finding``)."""
    out = []
    z1, z2 = zeta_measured("table_2_5")
    b1, b2 = zeta_measured("printed_bound")
    out.append(claim("Structural damping ratio of the first SARA-locked mode from the Table 2.5 "
                     "fits (mean of configurations I-IV)", "§2.4.2, Table 2.5", "-", np.nan, z1,
                     kind="finding", note=(
                         f"second mode {z2:.4f}; §2.4.2 prints only the bounds zeta_1 < {b1:g}, "
                         f"zeta_2 < {b2:g}; the impact records are the virtual test bed's, whose "
                         "air-bearing drag is calibrated to the kappa = 0.04 1/s of §6.2")))
    mean = kappa_means(structural_kappa()).set_index(["laura2_deg", "method", "damping"])
    for meth, label in (("im", "IM"), ("pped", "P-PED")):
        for col, what in (("mean_kappa_per_s", "first-mode pole"),
                          ("mean_kappa_slowest_per_s", "slowest strain-carrying pole")):
            without = {a: float(mean.loc[(a, meth, "none"), col]) for a in LAURA2_DEG}
            modal = {a: float(mean.loc[(a, meth, "modal"), col]) for a in LAURA2_DEG}
            other = {r: {a: float(mean.loc[(a, meth, r), col]) for a in LAURA2_DEG}
                     for r in DAMPING if r not in ("none", "modal")}
            n = {a: int(mean.loc[(a, meth, "modal"), "configurations"]) for a in LAURA2_DEG}
            unres = ""
            if what.startswith("slowest"):
                k = structural_kappa()
                sub = k[(k.method == meth) & k.kappa_per_s.notna()]
                unres = "; poles below the eigenvalue resolution (marginal): " + ", ".join(
                    f"{r} {int(sub[sub.damping == r].slow_below_resolution.sum())}"
                    for r in DAMPING)
            out.append(claim(
                f"LAURA-SARA {label} (design model, 45 deg grid): mean eigenvalue kappa of the "
                f"{what} with modal structural damping from Table 2.5, at theta_L2 = "
                f"{LAURA2_DEG[0]:g} deg", "§2.4.2, §6.2, Ch. 7", "1/s", np.nan,
                modal[LAURA2_DEG[0]], kind="finding", note=(
                    f"modal: {_angles(modal)}; without damping: {_angles(without)}; "
                    + "; ".join(f"{r}: {_angles(v)}" for r, v in other.items())
                    + "; configurations: " + ", ".join(f"{v} at {a:g} deg"
                                                       for a, v in n.items()) + unres)))
    s = slow_mode()
    sep = s[~s.slow_is_first_mode]
    joint = s[s.slow_class == "LAURA joint"]
    out.append(claim(
        "LAURA-SARA IM without damping: share of the configurations whose slowest "
        "strain-carrying pole is a LAURA-joint (shoulder harmonic-drive rotor) mode",
        "§2.3.1, Ch. 7", "-", np.nan, len(joint) / len(s), kind="finding", note=(
            f"{len(joint)} of {len(s)} configurations, {joint.slow_freq_hz.min():.2f}-"
            f"{joint.slow_freq_hz.max():.2f} Hz, kappa median "
            f"{joint.slow_kappa_per_s.median():.3f} 1/s (max {joint.slow_kappa_per_s.max():.3f}), "
            f"shoulder joint {joint.slow_strain_share_shoulder.mean():.2f} of its strain energy, "
            f"LAURA joints {joint.slow_kinetic_share_LAURA_joints.mean():.2f} of its kinetic "
            f"energy (means); the other kinds: "
            + ", ".join(f"{c} {int(v)}" for c, v in s.slow_class.value_counts().items()
                        if c != "LAURA joint")
            + f" (the links' axial mode, {s[s.slow_class == 'LAURA link'].slow_freq_hz.min():.0f}-"
            f"{s[s.slow_class == 'LAURA link'].slow_freq_hz.max():.0f} Hz, where SARA's arm lies "
            "along link 2)"
            + f"; on {int(s.slow_is_first_mode.sum())} configurations the slowest "
            "strain-carrying pole is the first-mode pole itself; kappa below the eigenvalue "
            f"resolution (marginal) on {int(s.slow_below_resolution.sum())}")))
    for name, what in (("ch6", "the Chapter 6 release (1 cm of y_S0)"),
                       ("08", "notebook 08's release (1 cm of y_S0, x_S0 and theta_S0 held)")):
        ratio = sep[f"release_strain_ratio_{name}"]
        cross = sep[f"crossover_{name}_s"]
        out.append(claim(
            f"LAURA-SARA IM: median strain energy {what} puts into the slowest "
            "strain-carrying pole, relative to the first-mode pole (where they differ)",
            "§5.1.2, §6.1, §4.4", "-", np.nan, float(ratio.median()), kind="finding", note=(
                f"over {len(sep)} configurations, largest {ratio.max():.3g}; the time at which "
                f"it would overtake the first-mode pole's strain energy: median "
                f"{np.nanmedian(cross):.1f} s, earliest {np.nanmin(cross):.1f} s")))
    out += _beyond_claims()
    r = release()
    key = ["release", "laura2_deg", "theta_s1_deg", "theta_s2_deg", "method"]
    idx = r.set_index(key + ["damping"])
    for name in ("ch6", "08"):
        sub = r[r.release == name]
        diffs = []
        for k, row in sub[(sub.damping == "modal") & (sub.flag == "ok")].iterrows():
            b = idx.loc[tuple(row[key]) + ("none",)]
            if b.flag != "ok":
                continue
            diffs.append(abs((row.kappa_fit_per_s - b.kappa_fit_per_s)
                             - (row.kappa_per_s - b.kappa_per_s)))
        ok = {d: int((sub[sub.damping == d].flag == "ok").sum()) for d in DAMPING}
        cases = int((sub.damping == "none").sum())
        out.append(claim(
            f"LAURA-SARA, release '{name}': time-history kappa fits that measure the "
            "first-mode pole (flag ok) with modal structural damping, of the release cases",
            "§4.4, §5.1.2, §6.2", "-", np.nan, ok["modal"] / cases, kind="finding", note=(
                f"{cases} cases (6 configurations, both methods); ok without damping "
                f"{ok['none']}, " + ", ".join(f"{d} {v}" for d, v in ok.items() if d != "none")
                + "; where both fits are ok, the largest difference between the change of "
                "the time-history kappa and that of the first-mode pole: "
                + (f"{max(diffs):.4f} 1/s over {len(diffs)} cases" if diffs else "none"))))
    return out


def _at(r) -> str:
    """Where a row of the comparison is: LAURA angle, method, information."""
    parts = [f"theta_L2 = {r.laura2_deg:g} deg" if np.isfinite(r.laura2_deg) else "",
             r.method, r.information]
    return ", ".join(p for p in parts if p)


def _pairs(rows: pd.DataFrame, fmt: str = "{:.3g}") -> str:
    return "; ".join(f"{r.quantity}{f' ({_at(r)})' if _at(r) else ''}: "
                     f"{fmt.format(r.value_none)} -> {fmt.format(r.value_damped)}"
                     for r in rows.itertuples())


def _beyond_claims() -> list[dict]:
    """One finding per LAURA-SARA result of notebook 08 with modal structural damping.

    The value is the damped one of the result's headline quantity; the note lists the
    result's other quantities without -> with damping, over the configurations where both
    readings have them (``structural_beyond``, ``structural_beyond_bound``).
    """
    c = beyond_comparison(BEYOND_READING)
    out = []
    src = "§2.4.2, Ch. 7"
    lead = "LAURA-SARA with modal structural damping from Table 2.5: "

    def q(result, quantity, laura2_deg=None, method=None, information=None):
        m = (c.result == result) & (c.quantity == quantity)
        if laura2_deg is not None:
            m &= c.laura2_deg == laura2_deg
        if method is not None:
            m &= c.method == method
        if information is not None:
            m &= c.information == information
        return c[m].iloc[0]

    res = "zeta sweep (IM, both LAURA angles)"
    z = c[c.result.isin([res, "Den Hartog tuning (IM, both LAURA angles)"])]
    h = q(res, "zeta of the largest mean kappa")
    out.append(claim(lead + "the zeta of IM's largest mean kappa (first-mode pole, zeta sweep)",
                     "§5.1.2, " + src, "-", np.nan, h.value_damped, kind="finding",
                     note=f"{int(h.configurations)} configurations; without -> with damping: "
                     + _pairs(z)))
    res = "IM retuning (eigenvalue kappa)"
    a0 = LAURA2_DEG[0]
    fp = {a: (q(res, "mean kappa at the fixed point", a).value_damped
              / q(res, "mean kappa as designed", a).value_damped) for a in LAURA2_DEG}
    out.append(claim(lead + f"IM's mean kappa at the retuning fixed point / as designed "
                     f"(first-mode pole), at theta_L2 = {a0:g} deg", "§3.4, " + src, "-",
                     np.nan, fp[a0], kind="finding", note=(
                         f"{_angles(fp)}; without -> with damping: "
                         + _pairs(c[c.result == res]))))
    res = "IM online retuning (time-history kappa, the online window)"
    h = q(res, "median time-history kappa as designed / first-mode pole kappa")
    out.append(claim(lead + "median time-history kappa of the online window / first-mode pole "
                     "kappa, IM as designed (the online retuning's releases)", "§6.2, " + src,
                     "-", np.nan, h.value_damped, kind="finding", note=(
                         f"{int(h.configurations)} releases; without -> with damping: "
                         + _pairs(c[c.result == res]))))
    res = BOUND_RESULT
    f = {a: q(res, "mean IM fraction of the best found", a).value_damped for a in LAURA2_DEG}
    out.append(claim(lead + "IM's mean fraction of the best decentralised PD found "
                     f"(slowest strain-carrying pole, IM's peak torque), at theta_L2 = {a0:g} "
                     "deg", "§5.2, " + src, "-", np.nan, f[a0], kind="finding", note=(
                         f"{_angles(f)}; without -> with damping: "
                         + _pairs(c[c.result == res]))))
    res = "configuration choice (45 deg grid)"
    ch = c[(c.result == res) & ~c.quantity.str.startswith(("regret of the CM",
                                                           "regret of the ADM"))]
    h = q(res, "kappa at the best configuration", a0, "im")
    out.append(claim(lead + f"IM's kappa at the best configuration of the 45 deg grid "
                     f"(first-mode pole), at theta_L2 = {a0:g} deg", "§4, " + src, "1/s",
                     np.nan, h.value_damped, kind="finding",
                     note="without -> with damping: " + _pairs(ch)))
    res = "Chapter 1 methods at IM's total peak joint torque"
    cm = c[(c.result == res) & (c.quantity == "mean kappa")]
    h = q(res, "mean kappa", a0, "sharf", "ideal")
    out.append(claim(lead + "Sharf's method's mean kappa at IM's total peak joint torque "
                     f"(ideal information, first-mode pole), at theta_L2 = {a0:g} deg",
                     "Ch. 1, " + src, "1/s", np.nan, h.value_damped, kind="finding", note=(
                         "over the configurations where every method has a result in both "
                         "readings; without -> with damping: " + _pairs(cm))))
    r2 = c[c.result == "prediction maps against the Chapter 1 comparison (r2)"]
    d = (r2.value_damped - r2.value_none).abs()
    w = r2.loc[d.idxmax()]
    best = {}
    for col in ("value_none", "value_damped"):
        best[col] = r2.loc[r2.groupby(["laura2_deg", "method", "information"])[col].idxmax()]
    same = (best["value_none"].quantity.to_numpy() == best["value_damped"].quantity.to_numpy())
    out.append(claim(lead + "largest change of an r2 of CM, ADM or MIM against the Chapter 1 "
                     "comparison's kappa", "§4, Ch. 1, " + src, "-", np.nan, float(d.max()),
                     kind="finding", note=(
                         f"{w.quantity} ({_at(w)}): {w.value_none:.3f} -> {w.value_damped:.3f} "
                         f"over {int(w.configurations)} configurations; the best map of each "
                         f"method, angle and information is the same with and without "
                         f"damping in {int(same.sum())} of {len(same)} cases")))
    return out

