"""One-off calibration of the truth model (``python -m mmlib.testbed.calibrate``).

Two steps, each an explicit fit of named physical parameters:

1. **Coupler compliance and SARA mass model against Table 2.5**
   (:func:`fit_member` of :data:`ADOPTED`, test bed 1.4).  Four parameters, two for each
   suspect of §2.4.4: the rotational stiffness of the root coupler of each cantilevered
   link (link 1 at the LAURA1 output, link 2 at the LAURA2 output; "the cantilevered link
   assumption is suspect"), fitted in ``log k``, and two centre-of-mass offsets of the SARA
   mass model ("a problem with the SARA mass model"), fitted linearly within
   :data:`OFFSET_BOUNDS`: ``sara0_cg_lateral``, the sideways offset of the SARA base's
   centre of mass from the link-2 axis, and ``sara_arm_cg_shift``, a common shift of the
   SARA1-SARA3 centres of mass along the arm.  Non-linear least squares
   (:func:`scipy.optimize.least_squares`) minimises the relative residuals
   ``f_truth / f_meas - 1`` of the first two undamped frequencies in configurations I-IV
   (8 residuals) against the "avg" rows of Table 2.5.  The truth model is evaluated as in
   §2.4.3: SARA locked, LAURA gains 8000 / 4000 Nm/rad as springs (eq. 2.3).  The fit is
   started from several points (:meth:`FreeParameter.start_values`) and the best is kept.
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

Why these parameters (:data:`FAMILY` compares the placements; notebook T-Virtual-Test-Bed
shows the table).  The couplers alone leave 1.9 % (IV mode 1) and 1.7 % (III mode 2).  With
SARA locked, turning the shoulder by 180 deg (I/III -> II/IV) only reverses the arm's first
moment about the shoulder axis, so the arm shift is the mass-model error that separates I/III
from II/IV.  The residual pattern that remains separates theta_L2 = 0 from 45 deg, which
§2.4.4 reads as "problems with the LAURA model"; but with the elbow straight the locked
manipulator is mirror-symmetric about link 2, so any sideways offset acts there only at
second order and at first order once the elbow is bent.  The SARA base carries the
flotation arm whose two air pads form a tripod with the LAURA elbow bearing (§2.2.3), while
Table 2.4 gives one distance ``r_cg`` per body.

**Which couplers (issue 25).**  Test beds 1.1-1.3 put the compliance in the *distal*
couplers (link 1 at the LAURA2 input, link 2 at the SARA base; :data:`PREVIOUS_ADOPTED`,
:data:`ALTERNATIVES`): the best Table 2.5 fit (rms 0.45 %, largest 0.78 %), but with
couplers of about 500 Nm/rad, an extra flexible length of about 0.15 m per link, and the
link-2-to-SARA spring sits exactly between the damper and the structure it damps.
:data:`FAMILY` adds the other placements §2.4.4 leaves open ("unmodelled compliance in many
bodies"): couplers at the link roots only or at every harmonic-drive coupler, the gearbox
stiffness ``k_g`` of [26] (§2.3.1), the links' modulus or thickness (§2.1), SARA's lock
stiffness (§2.4.1), the SARA mass corrections alone, and combinations with at most four free
quantities.  Each quantity of :data:`FREE_PARAMETERS` has a fit box and, inside it, a
*plausible range* whose reasoning its entry states; :func:`fit_member` fits a member within
the box, so that a best fit outside the plausible range shows as such (:class:`MemberFit`:
residuals, plausibility, the averages inside their :func:`rounding_intervals`).
``calibration_band`` (:mod:`mmlib.testbed.budget`) adds the Chapter 6 numbers each implies.
The adoption rule (Chapter 2 evidence and plausibility first) picks :data:`ADOPTED`, the
link-root couplers with both SARA offsets: the only member whose fitted quantities are all
plausible (rms 0.67 %, largest 1.07 %), its shoulder coupler 4 % stiffer than
:data:`K_COUPLER_PLAUSIBLE_MIN`.  The Table 2.5 rounding intervals (:func:`rounding_intervals`)
are +-1.0-1.2 % for the first modes and only +-0.1-0.2 % for the second.

The printed values are copied into :data:`mmlib.testbed.truth.CALIBRATED`;
``tests/test_testbed.py`` re-runs the fit and checks that it reaches the same objective
and Table 2.5 residuals (within :data:`RESIDUAL_TOLERANCE`) with parameters inside
their :func:`identifiability_band`: the objective is flat along some directions, and
a re-fit on another machine may stop elsewhere in that valley (measured on an AMD EPYC for
the calibration of test bed 1.3: ``k_coupler_sara`` 545.6 against the stored 549.0 Nm/rad,
the rms residual the same to 5e-7).  :func:`stored_fit` gives the stored calibration's
residuals without a fit.

References
----------
Van Vliet (1997), §2.1, §2.3.1, §2.4.1-2.4.4, Table 2.5, §4.4, §6.2.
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
           "ALTERNATIVES", "ADOPTED", "PREVIOUS_ADOPTED", "FITTED_DISTAL", "fit_alternatives",
           "stored_fit", "RESIDUAL_TOLERANCE",
           "identifiability_band", "parameter_moves", "FreeParameter", "FREE_PARAMETERS",
           "FamilyMember", "FAMILY", "MemberFit", "fit_member", "fit_family", "assess_member",
           "member_params", "apply_values", "wider_base", "within_rounding",
           "K_COUPLER_PLAUSIBLE_MIN", "K_LOCK_PLAUSIBLE_MIN", "COUPLER_EXTRA_LENGTH_MAX_M",
           "LOCK_MODE_MIN_HZ"]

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


#: Parameters of the adopted calibration (step 1, test bed 1.4): the root coupler of each
#: cantilevered link (§2.3.1 "modelled as cantilevered beams", §2.4.4 "the cantilevered
#: link assumption is suspect": link 1 at the LAURA1 output, link 2 at the LAURA2 output) and
#: the two SARA mass-model corrections (§2.4.4 "a problem with the SARA mass model"); the
#: :data:`FAMILY` member :data:`ADOPTED`, chosen by the adoption rule (Chapter 2 evidence
#: and plausibility; :func:`mmlib.results.testbed_budget.joint_identification`).
FITTED = ("k_coupler_shoulder", "k_coupler_elbow_out", "sara0_cg_lateral", "sara_arm_cg_shift")
#: The distal couplers of each link (link 1 at the LAURA2 input, link 2 at the SARA base)
#: with both SARA corrections: the calibration of test beds 1.1-1.3 (:data:`PREVIOUS_ADOPTED`).
#: A fit of all four couplers drives the two proximal ones to rigid (> 5e5 Nm/rad) from
#: its starting point without improving the residuals; see notebook T-Virtual-Test-Bed.
FITTED_DISTAL = ("k_coupler_elbow_in", "k_coupler_sara", "sara0_cg_lateral", "sara_arm_cg_shift")
#: The two distal couplers alone (the first calibration of the test bed, max residual 1.9 %).
FITTED_COUPLERS = FITTED_DISTAL[:2]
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


def fit_table_2_5(base: TruthParameters | None = None, *, which=FITTED_DISTAL,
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
        Fields to fit (default :data:`FITTED_DISTAL`, the calibration of test beds 1.1-1.3;
        the adopted set is fitted by :func:`fit_member`): coupler stiffnesses of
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


#: Label of the adopted calibration, a wider member of :data:`FAMILY` (its fields are
#: :data:`FITTED`; fitted by :func:`fit_member`).  Test bed 1.4 adopted it by the adoption
#: rule of issue 25: among the members whose fitted quantities are all plausible
#: (:data:`FREE_PARAMETERS`), the most Table 2.5 averages within rounding, then the smallest
#: rms residual.  It replaced :data:`PREVIOUS_ADOPTED`, whose link-2-to-SARA coupler of
#: 549 Nm/rad is more compliant than :data:`K_COUPLER_PLAUSIBLE_MIN` allows.
ADOPTED = "link-root couplers + SARA offsets"
#: Label of the calibration of test beds 1.1-1.3 in :data:`ALTERNATIVES` (fields
#: :data:`FITTED_DISTAL`): the best Table 2.5 fit of the family (rms 0.45 %) but with both
#: distal couplers below the plausible stiffness.
PREVIOUS_ADOPTED = "distal couplers + both SARA offsets"
#: Parameter sets with compliance in the distal couplers, compared in notebook
#: T-Virtual-Test-Bed and by :func:`main` (label -> fields), fitted from ``TruthParameters()``
#: by :func:`fit_table_2_5`.
ALTERNATIVES = {
    "distal couplers": FITTED_COUPLERS,
    "all four couplers": COUPLERS,
    "distal couplers + SARA arm shift": FITTED_COUPLERS + ("sara_arm_cg_shift",),
    "distal couplers + SARA base lateral": FITTED_COUPLERS + ("sara0_cg_lateral",),
    PREVIOUS_ADOPTED: FITTED_DISTAL,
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
        Label -> :class:`FrequencyFit`; ``[PREVIOUS_ADOPTED]`` is the calibration of test
        beds 1.1-1.3 (the adopted one is :data:`ADOPTED`, :func:`fit_member`).
    """
    base = base if base is not None else TruthParameters()
    return {label: fit_table_2_5(base, which=which) for label, which in ALTERNATIVES.items()}


# --------------------------------------------------------------------------
# the wider calibration family (issue 25): where else the missing compliance may sit
# --------------------------------------------------------------------------

def _design_link_EI() -> float:
    """In-plane bending stiffness ``E I`` of a LAURA link in the design model (N m^2)."""
    link = TruthParameters().design.link1
    return float(link.E * link.I)


def _sara_arm_inertia() -> float:
    """Inertia of SARA1-SARA3 about the SARA shoulder axis, arm straight (kg m^2, Table 2.4)."""
    b = TruthParameters().design.bodies
    x, inertia = 0.0, 0.0
    for name in ("SARA1", "SARA2", "SARA3"):
        body = b[name]
        inertia += body.I_cg + body.mass * (x + body.r_cg) ** 2
        x += body.L
    return float(inertia)


#: Largest plausible compliance of a link coupler, as an equivalent extra flexible length of
#: the link (m).  The "standard input and output couplers" of §2.3.1 clamp the 50 x 6.35 mm
#: bar with bolts; the root rotation of a clamped bar is commonly equivalent to lengthening
#: it by about one to a few section depths (6-20 mm here).  50 mm -- the bar's width, eight
#: thicknesses, a tenth of the 0.5 m link -- is taken as the generous limit, so a coupler
#: stiffer than ``E I / 0.05 m`` (:data:`K_COUPLER_PLAUSIBLE_MIN`) is plausible.  The
#: thesis prints no coupler stiffness; this is a reading.
COUPLER_EXTRA_LENGTH_MAX_M = 0.05
#: ``E I / COUPLER_EXTRA_LENGTH_MAX_M`` of the design link (Nm/rad; about 1.5e3).
K_COUPLER_PLAUSIBLE_MIN = _design_link_EI() / COUPLER_EXTRA_LENGTH_MAX_M
#: Lowest plausible frequency of SARA's arm rocking on its mechanical locks (Hz).  §2.4.2
#: reports three DFT peaks, 0.5, 2.8 and 10.9 Hz; a lock mode between the second mode and
#: 10 Hz would have been a fourth.  With the inertia of the straight arm about the SARA
#: shoulder (:func:`_sara_arm_inertia`, Table 2.4) this bounds the lock stiffness from below
#: (:data:`K_LOCK_PLAUSIBLE_MIN`; the elbow and wrist locks carry less inertia).
LOCK_MODE_MIN_HZ = 10.0
#: ``I_arm (2 pi LOCK_MODE_MIN_HZ)^2`` (Nm/rad; about 0.6e3).
K_LOCK_PLAUSIBLE_MIN = _sara_arm_inertia() * (2 * np.pi * LOCK_MODE_MIN_HZ) ** 2


@dataclass(frozen=True)
class FreeParameter:
    """One fitted quantity of a :data:`FAMILY` member.

    Attributes
    ----------
    name : str
        A :class:`~mmlib.testbed.truth.TruthParameters` field, or a scale factor of a
        design-model number (``kg_scale``: both gearbox stiffnesses ``k_g``;
        ``kg_shoulder_scale``, ``kg_elbow_scale``: one each; ``link_E_scale``: both
        links' modulus; ``link_thickness_scale``: both links' thickness, so ``I``, ``A``
        and the mass follow).
    unit : str
    log : bool
        Fitted in ``log`` (stiffnesses, scale factors) or linearly (offsets).
    box : tuple
        Bounds of the fit, wider than ``plausible`` so that a best fit outside the
        plausible range shows as such.
    plausible : tuple
        The physically plausible range (reasoning in ``reading``).
    reading : str
        Why that range (thesis section, source).
    """

    name: str
    unit: str
    log: bool
    box: tuple
    plausible: tuple
    reading: str

    def in_range(self, value: float) -> bool:
        """Whether ``value`` lies in :attr:`plausible` (closed)."""
        lo, hi = self.plausible
        return bool(lo <= value <= hi)

    def start_values(self) -> tuple:
        """Starting values of :func:`fit_member`: a coupler at 3e3 Nm/rad, the lock at its
        nominal 1e3 Nm/rad, a scale factor at 1, an offset on both sides of zero (at a
        quarter of its plausible bounds, as :func:`fit_table_2_5` starts them)."""
        if self.name in COUPLERS:
            return (3e3,)
        if self.name == "k_lock_sara":
            return (1e3,)
        if not self.log:
            lo, hi = self.plausible
            return (0.25 * lo, 0.25 * hi)
        return (1.0,)


_INF = float("inf")
_COUPLER_READING = ("§2.3.1 'standard input and output couplers', §2.4.4 'the cantilevered "
                    "link assumption is suspect': plausible when stiffer than E I / "
                    f"{COUPLER_EXTRA_LENGTH_MAX_M:g} m (an extra flexible length of at most "
                    "the bar's width; K_COUPLER_PLAUSIBLE_MIN)")
_OFFSET_READING = "§2.4.4 'a problem with the SARA mass model'; plausible within OFFSET_BOUNDS"

#: Every quantity a :data:`FAMILY` member may fit, with its fit box and plausible range.
FREE_PARAMETERS = {
    **{f: FreeParameter(f, "Nm/rad", True, (10.0, 1e9), (K_COUPLER_PLAUSIBLE_MIN, _INF),
                        _COUPLER_READING) for f in COUPLERS},
    "sara0_cg_lateral": FreeParameter(
        "sara0_cg_lateral", "m", False, (-0.16, 0.16), OFFSET_BOUNDS["sara0_cg_lateral"],
        _OFFSET_READING + " (+-8 cm: the footprint of the SARA base and its flotation arm, "
        "§2.2.3)"),
    "sara_arm_cg_shift": FreeParameter(
        "sara_arm_cg_shift", "m", False, (-0.06, 0.06), OFFSET_BOUNDS["sara_arm_cg_shift"],
        _OFFSET_READING + " (+-3 cm: about 20 % of the arm's 0.157 m centre-of-mass radius, "
        "Table 2.4)"),
    "k_lock_sara": FreeParameter(
        "k_lock_sara", "Nm/rad", True, (1.0, 1e8), (K_LOCK_PLAUSIBLE_MIN, _INF),
        "§2.4.1 'the micro-manipulator joints were mechanically locked': a lock mode of "
        f"SARA's arm below {LOCK_MODE_MIN_HZ:g} Hz would have been a fourth DFT peak in "
        "§2.4.2 (0.5, 2.8, 10.9 Hz); K_LOCK_PLAUSIBLE_MIN"),
    **{f: FreeParameter(
        f, "-", True, (0.02, 50.0), (0.5, 1.25),
        "§2.3.1: k_g = 18000 / 10000 Nm/rad 'experimentally determined' by Wright [26]; a "
        "harmonic drive's torque-deflection curve softens at small torque (the catalogue's "
        "three-segment curves put the low-torque slope at about one half to two thirds of "
        "the high-torque one), the torque level of [26] is not printed, and an impact test "
        "loads the gearbox lightly: plausible from one half of the printed value; +25 % "
        "allows for compliance of [26]'s fixture in series with the gearbox")
       for f in ("kg_scale", "kg_shoulder_scale", "kg_elbow_scale")},
    "link_E_scale": FreeParameter(
        "link_E_scale", "-", True, (0.3, 3.0), (67.5e9 / 70.05e9, 71.0e9 / 70.05e9),
        "§2.1: 6061-T6 aluminium (Appendix A); the handbook modulus is 68.9 GPa (MIL-HDBK-5: "
        "68.3 GPa in tension, 69.6 GPa in compression) and the design model's 70.05 GPa is "
        "implied by eq. 3.25: plausible 67.5-71.0 GPa.  The modulus of wrought aluminium "
        "alloys varies by a few percent with composition and hardly with temper or working, "
        "so a 15 % deficit (59.5 GPa) is below every aluminium alloy and not plausible"),
    "link_thickness_scale": FreeParameter(
        "link_thickness_scale", "-", True, (0.7, 1.3), (1 - 0.2 / 6.35, 1 + 0.2 / 6.35),
        "§2.1: a 50 x 6.35 mm (1/4 in) bar; +-0.2 mm (about +-0.008 in, the order of the "
        "commercial thickness tolerance of 1/4 in aluminium bar, ANSI H35.2): E I within "
        "-9 / +10 % (I ~ t^3), the mass within +-3 %"),
}


def _scaled_design(tp: TruthParameters, name: str, v: float) -> TruthParameters:
    d = tp.design
    if name == "kg_scale":
        d = replace(d, shoulder=replace(d.shoulder, k_g=d.shoulder.k_g * v),
                    elbow=replace(d.elbow, k_g=d.elbow.k_g * v))
    elif name == "kg_shoulder_scale":
        d = replace(d, shoulder=replace(d.shoulder, k_g=d.shoulder.k_g * v))
    elif name == "kg_elbow_scale":
        d = replace(d, elbow=replace(d.elbow, k_g=d.elbow.k_g * v))
    elif name == "link_E_scale":
        d = replace(d, link1=replace(d.link1, E=d.link1.E * v),
                    link2=replace(d.link2, E=d.link2.E * v))
    elif name == "link_thickness_scale":
        d = replace(d, link1=replace(d.link1, thickness=d.link1.thickness * v),
                    link2=replace(d.link2, thickness=d.link2.thickness * v))
    else:
        raise ValueError(f"no free parameter {name!r}; known: {tuple(FREE_PARAMETERS)}")
    return replace(tp, design=d)


def apply_values(tp: TruthParameters, values: dict) -> TruthParameters:
    """``tp`` with the :data:`FREE_PARAMETERS` ``values`` set (fields replaced, scales applied
    to ``tp.design``; a coupler value switches ``coupler_compliance`` on)."""
    for name, v in values.items():
        if name not in FREE_PARAMETERS:
            raise ValueError(f"no free parameter {name!r}; known: {tuple(FREE_PARAMETERS)}")
        if name in COUPLERS:
            tp = replace(tp, coupler_compliance=True, **{name: float(v)})
        elif name in OFFSET_BOUNDS:
            tp = replace(tp, sara_mass_correction=True, **{name: float(v)})
        elif name == "k_lock_sara":
            tp = replace(tp, sara_lock_compliance=True, k_lock_sara=float(v))
        else:
            tp = _scaled_design(tp, name, float(v))
    return tp


def wider_base() -> TruthParameters:
    """Starting truth model of the wider members: ``TruthParameters()`` with every coupler
    rigid and no mass offsets (the lock compliance at its nominal 1000 Nm/rad), so that a
    member's fitted quantities are the only compliance or mass change it adds."""
    return replace(TruthParameters(), **{f: _INF for f in COUPLERS},
                   sara0_cg_lateral=0.0, sara_arm_cg_shift=0.0)


@dataclass(frozen=True)
class FamilyMember:
    """A named calibration of :data:`FAMILY`: the quantities it fits and its physical reading.

    ``family`` is ``"alternatives"`` (a member of :data:`ALTERNATIVES`, fitted by
    :func:`fit_table_2_5` from ``TruthParameters()``) or ``"wider"`` (issue 25, fitted by
    :func:`fit_member` from :func:`wider_base` within the boxes of :data:`FREE_PARAMETERS`).
    """

    fields: tuple
    reading: str
    family: str = "wider"


_ROOTS = ("k_coupler_shoulder", "k_coupler_elbow_out")
_LAURA_JOINTS = ("k_coupler_shoulder", "k_coupler_elbow_in", "k_coupler_elbow_out")
_OFFSETS = ("sara0_cg_lateral", "sara_arm_cg_shift")

#: The calibration family of issue 25: label -> :class:`FamilyMember`.  The members of
#: :data:`ALTERNATIVES` by reference (their fields are that dict's), then the wider members,
#: none with more free parameters than :data:`ADOPTED` (4).  Two more were measured and left
#: out of ``calibration_band`` to keep its build short (each member costs about 4 s):
#: the two gearbox stiffnesses scaled each (``kg_shoulder_scale``, ``kg_elbow_scale``) ran
#: to the edges of their box (0.08 and 48) with rms 1.58 %, largest 3.37 %; the lock with the
#: SARA offsets reached rms 5.26 %, largest 8.52 % (``k_lock_sara`` 75 Nm/rad).  Both can be
#: fitted with :func:`fit_member` after adding them here.
FAMILY = {
    **{label: FamilyMember(fields, "couplers at the link ends and/or the SARA mass model, "
                           "§2.4.4 (ALTERNATIVES)", "alternatives")
       for label, fields in ALTERNATIVES.items()},
    "link-root couplers": FamilyMember(
        _ROOTS, "compliance at the roots of the two cantilevered links only (link 1 at the "
        "LAURA1 output, link 2 at the LAURA2 output; no coupler at the LAURA2 input or the "
        "SARA base): §2.3.1 'modelled as cantilevered beams', §2.4.4"),
    "LAURA-joint couplers": FamilyMember(
        _LAURA_JOINTS, "compliance at every coupler on a harmonic-drive joint (shoulder output, "
        "elbow input and output), none between link 2 and SARA: §2.3.1, §2.4.4"),
    "gearbox k_g": FamilyMember(
        ("kg_scale",), "both harmonic-drive gearbox stiffnesses times one factor: §2.3.1 "
        "(k_g of [26]), §2.1 'more flexibility' of harmonic drives"),
    "link modulus": FamilyMember(
        ("link_E_scale",), "both links' Young's modulus scaled (bending and axial): §2.1, "
        "6061-T6"),
    "link thickness": FamilyMember(
        ("link_thickness_scale",), "both links' thickness scaled (I, A and mass follow): "
        "§2.1, 50 x 6.35 mm bar"),
    "SARA lock": FamilyMember(
        ("k_lock_sara",), "the stiffness of SARA's mechanical joint locks of §2.4.1 (it acts "
        "in the impact tests only, not in Chapter 6, where SARA's joints are servoed)"),
    "SARA offsets": FamilyMember(
        _OFFSETS, "the two SARA mass-model corrections alone, no added compliance: §2.4.4 'a "
        "problem with the SARA mass model'"),
    "link-root couplers + SARA offsets": FamilyMember(
        _ROOTS + _OFFSETS, "link-root compliance and the SARA mass model: §2.4.4's two "
        "suspects with the compliance at the cantilever roots"),
    "gearbox k_g + SARA offsets": FamilyMember(
        ("kg_scale",) + _OFFSETS, "gearbox stiffness and the SARA mass model: §2.3.1, §2.4.4"),
    "link modulus + SARA offsets": FamilyMember(
        ("link_E_scale",) + _OFFSETS, "link modulus and the SARA mass model: §2.1, §2.4.4"),
    "link modulus + gearbox k_g + SARA offsets": FamilyMember(
        ("link_E_scale", "kg_scale") + _OFFSETS, "every distributed source of §2.4.4's "
        "'compliance in many bodies' at once, with the SARA mass model"),
}


@dataclass
class MemberFit:
    """A :data:`FAMILY` member fitted to Table 2.5 (:func:`fit_member`, :func:`assess_member`).

    Attributes
    ----------
    label : str
    fit : FrequencyFit
        Residuals against Table 2.5; ``fit.values`` the fitted quantities.
    params : TruthParameters
        The fitted truth model (air-bearing drag not refitted).
    in_range : dict
        Quantity -> whether its fitted value lies in its plausible range.
    within : ndarray of bool, shape (4, 2)
        Truth frequency inside the Table 2.5 rounding interval (:func:`rounding_intervals`).
    """

    label: str
    fit: FrequencyFit
    params: TruthParameters
    in_range: dict
    within: np.ndarray

    @property
    def plausible(self) -> bool:
        """Every fitted quantity in its plausible range."""
        return all(self.in_range.values())

    @property
    def n_within(self) -> int:
        """How many of the 8 Table 2.5 averages the member reproduces within rounding."""
        return int(self.within.sum())


def within_rounding(truth_hz: np.ndarray) -> np.ndarray:
    """Whether each truth frequency (Hz, shape (4, 2)) lies in its :func:`rounding_intervals`."""
    lo, hi = rounding_intervals()
    f = np.asarray(truth_hz)
    return (f >= lo) & (f <= hi)


def member_params(label: str, values: dict) -> TruthParameters:
    """The truth model of :data:`FAMILY` member ``label`` with fitted ``values``."""
    m = FAMILY[label]
    if m.family == "alternatives":
        return replace(TruthParameters(), **values)
    return apply_values(wider_base(), values)


def assess_member(label: str, fit: FrequencyFit) -> MemberFit:
    """:class:`MemberFit` of a fit of member ``label`` (plausibility, rounding intervals)."""
    in_range = {k: FREE_PARAMETERS[k].in_range(v) for k, v in fit.values.items()}
    return MemberFit(label, fit, member_params(label, fit.values), in_range,
                     within_rounding(fit.truth_hz))


def fit_member(label: str, *, measured: np.ndarray | None = None,
               base: TruthParameters | None = None) -> MemberFit:
    """Least-squares fit of :data:`FAMILY` member ``label`` to Table 2.5.

    The same 8 relative residuals as :func:`fit_table_2_5` (SARA locked, LAURA gains as
    springs), each quantity within the fit box of :data:`FREE_PARAMETERS` (wider than its
    plausible range), stiffnesses and scales in ``log``.  Multi-start: the product of each
    quantity's :meth:`FreeParameter.start_values`; the best is kept.  A member of
    :data:`ALTERNATIVES` is fitted by :func:`fit_table_2_5` from ``TruthParameters()``,
    as :func:`fit_alternatives` does.

    Parameters
    ----------
    label : str
        A key of :data:`FAMILY`.
    measured : ndarray, shape (4, 2), optional
        Frequencies to fit (Hz); default the Table 2.5 averages (:data:`MEASURED_HZ`).
        A synthetic table tests the fit (``tests/test_calibration_family.py``).
    base : TruthParameters, optional
        Default :func:`wider_base`.

    Returns
    -------
    MemberFit
        ``within`` is all False for a synthetic ``measured`` (the rounding intervals are
        Table 2.5's).
    """
    m = FAMILY[label]
    meas = MEASURED_HZ if measured is None else np.asarray(measured, dtype=float)
    if m.family == "alternatives" and measured is None and base is None:
        return assess_member(label, fit_table_2_5(TruthParameters(), which=m.fields))
    base = wider_base() if base is None else base
    ps = [FREE_PARAMETERS[f] for f in m.fields]
    is_log = np.array([p.log for p in ps])

    def values(x):
        return {p.name: float(np.exp(v) if p.log else v) for p, v in zip(ps, x)}

    def res(x):
        return (_freqs(apply_values(base, values(x))) / meas - 1.0).ravel()

    # central differences with absolute steps, as identifiability_band takes them: the
    # truth frequencies carry noise of about 1e-8 relative, and scipy's relative steps
    # shrink with |x|, which is near 0 for a scale factor in log
    h = np.where(is_log, 1e-3, 1e-4)

    def jac(x):
        return np.column_stack([(res(x + h[i] * e) - res(x - h[i] * e)) / (2 * h[i])
                                for i, e in enumerate(np.eye(len(ps)))])

    lo = np.array([np.log(p.box[0]) if p.log else p.box[0] for p in ps])
    hi = np.array([np.log(p.box[1]) if p.log else p.box[1] for p in ps])
    best = None
    for x0 in itertools.product(*[p.start_values() for p in ps]):
        x0 = np.where(is_log, np.log(np.where(is_log, x0, 1.0)), x0)
        sol = least_squares(res, np.clip(x0, lo + h, hi - h), jac=jac, bounds=(lo, hi))
        if best is None or sol.cost < best.cost:
            best = sol
    vals = values(best.x)
    tp = apply_values(base, vals)
    th = _freqs(tp)
    r = th / meas - 1.0
    fit = FrequencyFit(vals, th, _freqs(TruthParameters.design_equivalent()), meas.copy(), r,
                       float(np.sqrt(np.mean(r**2))), float(np.abs(r).max()))
    return MemberFit(label, fit, tp, {k: FREE_PARAMETERS[k].in_range(v) for k, v in vals.items()},
                     within_rounding(th) if measured is None else np.zeros((4, 2), bool))


def fit_family(labels=None) -> dict:
    """:func:`fit_member` of each :data:`FAMILY` member (default: every ``"wider"`` one)."""
    labels = [k for k, m in FAMILY.items() if m.family == "wider"] if labels is None else labels
    return {k: fit_member(k) for k in labels}


def main() -> int:
    """Run both steps and print the values for :data:`CALIBRATED`."""
    print("step 1: least squares against Table 2.5 (8 relative residuals)")
    print("  distal-coupler alternatives (test beds 1.1-1.3): fields -> rms / max residual (%)")
    for label, alt in fit_alternatives(TruthParameters()).items():
        print(f"    {label}: rms {100 * alt.rms:.2f}, max {100 * alt.max_abs:.2f}")
    mf = fit_member(ADOPTED)
    fit = mf.fit
    print(f"  adopted: {ADOPTED} (plausible: {mf.plausible})")
    for k, v in fit.values.items():
        print(f"  {k} = {v:.6g}")
    print("  config mode measured truth design residual_pct")
    for i, c in enumerate(IMPACT_CONFIGS):
        for m in range(2):
            print(f"  {c:>4} {m + 1} {fit.measured_hz[i, m]:.2f} {fit.truth_hz[i, m]:.4f} "
                  f"{fit.design_hz[i, m]:.4f} {100 * fit.residuals[i, m]:+.2f}")
    print(f"  rms {100 * fit.rms:.2f} %, max {100 * fit.max_abs:.2f} %")
    tp = mf.params
    c = fit_air_bearing_drag(tp)
    print(f"step 2: c_air_bearing = {c:.6g} N s/m (mean kappa_1 = {KAPPA_STRUCTURAL} 1/s)")
    tp = replace(tp, c_air_bearing=c)
    for cfg, a in IMPACT_CONFIGS.items():
        k1, z1, z2 = kappa_locked(a, tp)
        print(f"  {cfg}: kappa_1 {k1:.4f} 1/s, zeta_1 {z1:.4f}, zeta_2 {z2:.4f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
