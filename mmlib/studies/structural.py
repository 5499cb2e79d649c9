"""Structural damping of LAURA-SARA's design model, and its slow strain mode: the studies.

The design model has no damping; the impact tests measured some (§2.4.2, Table 2.5).  These
studies give the LAURA-SARA results of notebook 08 (and the Chapter 6 prediction) with and
without it (:func:`mmlib.damping.structural_damping`, the readings of :data:`DAMPING`), on
the Chapter 6 prediction's cases: the 45 deg grid at both LAURA angles, diagonal P-PED and
diagonal IM with the experiments' 7 % reduction (:func:`mmlib.recipes.laura_sara_gains`,
as :func:`mmlib.studies.chapter6.predicted`):

* :func:`structural_kappa` -- the eigenvalue κ of the first-mode pole and of the slowest
  strain-carrying pole (the readings ``"first_mode"`` and ``"slowest_strain"`` of
  :data:`mmlib.kappa.READINGS`) per configuration, method and damping reading, with the
  kind of mode the slowest strain-carrying pole is (:func:`mmlib.damping.classify_mode`);
* :func:`slow_mode` -- the slowest strain-carrying pole under IM without damping, identified
  on every configuration: its frequency, where its strain and kinetic energy are (links,
  joints, SARA bodies), the coordinates that carry its motion, and how much strain energy
  each release puts into it;
* :func:`release` -- the time-history κ of the releases of Chapter 6 and of notebook 08
  (:data:`RELEASES`, §5.1.2, §6), with and without damping, at :data:`RELEASE_CONFIGS`,
  with the first-mode pole's share of the strain energy in the fit window.

The gains are designed on the undamped model, as the experimenters designed them (§6.2);
the damping enters the plant only.  The same two ratios are applied at every configuration:
Table 2.5 measured them at configurations I-IV only (``theta_L2`` 0 and 45 deg, SARA
straight or turned at the shoulder), whose per-configuration means lie within 14 % of
their mean (the fits of the records: ``zeta_1`` 0.0062-0.0075, ``zeta_2`` 0.0027-0.0035).

Read by :mod:`mmlib.results.structural`.

References
----------
Van Vliet (1997), §2.4.1-2.4.3 (Table 2.5), §3.4.2, §4.4, §5.1.2, §6.1-6.2, Chapter 7.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
import pandas as pd

from .. import damping, grids, kappa, recipes, sweeps, thesis
from ..cache import cached
from ..closedloop import STABILITY_RTOL, state_matrix
from ..gains import closed_loop
from ..modal import eig_checked
from ..models import SARA_BASE, laura_sara
from ..performance import modal_strain
from ..simulate import base_deflection_state
from . import chapter2, chapter6

__all__ = ["LAURA2_DEG", "GRID_DEG", "METHODS", "ZETA_SOURCES", "DAMPING", "RELEASES",
           "RELEASE_CONFIGS", "FIRST_MODE_SHARE_MIN", "ZERO_RATIO", "RATIO_MODES",
           "zeta_measured", "damping_matrix", "structural_kappa", "kappa_means", "slow_mode",
           "damping_ratios", "release"]

#: LAURA elbow angles of the experiments (§6.1) and the 45 deg grid of the prediction
#: (Figures 6.4-6.5; the half-open grid of :func:`mmlib.studies.chapter6.predicted`).
LAURA2_DEG = chapter6.LAURA2_DEG
GRID_DEG = grids.EXPERIMENT_DEG

#: The experiments' methods: diagonal P-PED (both base translations) and diagonal IM,
#: zeta 0.5, frequencies reduced by 7 % (§3.4.2, §6.2).
METHODS = ("pped", "im")

#: Where the damping ratios ``(zeta_1, zeta_2)`` come from:
#: ``"table_2_5"`` the eq. 2.5 fits of the impact records (the compendium's Table 2.5,
#: mean of the ``avg`` rows of configurations I-IV); ``"printed_bound"`` §2.4.2's
#: bounds, "less than 0.06 for the first mode and 0.01 for the second"
#: (:data:`mmlib.thesis.IMPACT_ZETA_BOUNDS`), the most damping the thesis allows.
ZETA_SOURCES = ("table_2_5", "printed_bound")

#: The damping readings: name -> ``(kind, beyond, zeta source)`` of
#: :func:`mmlib.damping.structural_damping` (``None``: the design model as the thesis
#: has it).  ``"modal"`` gives every mode beyond the second the second's ratio,
#: ``"modal_measured_modes"`` none; ``"rayleigh"`` is the curve through the two measured
#: ratios; ``"modal_printed_bound"`` the modal reading at §2.4.2's bounds (Rayleigh has
#: no dissipative curve through them: ``0.06 omega_1 > 0.01 omega_2``).
DAMPING = {
    "none": None,
    "modal": ("modal", "last", "table_2_5"),
    "modal_measured_modes": ("modal", "zero", "table_2_5"),
    "rayleigh": ("rayleigh", "last", "table_2_5"),
    "modal_printed_bound": ("modal", "last", "printed_bound"),
}

#: The releases of the time-history κ, name -> ``(base coordinates, their deflection)`` in
#: the Guyan shape (:func:`mmlib.simulate.base_deflection_state`, after §5.1.2): ``"ch6"``
#: the Chapter 6 prediction's, 1 cm of ``y_S0`` alone
#: (:data:`mmlib.studies.chapter6.PREDICTED_RELEASE`); ``"08"`` notebook 08's LAURA-SARA
#: release, 1 cm of ``y_S0`` with ``x_S0`` and ``theta_S0`` held at zero (the release of its
#: retuning, bound and Chapter 1 method studies).
RELEASES = {"ch6": chapter6.PREDICTED_RELEASE,
            "08": (SARA_BASE, (0.0, 0.01, 0.0))}

#: Configurations ``(theta_L2, theta_S1, theta_S2)`` (deg) of :func:`release`: two where
#: IM's slowest strain-carrying pole is a LAURA-joint mode near 8 Hz, two with SARA
#: straight or folded along link 2 (where it is a link mode), and one at each LAURA angle
#: where IM leaves the first mode almost undamped.
RELEASE_CONFIGS = ((-15.0, 45.0, -90.0), (60.0, 45.0, -90.0), (-15.0, 0.0, 0.0),
                   (60.0, -180.0, 0.0), (-15.0, 90.0, 45.0), (60.0, 90.0, 45.0))

#: A time-history κ is the first-mode pole's where that pole holds at least this share of
#: the strain energy over the fit window (:func:`release`'s flag).
FIRST_MODE_SHARE_MIN = 0.5

#: Damping ratios and strain-energy ratios below this are rounding of an exact zero
#: (``modal_measured_modes`` beyond the second mode: the projection of ``C`` on a mode it does
#: not hold, 1e-20 and less; a release that does not excite a mode: 1e-14 and less).
ZERO_RATIO = 1e-12

#: Locked modes whose damping ratio :func:`damping_ratios` lists.
RATIO_MODES = 6


def zeta_measured(source: str = "table_2_5") -> tuple[float, float]:
    """``(zeta_1, zeta_2)`` of the reading ``source`` of :data:`ZETA_SOURCES`."""
    if source == "table_2_5":
        t = chapter2.measured_frequencies()
        return float(t.zeta1.mean()), float(t.zeta2.mean())
    if source == "printed_bound":
        return tuple(float(z) for z in thesis.IMPACT_ZETA_BOUNDS)
    raise ValueError(f"source must be one of {ZETA_SOURCES}, got {source!r}")


def damping_matrix(model, reading: str):
    """``C`` of the damping reading ``reading`` (:data:`DAMPING`) on ``model``, or None."""
    spec = DAMPING[reading]
    if spec is None:
        return None
    kind, beyond, source = spec
    return damping.structural_damping(model, zeta_measured(source), kind=kind, beyond=beyond)


def _gains(method, tL2, s1, s2):
    """The Chapter 6 prediction's gains (None where diagonal IM has no real solution)."""
    try:
        return recipes.laura_sara_gains(
            method, tL2, s1, s2, 0.0, diagonal=True, zeta=recipes.IM_ZETA,
            reduction=recipes.IM_REDUCTION if method == "im" else 0.0)
    except ValueError:
        return None


@lru_cache(maxsize=None)
def _cases() -> tuple:
    """``((theta_L2, theta_S1, theta_S2, method), GainSet or None)`` of the grid."""
    return tuple(((tL2, float(s1), float(s2), m), _gains(m, tL2, s1, s2))
                 for tL2 in LAURA2_DEG for s1 in GRID_DEG for s2 in GRID_DEG for m in METHODS)


@lru_cache(maxsize=None)
def _parts(tL2, s1, s2, names):
    """Energy parts on the plant with coordinates ``names``."""
    drop = [c for c in ("theta_S1", "theta_S2", "theta_S3") if c not in names]
    return damping.laura_sara_energy_parts(tL2, s1, s2, 0.0, drop=drop)


def _pole_record(gs, C, pole, tL2, s1, s2, prefix="slow") -> dict:
    """Frequency, class, strain and kinetic shares and dominant coordinates of one pole."""
    m = gs.plant()
    A = state_matrix(m.M, m.K, C, P=gs.P, D=gs.D, idx=m.index(gs.joints))
    s, W = eig_checked(A)
    k = int(np.argmin(np.abs(s - pole)))
    v = W[:m.n, k]
    strain_p, kin_p = _parts(tL2, s1, s2, tuple(m.names))
    ss, ks = damping.mode_energy_shares(v, strain_p, kin_p)
    e_s = float(np.real(v.conj() @ m.K @ v))
    e_k = float(abs(s[k]) ** 2 * np.real(v.conj() @ m.M @ v))
    pole_share = e_s / (e_s + e_k)
    diag = np.abs(v) ** 2 * np.diag(m.M)
    diag = diag / diag.sum()
    top = np.argsort(diag)[::-1][:3]
    # κ below the resolution of the one stability tolerance is "marginal" (mmlib.closedloop)
    unresolved = -2 * s[k].real < 2 * STABILITY_RTOL * np.abs(s).max()
    out = {f"{prefix}_class": damping.classify_mode(ss, ks, pole_share),
           f"{prefix}_below_resolution": bool(unresolved),
           f"{prefix}_coordinates": ", ".join(f"{m.names[i]} {diag[i]:.2f}" for i in top)}
    for p in damping.STRAIN_PARTS:
        out[f"{prefix}_strain_share_{p}"] = ss[p]
    for p in damping.KINETIC_PARTS:
        out[f"{prefix}_kinetic_share_{p.replace(' ', '_')}"] = ks[p]
    return out


@cached
def structural_kappa() -> pd.DataFrame:
    """Eigenvalue κ of the first-mode and slowest strain-carrying poles, per damping reading.

    Returns
    -------
    DataFrame
        ``laura2_deg, theta_s1_deg, theta_s2_deg, method, damping, kappa_per_s``
        (first-mode pole), ``freq_hz``, ``kappa_slowest_per_s``, ``slowest_freq_hz``,
        ``stable``, ``slow_class`` (:func:`mmlib.damping.classify_mode` of the slowest
        strain-carrying pole), ``slow_below_resolution`` (its κ is below ``2
        STABILITY_RTOL max|s|``, the resolution of :mod:`mmlib.closedloop`: a "marginal"
        pole whose κ is not resolved); NaN and empty where diagonal IM has no real solution.
    """
    cases = _cases()
    ok = [i for i, (_, g) in enumerate(cases) if g is not None]
    gsl = [cases[i][1] for i in ok]
    rows = []
    for reading in DAMPING:
        Cs = [damping_matrix(g.plant(), reading) for g in gsl]
        first = sweeps.gain_sets_kappa(gsl, dominant="first_mode", C=Cs)
        slow = sweeps.gain_sets_kappa(gsl, dominant="slowest_strain", C=Cs)
        at = {i: j for j, i in enumerate(ok)}
        for i, ((tL2, s1, s2, meth), g) in enumerate(cases):
            row = dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2, method=meth,
                       damping=reading)
            if g is None:
                rows.append(row)
                continue
            j = at[i]
            row.update(kappa_per_s=first.kappa_per_s.iloc[j], freq_hz=first.freq_hz.iloc[j],
                       kappa_slowest_per_s=slow.kappa_per_s.iloc[j],
                       slowest_freq_hz=slow.freq_hz.iloc[j], stable=bool(first.stable.iloc[j]))
            m = g.plant()
            pk = kappa.kappa_from_poles(_loop(g, Cs[j]), m.M, m.K, dominant="slowest_strain")
            rec = _pole_record(g, Cs[j], pk.pole, tL2, s1, s2)
            row.update(slow_class=rec["slow_class"],
                       slow_below_resolution=rec["slow_below_resolution"])
            rows.append(row)
    return pd.DataFrame(rows)


def _loop(gs, C):
    """The closed loop of ``gs`` with passive damping ``C``."""
    m = gs.plant()
    return closed_loop(m.M, m.K, gs.P, gs.D, m.index(gs.joints), C)


def kappa_means(k: pd.DataFrame) -> pd.DataFrame:
    """Mean and median κ per LAURA angle, method and damping reading, over the
    configurations where every reading has a κ (``configurations`` of them)."""
    have = k.dropna(subset=["kappa_per_s", "kappa_slowest_per_s"])
    keys = ["laura2_deg", "theta_s1_deg", "theta_s2_deg", "method"]
    n = have.groupby(keys).damping.nunique()
    full = n[n == len(DAMPING)].reset_index()[keys]
    have = have.merge(full, on=keys)
    g = have.groupby(["laura2_deg", "method", "damping"], sort=False)
    out = g.agg(configurations=("kappa_per_s", "size"),
                mean_kappa_per_s=("kappa_per_s", "mean"),
                median_kappa_per_s=("kappa_per_s", "median"),
                mean_kappa_slowest_per_s=("kappa_slowest_per_s", "mean"),
                median_kappa_slowest_per_s=("kappa_slowest_per_s", "median"),
                max_kappa_slowest_per_s=("kappa_slowest_per_s", "max")).reset_index()
    return out


@cached
def slow_mode() -> pd.DataFrame:
    """IM's slowest strain-carrying pole without damping, identified on every configuration.

    Returns
    -------
    DataFrame
        ``laura2_deg, theta_s1_deg, theta_s2_deg, slow_freq_hz, slow_kappa_per_s,
        first_freq_hz, first_kappa_per_s, slow_class``, ``slow_coordinates`` (the three
        coordinates with the largest diagonal kinetic-energy share ``M_ii |v_i|^2`` and
        the shares), ``slow_strain_share_*`` (:data:`mmlib.damping.STRAIN_PARTS`),
        ``slow_kinetic_share_*`` (:data:`mmlib.damping.KINETIC_PARTS`), the same for the
        first-mode pole (``first_*``; ``*_below_resolution`` as in
        :func:`structural_kappa`), ``slow_is_first_mode`` (the two readings pick the
        same pole), and per release ``R`` of :data:`RELEASES`: ``release_strain_ratio_R``,
        the strain-energy amplitude the release puts into the slow pole over the one it
        puts into the first-mode pole (:func:`mmlib.performance.modal_strain`; below
        :data:`ZERO_RATIO` written as zero, the rounding of a release that does not excite
        the mode, as with SARA's arm along link 2 and the links' axial mode), and
        ``crossover_R_s``, the time at which the slow pole's strain energy from that release
        would overtake the first-mode pole's, ``ln(1 / ratio) / (kappa_first -
        kappa_slow)`` (0 where it holds more from the release on, NaN when it never does).
    """
    rows = []
    for (tL2, s1, s2, meth), g in _cases():
        if meth != "im" or g is None:
            continue
        m = g.plant()
        cl = g.closed_loop()
        sk = kappa.kappa_from_poles(cl, m.M, m.K, dominant="slowest_strain")
        fk = kappa.kappa_from_poles(cl, m.M, m.K, dominant="first_mode")
        row = dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2, slow_freq_hz=sk.freq_hz,
                   slow_kappa_per_s=sk.kappa, first_freq_hz=fk.freq_hz,
                   first_kappa_per_s=fk.kappa)
        row.update(_pole_record(g, None, sk.pole, tL2, s1, s2, "slow"))
        row.update(_pole_record(g, None, fk.pole, tL2, s1, s2, "first"))
        row["slow_is_first_mode"] = bool(abs(sk.pole - fk.pole) <= 1e-9 * abs(fk.pole))
        for name, (base, q0) in RELEASES.items():
            x0 = base_deflection_state(m, list(base), list(q0), rigid=g.joints)
            comps = modal_strain(cl.A, x0, m.K, m.n)
            a_slow = comps[int(np.argmin([abs(s - sk.pole) for s, _ in comps]))][1]
            a_first = comps[int(np.argmin([abs(s - fk.pole) for s, _ in comps]))][1]
            ratio = a_slow / a_first if a_first > 0 else np.nan
            if ratio < ZERO_RATIO:  # rounding of an exact zero: release and mode decoupled
                ratio = 0.0
            row[f"release_strain_ratio_{name}"] = ratio
            # when the slow pole's strain energy, exp(-kappa t) from its release amplitude,
            # would overtake the first-mode pole's (never if it is that pole or decays faster)
            gap = fk.kappa - sk.kappa
            row[f"crossover_{name}_s"] = (
                max(float(np.log(1.0 / ratio) / gap), 0.0)
                if not row["slow_is_first_mode"] and gap > 0 and ratio > 0 else np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def damping_ratios() -> pd.DataFrame:
    """Frequency and damping ratio of the first :data:`RATIO_MODES` locked modes per reading.

    The SARA-locked structure (the reference of :func:`mmlib.damping.structural_damping`)
    at :data:`RELEASE_CONFIGS` (wrist locked; :func:`mmlib.damping.passive_damping_ratios`).

    Returns
    -------
    DataFrame
        ``laura2_deg, theta_s1_deg, theta_s2_deg, damping, mode, freq_hz, zeta`` (a ratio
        below :data:`ZERO_RATIO` is written as zero).
    """
    rows = []
    for tL2, s1, s2 in RELEASE_CONFIGS:
        m = laura_sara(tL2, s1, s2, 0.0).drop(["theta_S3"])
        for reading in DAMPING:
            C = damping_matrix(m, reading)
            f, z = damping.passive_damping_ratios(m, np.zeros((m.n, m.n)) if C is None else C)
            z = np.where(np.abs(z) < ZERO_RATIO, 0.0, z)  # rounding of an exact zero
            for i in range(RATIO_MODES):
                rows.append(dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                                 damping=reading, mode=i + 1, freq_hz=f[i], zeta=z[i]))
    return pd.DataFrame(rows)


@cached
def release() -> pd.DataFrame:
    """Time-history κ of the releases (:data:`RELEASES`) with and without damping.

    At :data:`RELEASE_CONFIGS`, both methods, every reading of :data:`DAMPING`
    (:func:`mmlib.damping.release_kappa`: the window rule of the Chapter 5 and 6 tables).

    Returns
    -------
    DataFrame
        ``release, laura2_deg, theta_s1_deg, theta_s2_deg, method, damping``, the columns of
        :func:`mmlib.damping.release_kappa` and ``flag``: ``"ok"``, ``"fit refused"``
        (:func:`mmlib.kappa.fit_decay` found no decay to fit) or ``"other poles hold the
        window"`` (the first-mode pole holds less than :data:`FIRST_MODE_SHARE_MIN` of the
        strain energy at the start or the end of the fit window: the fit measures other
        poles, §4.4).
    """
    rows = []
    for (name, (base, q0)), (tL2, s1, s2), meth in itertools.product(
            RELEASES.items(), RELEASE_CONFIGS, METHODS):
        g = _gains(meth, tL2, s1, s2)
        if g is None:
            continue
        for reading in DAMPING:
            C = damping_matrix(g.plant(), reading)
            r = damping.release_kappa(g, list(base), list(q0), C=C)
            if not np.isfinite(r["kappa_fit_per_s"]):
                flag = "fit refused"
            elif min(r["first_mode_share_fit_start"], r["first_mode_share_fit_end"]) \
                    < FIRST_MODE_SHARE_MIN:
                flag = "other poles hold the window"
            else:
                flag = "ok"
            rows.append(dict(release=name, laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2,
                             method=meth, damping=reading, **r, flag=flag))
    return pd.DataFrame(rows)
