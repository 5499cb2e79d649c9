"""One-off calibration of the truth model (``python -m mmlib.testbed.calibrate``).

Two steps, each an explicit fit of named physical parameters:

1. **Coupler compliance and SARA mass model against Table 2.5**
   (:func:`fit_table_2_5`).  Four parameters, two for each suspect of §2.4.4:
   the rotational stiffness of the distal coupler of each link (link 1 at
   the LAURA2 input, link 2 at the SARA base; "the cantilevered link
   assumption is suspect"), fitted in ``log k``, and two centre-of-mass
   offsets of the SARA mass model ("a problem with the SARA mass model"),
   fitted linearly within :data:`OFFSET_BOUNDS`: ``sara0_cg_lateral``, the
   sideways offset of the SARA base's centre of mass from the link-2 axis,
   and ``sara_arm_cg_shift``, a common shift of the SARA1-SARA3 centres of
   mass along the arm.  Non-linear least squares
   (:func:`scipy.optimize.least_squares`) minimises the relative residuals
   ``f_truth / f_meas - 1`` of the first two undamped frequencies in
   configurations I-IV (8 residuals) against the "avg" rows of Table 2.5.
   The truth model is evaluated as in §2.4.3: SARA locked, LAURA gains
   8000 / 4000 Nm/rad as springs (eq. 2.3).  The fit is started from several
   points (both signs of each offset) and the best is kept.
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

Why these parameters (:data:`ALTERNATIVES` compares the sets; notebook
T-Virtual-Test-Bed shows the table).  The couplers alone (the first
calibration of the test bed) leave 1.9 % (IV mode 1) and 1.7 % (III mode 2);
the proximal couplers fit to rigid.  With SARA locked, turning the shoulder
by 180 deg (I/III -> II/IV) only reverses the arm's first moment about the
shoulder axis, so the arm shift is the mass-model error that separates I/III
from II/IV; alone with the couplers it leaves 1.55 %.  The residual pattern
that remains separates theta_L2 = 0 from 45 deg, which §2.4.4 reads as "problems
with the LAURA model"; but with the elbow straight the locked manipulator is
mirror-symmetric about link 2, so any sideways offset acts there only at
second order and at first order once the elbow is bent.  The SARA base
carries the flotation arm whose two air pads form a tripod with the LAURA
elbow bearing (§2.2.3), while Table 2.4 gives one distance ``r_cg`` per body.
With both offsets the largest residual is 0.79 % (rms 0.45 %).  The Table 2.5
rounding intervals (:func:`rounding_intervals`) are +-1.0-1.2 % for the first
modes and only +-0.1-0.2 % for the second.

The printed values are copied into :data:`mmlib.testbed.truth.CALIBRATED`;
``tests/test_testbed.py`` re-runs the fit and checks that it reaches the same objective
and Table 2.5 residuals (within :data:`RESIDUAL_TOLERANCE`) with parameters inside
their :func:`identifiability_band`: the objective is flat along some directions, and
a re-fit on another machine stops elsewhere in that valley (measured on an AMD EPYC:
``k_coupler_sara`` 545.6 against the stored 549.0 Nm/rad, the rms residual the same to
5e-7).  :func:`stored_fit` gives the stored calibration's residuals without a fit.

References
----------
Van Vliet (1997), §2.4.1-2.4.4, Table 2.5, §4.4, §6.2.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, least_squares

from ..thesis import IMPACT_CONFIGS, TABLE_2_5_AVG_HZ, TABLE_2_5_GAUGES_HZ
from ..closedloop import state_matrix
from .truth import CALIBRATED, COUPLERS, TruthParameters, truth_frequencies, truth_model

__all__ = ["FrequencyFit", "fit_table_2_5", "kappa_locked", "fit_air_bearing_drag",
           "frequency_table", "main", "FITTED", "FITTED_COUPLERS", "OFFSET_BOUNDS",
           "KAPPA_STRUCTURAL", "MEASURED_HZ", "TABLE_2_5_GAUGES_HZ", "rounding_intervals",
           "ALTERNATIVES", "ADOPTED", "fit_alternatives", "stored_fit", "RESIDUAL_TOLERANCE",
           "identifiability_band", "parameter_moves"]

#: §6.2: "kappa = 0.04 1/s is near the small observed structural damping".
KAPPA_STRUCTURAL = 0.04
#: Table 2.5 averages in configuration order I-IV, modes 1 and 2 (Hz), shape (4, 2).
MEASURED_HZ = np.array([TABLE_2_5_AVG_HZ[c] for c in IMPACT_CONFIGS])
#: Table 2.5 per-gauge rows: config -> ((S1-S4 mode 1), (S1-S4 mode 2)) in Hz.


@dataclass
class FrequencyFit:
    """Result of :func:`fit_table_2_5`.

    Attributes
    ----------
    values : dict
        Fitted fields: coupler stiffnesses (Nm/rad), offsets (m).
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


#: Parameters fitted by default (step 1): the distal coupler of each link
#: (§2.4.4 "the cantilevered link assumption is suspect") and the two SARA
#: mass-model corrections (§2.4.4 "a problem with the SARA mass model").  A fit
#: of all four couplers drives the two proximal ones to rigid (> 5e5 Nm/rad)
#: without improving the residuals; see notebook T-Virtual-Test-Bed.
FITTED = ("k_coupler_elbow_in", "k_coupler_sara", "sara0_cg_lateral", "sara_arm_cg_shift")
#: The two couplers alone (the first calibration of the test bed, max residual 1.9 %).
FITTED_COUPLERS = FITTED[:2]
#: Bounds of the fitted centre-of-mass offsets (m).  ``sara0_cg_lateral``:
#: +-8 cm, inside the footprint of the SARA base and its flotation arm (§2.2.3);
#: ``sara_arm_cg_shift``: +-3 cm, about 20 % of the 0.157 m centre-of-mass
#: radius of the 4.58 kg arm SARA1-SARA3 (Table 2.4).
OFFSET_BOUNDS = {"sara0_cg_lateral": (-0.08, 0.08), "sara_arm_cg_shift": (-0.03, 0.03)}


def _parameterisation(base: TruthParameters, which: tuple):
    """``(is_k, params, res)`` of a fit of the fields ``which``: a coupler in ``log k``, an
    offset linearly; ``params(x)`` the truth parameters, ``res(x)`` the 8 relative
    residuals against Table 2.5 (shared by :func:`fit_table_2_5` and
    :func:`identifiability_band`)."""
    is_k = np.array([f in COUPLERS for f in which])
    base = replace(base, coupler_compliance=True,
                   sara_mass_correction=base.sara_mass_correction or not all(is_k))
    meas = MEASURED_HZ.ravel()

    def params(x):
        vals = np.where(is_k, np.exp(np.where(is_k, x, 0.0)), x)
        return replace(base, **{f: float(v) for f, v in zip(which, vals)})

    def res(x):
        return _freqs(params(x)).ravel() / meas - 1.0

    return is_k, params, res


def fit_table_2_5(base: TruthParameters | None = None, *, which=FITTED,
                  starts=(1e3, 3e3, 1e4)) -> FrequencyFit:
    """Least-squares fit of truth-model parameters to Table 2.5 (step 1).

    The residuals are the 8 relative errors ``f_truth / f_meas - 1`` of the
    first two undamped frequencies in configurations I-IV against the "avg"
    rows of Table 2.5, SARA locked and the LAURA gains 8000 / 4000 Nm/rad as
    springs (§2.4.1, §2.4.3).

    Parameters
    ----------
    base : TruthParameters, optional
        Other truth-model settings (default :meth:`TruthParameters.calibrated`);
        the fields of ``which`` are replaced.
    which : sequence of str
        Fields to fit: coupler stiffnesses of
        :data:`mmlib.testbed.truth.COUPLERS` (fitted in ``log k`` between 10
        and 1e9 Nm/rad; ``inf`` elsewhere is rigid) and centre-of-mass offsets
        of :data:`OFFSET_BOUNDS` (fitted linearly within those bounds).
    starts : sequence of float
        Common starting stiffness of each multi-start run (Nm/rad); each
        offset is started on both sides of zero, at a quarter of its bounds.

    Returns
    -------
    FrequencyFit
        ``values`` holds the fitted fields.

    References
    ----------
    Van Vliet (1997), §2.4.1-2.4.4, Table 2.5.
    """
    base = base if base is not None else TruthParameters.calibrated()
    which = tuple(which)
    for f in which:
        if f not in COUPLERS and f not in OFFSET_BOUNDS:
            raise ValueError(f"fit_table_2_5: cannot fit {f!r}; fields are "
                             f"{COUPLERS + tuple(OFFSET_BOUNDS)}")
    is_k, params, res = _parameterisation(base, which)

    lo = np.array([np.log(10.0) if k else OFFSET_BOUNDS[f][0] for f, k in zip(which, is_k)])
    hi = np.array([np.log(1e9) if k else OFFSET_BOUNDS[f][1] for f, k in zip(which, is_k)])
    offset_starts = [(0.25 * OFFSET_BOUNDS[f][0], 0.25 * OFFSET_BOUNDS[f][1])
                     for f, k in zip(which, is_k) if not k]
    best = None
    for s in starts:
        for offs in itertools.product(*offset_starts):
            x0 = np.zeros(len(which))
            x0[is_k] = np.log(s)
            x0[~is_k] = offs
            sol = least_squares(res, x0, diff_step=1e-4, bounds=(lo, hi))
            if best is None or sol.cost < best.cost:
                best = sol
    tp = params(best.x)
    values = {f: float(getattr(tp, f)) for f in which}
    th = _freqs(tp)
    design = _freqs(TruthParameters.design_equivalent())
    r = th / MEASURED_HZ - 1.0
    return FrequencyFit(values, th, design, MEASURED_HZ.copy(), r,
                        float(np.sqrt(np.mean(r**2))), float(np.abs(r).max()))


def stored_fit(params: TruthParameters | None = None) -> FrequencyFit:
    """The Table 2.5 residuals of the stored calibration (:data:`CALIBRATED`), no fit.

    Eigenvalues only, so the numbers agree across machines to rounding level,
    unlike a re-run of the optimiser (:func:`fit_table_2_5`), whose result moves
    along the flat directions of the objective (:func:`identifiability_band`).
    """
    tp = params if params is not None else TruthParameters.calibrated()
    th = _freqs(tp)
    design = _freqs(TruthParameters.design_equivalent())
    r = th / MEASURED_HZ - 1.0
    return FrequencyFit({f: float(getattr(tp, f)) for f in FITTED}, th, design,
                        MEASURED_HZ.copy(), r, float(np.sqrt(np.mean(r**2))),
                        float(np.abs(r).max()))


#: How far a Table 2.5 residual (relative frequency) may move when the fit is run again,
#: on another machine or from other starts: the objective is flat along some directions
#: and the optimiser stops anywhere in the valley.  Measured: 1.6e-4 between the stored
#: calibration and a re-fit on an AMD EPYC machine (rms residual 0.44561 % against
#: 0.44556 %); times 3, rounded up.  Below the smallest half-width of the Table 2.5
#: rounding intervals (0.07 %, II mode 2), so Table 2.5 cannot tell such fits apart.
RESIDUAL_TOLERANCE = 5e-4


def identifiability_band(fit: FrequencyFit, *, eps: float = RESIDUAL_TOLERANCE,
                         base: TruthParameters | None = None, directions: bool = False):
    """How far each fitted parameter can move before the residuals show it.

    The residuals are linearised about the fit, ``r(x + dx) = r + J dx`` (``x``:
    ``log k`` of a coupler, the offset itself in m), and the band of parameter
    ``i`` is the half-width of the projection onto ``x_i`` of the set
    ``|J dx| <= eps``: ``eps * sqrt(((J^T J)^-1)_ii)``.  With ``eps`` =
    :data:`RESIDUAL_TOLERANCE`, a parameter that moves less than its band changes no
    residual by more than a re-fit may: Table 2.5 cannot tell the two calibrations
    apart, and an optimiser on another machine may stop anywhere in it (measured:
    a re-fit moved ``k_coupler_sara`` by 0.6 % and ``sara_arm_cg_shift`` by 0.26 mm,
    0.31 and 0.57 of their bands).

    Parameters
    ----------
    fit : FrequencyFit
        A fit of :func:`fit_table_2_5` (or :func:`stored_fit`).
    eps : float
        Norm of the residual change allowed (relative frequency).
    base : TruthParameters, optional
        Other settings (default :meth:`TruthParameters.calibrated`).
    directions : bool
        Also return, per field, the move of every field that reaches the band's edge
        (``eps (J^T J)^-1 e_i / sqrt(((J^T J)^-1)_ii)``: the other parameters follow
        the valley).

    Returns
    -------
    band : dict
        Field -> half-width: relative for a coupler stiffness (of ``log k``), in m
        for an offset.
    moves : dict
        Only with ``directions``: field -> {field: move} in the same units.
    """
    base = base if base is not None else TruthParameters.calibrated()
    which = tuple(fit.values)
    is_k, _, res = _parameterisation(base, which)
    x0 = np.array([np.log(fit.values[f]) if k else fit.values[f] for f, k in zip(which, is_k)])

    # the truth frequencies carry noise of about 1e-8 relative (measured): central
    # differences with steps of 0.1 % in k and 0.1 mm keep it below 1e-4 of the slope
    h = np.where(is_k, 1e-3, 1e-4)
    J = np.column_stack([(res(x0 + h[i] * e) - res(x0 - h[i] * e)) / (2 * h[i])
                         for i, e in enumerate(np.eye(len(which)))])
    cov = np.linalg.inv(J.T @ J)
    band = {f: float(eps * np.sqrt(cov[i, i])) for i, f in enumerate(which)}
    if not directions:
        return band
    moves = {f: {g: float(eps * cov[j, i] / np.sqrt(cov[i, i])) for j, g in enumerate(which)}
             for i, f in enumerate(which)}
    return band, moves


def parameter_moves(values: dict, reference: dict | None = None) -> dict:
    """How far fitted ``values`` lie from ``reference`` (default :data:`CALIBRATED`), in the
    units of :func:`identifiability_band`: ``log(k / k_ref)`` for a coupler, the
    difference in m for an offset."""
    ref = CALIBRATED if reference is None else reference
    return {k: (float(np.log(v / ref[k])) if k in COUPLERS else float(v - ref[k]))
            for k, v in values.items()}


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
    A = state_matrix(plant.M, K, plant.C)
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


#: Label of the adopted parameter set in :data:`ALTERNATIVES` (its fields are :data:`FITTED`).
ADOPTED = "distal couplers + both SARA offsets"
#: Parameter sets compared in notebook T-Virtual-Test-Bed and by :func:`main`
#: (label -> fields).
ALTERNATIVES = {
    "distal couplers": FITTED_COUPLERS,
    "all four couplers": COUPLERS,
    "distal couplers + SARA arm shift": FITTED_COUPLERS + ("sara_arm_cg_shift",),
    "distal couplers + SARA base lateral": FITTED_COUPLERS + ("sara0_cg_lateral",),
    ADOPTED: FITTED,
}


def fit_alternatives(base: TruthParameters | None = None) -> dict:
    """:func:`fit_table_2_5` for every parameter set of :data:`ALTERNATIVES`.

    Parameters
    ----------
    base : TruthParameters, optional
        Starting truth model (default ``TruthParameters()``: no offsets, the
        couplers at their starting values).

    Returns
    -------
    dict
        Label -> :class:`FrequencyFit`; ``[ADOPTED]`` is the calibration.
    """
    base = base if base is not None else TruthParameters()
    return {label: fit_table_2_5(base, which=which) for label, which in ALTERNATIVES.items()}


def main() -> int:
    """Run both steps and print the values for :data:`CALIBRATED`."""
    start = TruthParameters()
    print("step 1: least squares against Table 2.5 (8 relative residuals)")
    print("  alternatives: fields -> rms / max residual (%)")
    fits = fit_alternatives(start)
    for label, alt in fits.items():
        print(f"    {label}: rms {100 * alt.rms:.2f}, max {100 * alt.max_abs:.2f}")
    fit = fits[ADOPTED]
    for k, v in fit.values.items():
        print(f"  {k} = {v:.6g}")
    print("  config mode measured truth design residual_pct")
    for i, c in enumerate(IMPACT_CONFIGS):
        for m in range(2):
            print(f"  {c:>4} {m + 1} {fit.measured_hz[i, m]:.2f} {fit.truth_hz[i, m]:.4f} "
                  f"{fit.design_hz[i, m]:.4f} {100 * fit.residuals[i, m]:+.2f}")
    print(f"  rms {100 * fit.rms:.2f} %, max {100 * fit.max_abs:.2f} %")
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
