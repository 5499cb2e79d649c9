"""One-off calibration of the truth model (``python -m mmlib.testbed.calibrate``).

Two steps, each an explicit fit of named physical parameters:

1. **Coupler compliance against Table 2.5.**  The four coupler stiffnesses of
   :data:`mmlib.testbed.truth.COUPLERS` (link 1 at the LAURA1 output and the
   LAURA2 input, link 2 at the LAURA2 output and the SARA base) are found by
   non-linear least squares (:func:`scipy.optimize.least_squares`, parameters
   in ``log k``) minimising the relative residuals ``f_truth / f_meas - 1`` of
   the first two undamped frequencies in configurations I-IV (8 residuals)
   against the "avg" rows of Table 2.5.  The truth model is evaluated as in
   §2.4.3: SARA locked, LAURA gains 8000 / 4000 Nm/rad as springs (eq. 2.3).
   The fit is started from several points and the best is kept.
2. **Air-bearing drag against the structural damping of §6.2.**  The
   viscous drag ``c_air_bearing`` of each air bearing (one under the LAURA
   elbow, two SARA pads, §2.2.3) is the root of
   ``mean_I-IV kappa_1 = 0.04 1/s``, where ``kappa_1 = 2 sigma_1`` is the
   strain-energy decay rate (§4.4) of the lowest closed-loop pole with SARA
   locked; §6.2 describes ``kappa = 0.04 1/s`` as "near the small observed
   structural damping from the impact experiments of Chapter 2".  Nothing
   about the active damping results (the P-PED and IM surfaces of §6.2) enters.
   Viscous friction in the harmonic drives (across the proportional gain)
   cannot be the main source: it damps the second mode several times more
   than the first (``zeta_2 > 0.01`` long before ``kappa_1`` reaches 0.04),
   against §2.4.2; the ground-referenced drag of the air films damps the
   low, large-motion first mode most, as observed.

A third, *exploratory* step tests the second suspect of §2.4.4, "a problem
with the SARA mass model" (:func:`sara_mass_variant`, :func:`fit_sara_mass`).
With SARA locked the arm SARA1-SARA3 is one rigid body on the base; turning
the shoulder by 180 deg (I/III -> II/IV) leaves its mass and its inertia about
the shoulder axis unchanged and only reverses its first moment about that axis.
So the one mass-model error that discriminates I/III from II/IV is the arm's
centre of mass, ``arm_cg_shift`` (m, added to ``r_cg`` of SARA1-SARA3; bounds
+-0.01 m, about +-7 % of the arm's 0.157 m centre-of-mass radius, the size of
unmodelled cabling and fasteners), optionally with a common inertia scale
``inertia_scale`` of SARA0-SARA3 (bounds 0.8-1.25).  Fitted jointly with the
two couplers, neither brings the largest residual below 1.4 %: the binding
residuals are the second modes of I (+) and III (-), a theta_L2 = 0 vs 45 deg
difference (the first suspect, the LAURA model).  The Table 2.5 rounding
intervals (:func:`rounding_intervals`) are +-1.0-1.2 % for the first modes but
only +-0.1-0.2 % for the second, so rounding does not explain them either.
The SARA mass parameters are therefore *not* adopted: the truth model keeps
the design's Table 2.4 masses and the records are unchanged.

The printed values are copied into :data:`mmlib.testbed.truth.CALIBRATED`;
``tests/test_testbed.py`` re-runs the fit and checks they agree.

References
----------
Van Vliet (1997), §2.4.1-2.4.4, Table 2.5, §4.4, §6.2.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, least_squares

from ..thesis import IMPACT_CONFIGS, TABLE_2_5_AVG_HZ, TABLE_2_5_GAUGES_HZ
from .truth import COUPLERS, TruthParameters, truth_frequencies, truth_model

__all__ = ["FrequencyFit", "fit_couplers", "kappa_locked", "fit_air_bearing_drag",
           "frequency_table", "main", "FITTED_COUPLERS", "KAPPA_STRUCTURAL", "MEASURED_HZ",
           "TABLE_2_5_GAUGES_HZ", "rounding_intervals", "SARA_MASS_BOUNDS", "sara_mass_variant",
           "fit_sara_mass"]

#: §6.2: "kappa = 0.04 1/s is near the small observed structural damping".
KAPPA_STRUCTURAL = 0.04
#: Table 2.5 averages in configuration order I-IV, modes 1 and 2 (Hz), shape (4, 2).
MEASURED_HZ = np.array([TABLE_2_5_AVG_HZ[c] for c in IMPACT_CONFIGS])
#: Table 2.5 per-gauge rows: config -> ((S1-S4 mode 1), (S1-S4 mode 2)) in Hz.


@dataclass
class FrequencyFit:
    """Result of :func:`fit_couplers`.

    Attributes
    ----------
    values : dict
        Fitted coupler stiffnesses (Nm/rad).
    truth_hz, design_hz, measured_hz : ndarray, shape (4, 2)
        Configurations I-IV by modes 1-2.
    residuals : ndarray, shape (4, 2)
        ``truth_hz / measured_hz - 1``.
    rms, max_abs : float
        Of the residuals.
    """

    values: dict
    truth_hz: np.ndarray
    design_hz: np.ndarray
    measured_hz: np.ndarray
    residuals: np.ndarray
    rms: float
    max_abs: float


def _freqs(tp: TruthParameters) -> np.ndarray:
    return np.array([truth_frequencies(a, params=tp) for a in IMPACT_CONFIGS.values()])


def frequency_table(params: TruthParameters | None = None) -> np.ndarray:
    """Truth-model frequencies (Hz) of configurations I-IV, shape (4, 2)."""
    return _freqs(params if params is not None else TruthParameters.calibrated())


#: Couplers fitted by default: the distal couplers of both links.  A fit of
#: all four (``which=COUPLERS``) drives the two proximal ones to rigid
#: (> 5e5 Nm/rad) without improving the residuals; see notebook T-Virtual-Test-Bed.
FITTED_COUPLERS = ("k_coupler_elbow_in", "k_coupler_sara")


def fit_couplers(base: TruthParameters | None = None, *, which=FITTED_COUPLERS,
                 starts=(1e3, 3e3, 1e4)) -> FrequencyFit:
    """Least-squares fit of the coupler stiffnesses to Table 2.5 (step 1).

    Parameters
    ----------
    base : TruthParameters, optional
        Other truth-model settings (default: the calibrated defaults); its
        coupler values are replaced.
    which : sequence of str
        Coupler fields to fit (others keep their ``base`` values; ``inf`` is rigid).
    starts : sequence of float
        Common starting stiffness of each multi-start run (Nm/rad).
    """
    base = base if base is not None else TruthParameters.calibrated()
    meas = MEASURED_HZ.ravel()

    def res(x):
        tp = replace(base, **dict(zip(which, np.exp(x))))
        return _freqs(tp).ravel() / meas - 1.0

    best = None
    for s in starts:
        sol = least_squares(res, np.full(len(which), np.log(s)), diff_step=1e-4,
                            bounds=(np.log(10.0), np.log(1e9)))
        if best is None or sol.cost < best.cost:
            best = sol
    values = dict(zip(which, np.exp(best.x)))
    tp = replace(base, **values)
    th = _freqs(tp)
    design = _freqs(TruthParameters.design_equivalent())
    r = th / MEASURED_HZ - 1.0
    return FrequencyFit(values, th, design, MEASURED_HZ.copy(), r,
                        float(np.sqrt(np.mean(r**2))), float(np.abs(r).max()))


def rounding_intervals() -> tuple[np.ndarray, np.ndarray]:
    """Interval of the unrounded Table 2.5 average consistent with the printing.

    Each printed value is rounded to 0.01 Hz, so the unrounded average lies
    within 0.005 Hz of the printed "avg" row *and* within 0.005 Hz of the mean
    of the four printed gauge rows (for IV mode 1, gauges 0.53/0.53/0.52/0.52
    and avg 0.52 give 0.520-0.525 Hz).

    Returns
    -------
    lo, hi : ndarray, shape (4, 2)
        Bounds (Hz), configurations I-IV by modes 1-2.
    """
    g = np.array([TABLE_2_5_GAUGES_HZ[c] for c in IMPACT_CONFIGS]).mean(axis=2)
    return np.maximum(MEASURED_HZ, g) - 0.005, np.minimum(MEASURED_HZ, g) + 0.005


#: Plausible bounds of the SARA mass-model corrections of :func:`sara_mass_variant`.
#: ``arm_cg_shift``: +-0.01 m, about 7 % of the 0.157 m centre-of-mass radius of
#: the 4.58 kg arm SARA1-SARA3 (Table 2.4), the scale of unmodelled cables,
#: connectors and fasteners.  ``inertia_scale``: 0.8-1.25 on the Table 2.4 I_cg.
SARA_MASS_BOUNDS = {"arm_cg_shift": (-0.01, 0.01), "inertia_scale": (0.8, 1.25)}


def sara_mass_variant(base: TruthParameters | None = None, *, arm_cg_shift: float = 0.0,
                      inertia_scale: float = 1.0) -> TruthParameters:
    """Truth parameters with a corrected SARA mass model (§2.4.4, second suspect).

    Exploratory: the test bed's truth model keeps the Table 2.4 values (see
    the module notes for why these corrections are not adopted).

    Parameters
    ----------
    base : TruthParameters, optional
        Default :meth:`TruthParameters.calibrated`.
    arm_cg_shift : float
        Added to ``r_cg`` of SARA1, SARA2 and SARA3 (m; positive outwards
        along the arm).  With SARA locked this moves the arm's centre of mass
        to the other side of the shoulder axis between I/III and II/IV.
    inertia_scale : float
        Factor on ``I_cg`` of SARA0-SARA3.
    """
    base = base if base is not None else TruthParameters.calibrated()
    d = base.design
    bodies = dict(d.bodies)
    for key in ("SARA0", "SARA1", "SARA2", "SARA3"):
        b = bodies[key]
        bodies[key] = replace(b, r_cg=b.r_cg + (arm_cg_shift if key != "SARA0" else 0.0),
                              I_cg=b.I_cg * inertia_scale)
    return replace(base, design=replace(d, bodies=bodies))


def fit_sara_mass(base: TruthParameters | None = None, *, extra=("arm_cg_shift",),
                  couplers=FITTED_COUPLERS, bounds=None, starts=(1e3, 3e3)) -> FrequencyFit:
    """Joint least-squares fit of couplers and SARA mass corrections (exploratory).

    Same residuals as :func:`fit_couplers` (8 relative frequency errors
    against the Table 2.5 averages); the coupler stiffnesses are fitted in
    ``log k`` and the fields of ``extra`` (keywords of
    :func:`sara_mass_variant`) linearly within ``bounds`` (default
    :data:`SARA_MASS_BOUNDS`).

    Returns
    -------
    FrequencyFit
        ``values`` holds the couplers and the ``extra`` fields.
    """
    base = base if base is not None else TruthParameters()
    bounds = dict(SARA_MASS_BOUNDS, **(bounds or {}))
    extra = tuple(extra)
    meas = MEASURED_HZ.ravel()
    x_nominal = {"arm_cg_shift": 0.0, "inertia_scale": 1.0}

    def params(x):
        tp = replace(base, **dict(zip(couplers, np.exp(x[:len(couplers)]))))
        return sara_mass_variant(tp, **dict(zip(extra, x[len(couplers):])))

    def res(x):
        return _freqs(params(x)).ravel() / meas - 1.0

    lo = np.r_[np.full(len(couplers), np.log(10.0)), [bounds[e][0] for e in extra]]
    hi = np.r_[np.full(len(couplers), np.log(1e9)), [bounds[e][1] for e in extra]]
    best = None
    for s in starts:
        x0 = np.r_[np.full(len(couplers), np.log(s)), [x_nominal[e] for e in extra]]
        sol = least_squares(res, np.clip(x0, lo, hi), diff_step=1e-4, bounds=(lo, hi))
        if best is None or sol.cost < best.cost:
            best = sol
    values = dict(zip(couplers, np.exp(best.x[:len(couplers)])))
    values.update(zip(extra, best.x[len(couplers):]))
    th = _freqs(params(best.x))
    design = _freqs(TruthParameters.design_equivalent())
    r = th / MEASURED_HZ - 1.0
    return FrequencyFit(values, th, design, MEASURED_HZ.copy(), r,
                        float(np.sqrt(np.mean(r**2))), float(np.abs(r).max()))


def kappa_locked(angles, params: TruthParameters | None = None) -> tuple[float, float, float]:
    """Lowest-pole ``kappa_1 = 2 sigma_1`` (1/s) and ``zeta_1, zeta_2``, SARA locked.

    The LAURA gains act as continuous springs (no control delay), as in the
    modal analysis of §2.4.3.

    Parameters
    ----------
    angles : tuple
        ``(theta_L2, theta_S1[, theta_S2, theta_S3])`` in degrees.
    """
    tp = params if params is not None else TruthParameters.calibrated()
    pl = tp.design
    plant = truth_model(*angles, sara="locked", params=tp)
    K = plant.stiffness_with_gains({"L1": pl.shoulder.P_compliant, "L2": pl.elbow.P_compliant})
    n = plant.n
    Minv = np.linalg.inv(plant.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ plant.C]])
    lam = sla.eigvals(A)
    lam = lam[lam.imag > 2 * np.pi * 0.05]
    lam = lam[np.argsort(lam.imag)]
    zeta = -lam.real / np.abs(lam)
    return float(-2 * lam[0].real), float(zeta[0]), float(zeta[1])


def fit_air_bearing_drag(base: TruthParameters | None = None, *,
                        target: float = KAPPA_STRUCTURAL) -> float:
    """Air-bearing drag (N s/m) giving mean ``kappa_1`` over I-IV equal to ``target`` (step 2)."""
    base = base if base is not None else TruthParameters.calibrated()

    def g(c):
        tp = replace(base, c_air_bearing=c)
        return np.mean([kappa_locked(a, tp)[0] for a in IMPACT_CONFIGS.values()]) - target

    return float(brentq(g, 1e-4, 1e2, xtol=1e-9, rtol=1e-12))


def main() -> int:
    """Run both steps and print the values for :data:`CALIBRATED`."""
    start = TruthParameters()
    fit = fit_couplers(start)
    print("step 1: coupler stiffness (Nm/rad), least squares against Table 2.5")
    for k, v in fit.values.items():
        print(f"  {k} = {v:.6g}")
    print("  config mode measured truth design residual_pct")
    for i, c in enumerate(IMPACT_CONFIGS):
        for m in range(2):
            print(f"  {c:>4} {m + 1} {fit.measured_hz[i, m]:.2f} {fit.truth_hz[i, m]:.4f} "
                  f"{fit.design_hz[i, m]:.4f} {100 * fit.residuals[i, m]:+.2f}")
    print(f"  rms {100 * fit.rms:.2f} %, max {100 * fit.max_abs:.2f} %")
    lo, hi = rounding_intervals()
    out = np.maximum(0.0, np.maximum(fit.truth_hz - hi, lo - fit.truth_hz)) / MEASURED_HZ
    print("  Table 2.5 rounding interval (% of avg) and residual outside it (%):")
    for i, c in enumerate(IMPACT_CONFIGS):
        print("  " + "  ".join(
            f"{c:>4}{m + 1} [{100 * (lo[i, m] / MEASURED_HZ[i, m] - 1):+.2f}, "
            f"{100 * (hi[i, m] / MEASURED_HZ[i, m] - 1):+.2f}] {100 * out[i, m]:.2f}"
            for m in range(2)))
    print("  exploratory, not adopted -- SARA mass model (§2.4.4) fitted with the couplers:")
    for extra in (("arm_cg_shift",), ("arm_cg_shift", "inertia_scale")):
        sf = fit_sara_mass(start, extra=extra)
        vals = ", ".join(f"{k} = {v:.4g}" for k, v in sf.values.items())
        print(f"    {vals}: rms {100 * sf.rms:.2f} %, max {100 * sf.max_abs:.2f} %")
    tp = replace(start, **fit.values)
    c = fit_air_bearing_drag(tp)
    print(f"step 2: c_air_bearing = {c:.6g} N s/m (mean kappa_1 = {KAPPA_STRUCTURAL} 1/s)")
    tp = replace(tp, c_air_bearing=c)
    for cfg, a in IMPACT_CONFIGS.items():
        k1, z1, z2 = kappa_locked(a, tp)
        print(f"  {cfg}: kappa_1 {k1:.4f} 1/s, zeta_1 {z1:.4f}, zeta_2 {z2:.4f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
