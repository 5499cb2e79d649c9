"""Why the test bed's Chapter 6 numbers differ: closed loops, margins, loss budget, saturation.

The records of :mod:`mmlib.testbed.experiments` come from a nonlinear,
discrete, noisy loop.  This module takes that loop apart into linear pieces
whose effect can be measured one at a time (issue 13):

* :func:`deployment_gains` -- the SARA gains of a deployment record, diagonal
  (as recorded) or full (eq. 3.24, 3.32), as 3 x 3 matrices on S1-S3 (the
  wrist held by the stiff PD gains where IM leaves it out, §3.4.2);
* :func:`truth_closed_loop` -- the truth plant under those gains in
  continuous time (LAURA gains as springs, no delay);
* :func:`discrete_closed_loop` -- the same loop as the test bed runs it
  (exact ZOH at 4000 Hz, backward-difference rate through the 51-tap FIR or
  another rate estimate of :attr:`Instruments.rate_estimate`,
  §2.5.1-2.5.2), linear (no quantisation, no torque limits): its state
  matrix, whose eigenvalues decide stability;
* :func:`delay_margin` -- the extra loop delay (same on the three SARA
  torques) at which the loop loses stability, by the generalized Nyquist
  criterion on a frequency grid, for the continuous loop or the discrete
  controller (FIR rate, ZOH as half a sample of delay);
* :func:`loss_budget` -- κ of the first-mode pole with each truth-model
  addition switched off alone and on alone over the design-equivalent plant;

(the share of recorded samples at the torque limits is read from the records
by :func:`mmlib.experiment.saturation_share`).

References
----------
Van Vliet (1997), §2.5, §3.3.4, §3.4.1-3.4.2 (eq. 3.24, 3.32), §6.1-6.2.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..kappa import kappa_from_poles
from ..closedloop import state_matrix
from ..models import SARA_JOINTS
from ..recipes import IM_REDUCTION, IM_ZETA, laura_sara_gains
from .experiments import GRID_DEG, LAURA_GAINS, TABLE_6_1, StiffPD
from .instruments import Instruments, discretise, rate_filter
from .truth import TruthParameters, truth_model

__all__ = ["GainCase", "deployment_gains", "truth_closed_loop", "discrete_closed_loop",
           "delay_margin", "sara_response", "BUDGET_ITEMS", "budget_params",
           "MATRICES"]

#: Gain-matrix structures: as recorded (``diagonal``) and as derived (``full``).
MATRICES = ("diagonal", "full")


@dataclass
class GainCase:
    """SARA gains of one configuration as the controller applies them (3 x 3, S1-S3).

    Attributes
    ----------
    P, D : ndarray, shape (3, 3)
        Damping-phase gains (Nm/rad, Nm s/rad).
    stiff_P, stiff_D : ndarray, shape (3, 3)
        The stiff PD gains of the deployment phase (§6.1).
    method, matrices : str
    """

    P: np.ndarray
    D: np.ndarray
    stiff_P: np.ndarray
    stiff_D: np.ndarray
    method: str
    matrices: str


def deployment_gains(method: str, theta_L2: float, theta_S1: float, theta_S2: float, *,
                     matrices: str = "diagonal", stiff: StiffPD | None = None,
                     decouple: bool = True) -> GainCase:
    """The SARA gains of a deployment experiment, diagonal or full.

    ``diagonal`` reproduces the recorded experiments (diagonal P-PED of §3.3.4;
    diagonal IM on S1-S2, eq. 3.33-3.39, with the wrist held by the stiff
    gains).  ``full``: the full P-PED matrices (eq. 3.24 with both base
    translations, §6.2.1) or the full IM matrices of eq. 3.32 on all three
    joints, each with the 7 % reduction for IM (§3.4.2).  ``decouple=False``:
    P-PED from ``K_b`` without decoupling the base translations (§6.2.1,
    :func:`mmlib.recipes.laura_sara_gains`).

    Raises
    ------
    ValueError
        Where diagonal IM has no real solution (eq. 3.37), or for an unknown
        ``matrices``.
    """
    if matrices not in MATRICES:
        raise ValueError(f"matrices must be one of {MATRICES}, got {matrices!r}")
    stiff = stiff or StiffPD()
    g = laura_sara_gains(method, theta_L2, theta_S1, theta_S2, 0.0,
                         diagonal=matrices == "diagonal", zeta=IM_ZETA,
                         reduction=IM_REDUCTION if method == "im" else 0.0,
                         decouple=decouple)
    idx = g.model.index(SARA_JOINTS)
    J = np.diag(g.model.M[np.ix_(idx, idx)])
    P0, D0 = stiff.gains(J)
    P1, D1 = P0.copy(), D0.copy()
    act = [SARA_JOINTS.index(nm) for nm in g.joints]
    for i in act:
        P1[i, :] = P1[:, i] = 0.0
        D1[i, :] = D1[:, i] = 0.0
    P1[np.ix_(act, act)] = g.P
    D1[np.ix_(act, act)] = g.D
    return GainCase(P1, D1, P0, D0, method, matrices)


def _plant(theta_L2, theta_S1, theta_S2, params):
    tp = params if params is not None else TruthParameters.calibrated()
    plant = truth_model(theta_L2, theta_S1, theta_S2, 0.0, sara="full", params=tp)
    K = plant.stiffness_with_gains({"L1": LAURA_GAINS[0], "L2": LAURA_GAINS[1]})
    return plant, K


def truth_closed_loop(theta_L2: float, theta_S1: float, theta_S2: float, P: np.ndarray,
                      D: np.ndarray, *, params: TruthParameters | None = None):
    """Continuous closed loop of the truth plant with SARA gains ``P, D`` (3 x 3).

    Returns
    -------
    A : ndarray
        State matrix for ``[q, q']``.
    M, K : ndarray
        Mass and structural stiffness (LAURA gains as springs, no SARA gains),
        for :func:`mmlib.kappa.kappa_from_poles`.
    """
    plant, K = _plant(theta_L2, theta_S1, theta_S2, params)
    A = state_matrix(plant.M, K, plant.C, P=P, D=D, B=plant.B[:, 2:5], E=plant.E[2:5])
    return A, plant.M, K


def discrete_closed_loop(theta_L2: float, theta_S1: float, theta_S2: float, P: np.ndarray,
                         D: np.ndarray, *, params: TruthParameters | None = None,
                         inst: Instruments | None = None):
    """State matrix of the test bed's linear discrete loop (no quantisation or limits).

    The loop of :func:`mmlib.testbed.experiments.simulate`: each 0.25 ms the
    encoders are read, LAURA gets ``P_L (ref - angle)``, SARA
    ``-P theta - D rate`` with the rate the backward difference through the
    filter of :attr:`Instruments.rate_estimate` (:func:`rate_filter`: the FIR
    by default), and the torques are held over the period (exact ZOH).  State
    ``[q, q', previous SARA angles (3), difference history (3 x taps)]``, and
    for a recursive filter (``"difference_lowpass"``) the previous rates (3)
    after them.

    Returns
    -------
    Ad : ndarray
        One-step state matrix; the loop is stable iff its spectral radius is
        below one.
    n : int
        Plant coordinates (the first ``2 n`` states are ``[q, q']``).
    """
    inst = inst or Instruments()
    return discrete_loop_matrix(discrete_plant(theta_L2, theta_S1, theta_S2, params=params,
                                               inst=inst), P, D, inst=inst)


def discrete_plant(theta_L2: float, theta_S1: float, theta_S2: float, *,
                   params: TruthParameters | None = None,
                   inst: Instruments | None = None) -> tuple:
    """The truth plant of :func:`discrete_closed_loop` discretised once (exact ZOH).

    Returns
    -------
    tuple
        ``(Phi, Gam, E)``: the one-period state transition and input matrices for
        ``[q, q']`` and the five torques (L1, L2, S1, S2, S3), and the encoder
        matrix ``E`` (5 x n), for :func:`discrete_loop_matrix` (a study that tries
        several gains or rate filters at one configuration discretises once).
    """
    inst = inst or Instruments()
    tp = params if params is not None else TruthParameters.calibrated()
    plant = truth_model(theta_L2, theta_S1, theta_S2, 0.0, sara="full", params=tp)
    Phi, Gam = discretise(plant.M, plant.C, plant.K, plant.B, inst.dt)
    return Phi, Gam, plant.E


def discrete_loop_matrix(plant: tuple, P: np.ndarray, D: np.ndarray, *,
                         inst: Instruments | None = None):
    """:func:`discrete_closed_loop` from a plant of :func:`discrete_plant`.

    Returns
    -------
    Ad : ndarray
    n : int
    """
    inst = inst or Instruments()
    Phi, Gam, E = plant
    n = Phi.shape[0] // 2
    dt = inst.dt
    taps, den = rate_filter(inst)
    if den.size > 2:
        raise ValueError(f"discrete_closed_loop: rate filter of order {den.size - 1} "
                         "(at most 1)")
    nt = taps.size
    # E (5, n): L1, L2, S1, S2, S3
    nr = 3 if den.size == 2 else 0  # the previous rates of a first-order IIR
    ns = 2 * n + 3 + 3 * nt + nr
    r0 = 2 * n + 3 + 3 * nt  # first previous-rate state
    # torque w = F z (5 x ns)
    F = np.zeros((5, ns))
    F[:2, :n] = -np.diag(LAURA_GAINS) @ E[:2]
    # rate_j = taps[0] (E_j q - prev_j)/dt + sum_{i>=1} taps[i] buf_old[j, i-1]
    R = np.zeros((3, ns))
    R[:, :n] = taps[0] * E[2:5] / dt
    R[:, 2 * n:2 * n + 3] = -taps[0] * np.eye(3) / dt
    for j in range(3):
        for i in range(1, nt):
            R[j, 2 * n + 3 + j * nt + (i - 1)] = taps[i]
    if nr:  # rate += -a[1] rate_prev
        R[:, r0:r0 + 3] = -den[1] * np.eye(3)
    F[2:5] = -P @ np.hstack([E[2:5], np.zeros((3, ns - n))]) - D @ R
    Ad = np.zeros((ns, ns))
    Ad[:2 * n, :2 * n] = Phi
    Ad[:2 * n] += Gam @ F
    Ad[2 * n:2 * n + 3, :n] = E[2:5]  # prev <- current angles
    for j in range(3):
        b = 2 * n + 3 + j * nt
        Ad[b, :n] = E[2 + j] / dt
        Ad[b, 2 * n + j] = -1.0 / dt
        for i in range(1, nt):
            Ad[b + i, b + i - 1] = 1.0
    if nr:  # rate_prev <- this step's rate
        Ad[r0:r0 + 3] = R
    return Ad, n


def rate_filter_response(inst: Instruments, zinv: np.ndarray) -> np.ndarray:
    """Frequency response ``B(z^-1) / A(z^-1)`` of the rate filter at ``zinv = z^-1``.

    The filter of :func:`mmlib.testbed.instruments.rate_filter` that acts on the
    backward difference (the difference itself is not included).
    """
    b, a = rate_filter(inst)
    zinv = np.asarray(zinv, complex)
    return np.polyval(b[::-1], zinv) / np.polyval(a[::-1], zinv)  # sum b[i] z^-i / sum a[i] z^-i


def spectral_radius(Ad: np.ndarray) -> float:
    """Largest eigenvalue modulus of a discrete state matrix."""
    return float(np.abs(np.linalg.eigvals(Ad)).max())


#: Frequency grid of :func:`delay_margin` (rad/s): 0.01-2000 Hz.
MARGIN_OMEGA = 2 * np.pi * np.logspace(-2, np.log10(2000.0), 1500)


def sara_response(theta_L2: float, theta_S1: float, theta_S2: float, *,
                  params: TruthParameters | None = None,
                  omega: np.ndarray | None = None) -> np.ndarray:
    """Frequency response of the truth plant from the SARA torques to the SARA angles.

    ``G(j w) = E_S (K - w^2 M + j w C)^-1 B_S`` with the LAURA gains as springs, the plant
    of :func:`delay_margin`, on ``omega`` (rad/s; default :data:`MARGIN_OMEGA`).  It does
    not depend on the SARA gains: compute it once per configuration and pass it to
    :func:`delay_margin` as ``response`` for every gain set there.

    Returns
    -------
    ndarray, complex, shape (len(omega), 3, 3)
    """
    plant, K = _plant(theta_L2, theta_S1, theta_S2, params)
    w = MARGIN_OMEGA if omega is None else np.asarray(omega, float)
    Bs, Es = plant.B[:, 2:5], plant.E[2:5]
    Z = (-w[:, None, None] ** 2 * plant.M[None] + 1j * w[:, None, None] * plant.C[None]
         + K[None])
    X = np.linalg.solve(Z, np.broadcast_to(Bs, (w.size,) + Bs.shape).astype(complex))
    return Es[None] @ X  # (nw, 3, 3)


def delay_margin(theta_L2: float, theta_S1: float, theta_S2: float, P: np.ndarray,
                 D: np.ndarray, *, params: TruthParameters | None = None,
                 controller: str = "continuous", inst: Instruments | None = None,
                 omega: np.ndarray | None = None,
                 response: np.ndarray | None = None) -> float:
    """Smallest extra delay (s) on the SARA torques that destabilises the loop.

    Generalized Nyquist: with the same delay ``tau`` on the three SARA
    torques, the loop ``det(I + exp(-j w tau) L(j w)) = 0`` first loses
    stability where an eigenvalue of the loop transfer ``L = G C`` has unit
    modulus and ``w tau = angle(lambda) - pi (mod 2 pi)``.  ``G`` is the
    truth plant from SARA torques to SARA angles (LAURA gains as springs);
    ``C(jw) = P + D jw`` (``continuous``) or ``P + D R(e^{jwT}) e^{-jwT/2}``
    with ``R`` the backward difference through the rate filter
    (:func:`mmlib.testbed.instruments.rate_filter`) and the ZOH as
    half a sample (``discrete``; valid well below the 2000 Hz Nyquist
    frequency).  Assumes the undelayed loop is stable (check first).

    ``response``: :func:`sara_response` of this configuration, parameters and ``omega``,
    computed once for several gain sets (the same numbers as computing it here).

    Returns
    -------
    float
        The delay margin (s); ``inf`` where no eigenvalue reaches unit modulus
        on the grid.
    """
    inst = inst or Instruments()
    w = MARGIN_OMEGA if omega is None else np.asarray(omega, float)
    G = (sara_response(theta_L2, theta_S1, theta_S2, params=params, omega=w)
         if response is None else response)
    if G.shape != (w.size, 3, 3):
        raise ValueError(f"delay_margin: response of shape {G.shape} for {w.size} frequencies")
    if controller == "continuous":
        rate = 1j * w
        zoh = np.ones_like(w, dtype=complex)
    elif controller == "discrete":
        T = inst.dt
        zinv = np.exp(-1j * w * T)
        rate = (1 - zinv) / T * rate_filter_response(inst, zinv)
        zoh = np.exp(-0.5j * w * T)
    else:
        raise ValueError(f"controller must be 'continuous' or 'discrete', got {controller!r}")
    C = (P[None] + D[None] * rate[:, None, None]) * zoh[:, None, None]
    lam = np.linalg.eigvals(G @ C)
    lam = np.take_along_axis(lam, np.argsort(np.abs(lam), axis=1), axis=1)
    mag = np.abs(lam)
    best = np.inf
    for k in range(lam.shape[1]):
        s = np.sign(mag[:, k] - 1.0)
        hits = np.nonzero(s[:-1] * s[1:] < 0)[0]
        for h in hits:
            f = (1.0 - mag[h, k]) / (mag[h + 1, k] - mag[h, k])
            wc = w[h] + f * (w[h + 1] - w[h])
            ph = np.angle(lam[h, k] * (1 - f) + lam[h + 1, k] * f)
            tau = np.mod(ph - np.pi, 2 * np.pi) / wc
            best = min(best, tau)
    return float(best)


def first_mode_kappa(theta_L2, theta_S1, theta_S2, P, D, *, params=None) -> tuple[float, complex]:
    """κ (1/s) and pole of the first-mode pole of :func:`truth_closed_loop`."""
    A, M, K = truth_closed_loop(theta_L2, theta_S1, theta_S2, P, D, params=params)
    pk = kappa_from_poles(A, M, K)
    return pk.kappa, pk.pole


def discrete_kappa(theta_L2, theta_S1, theta_S2, P, D, *, params=None,
                   inst: Instruments | None = None) -> tuple[float, float]:
    """κ (1/s) of the discrete loop's first-mode pole and the loop's spectral radius.

    The first-mode pole is the discrete eigenvalue nearest ``exp(s dt)`` of the
    continuous first-mode pole ``s``; ``kappa = -2 Re(log z) / dt``.
    """
    inst = inst or Instruments()
    _, s = first_mode_kappa(theta_L2, theta_S1, theta_S2, P, D, params=params)
    Ad, _ = discrete_closed_loop(theta_L2, theta_S1, theta_S2, P, D, params=params, inst=inst)
    z = np.linalg.eigvals(Ad)
    target = np.exp(s * inst.dt)
    zz = z[np.argmin(np.abs(z - target))]
    return float(-2 * np.log(np.abs(zz)) / inst.dt), float(np.abs(z).max())


#: Items of the loss budget: label -> the :class:`TruthParameters` fields that switch it.
BUDGET_ITEMS = {
    "couplers": dict(coupler_compliance=False),
    "sara_mass_corrections": dict(sara_mass_correction=False),
    "lock_compliance": dict(sara_lock_compliance=False),
    "structural_damping": dict(structural_damping=False),
    "joint_friction": dict(joint_friction=False),
    "air_bearing_drag": dict(air_bearing_drag=False),
    "eight_elements": dict(n_elements=1),
}
_ON = {"couplers": dict(coupler_compliance=True), "sara_mass_corrections":
       dict(sara_mass_correction=True), "lock_compliance": dict(sara_lock_compliance=True),
       "structural_damping": dict(structural_damping=True), "joint_friction":
       dict(joint_friction=True), "air_bearing_drag": dict(air_bearing_drag=True),
       "eight_elements": dict(n_elements=8)}


def budget_params(item: str, switched: str) -> TruthParameters:
    """Truth parameters with ``item`` switched ``off`` alone (from the calibrated test
    bed) or ``on`` alone (over the design-equivalent plant, the calibrated values kept).

    ``item`` ``"none"`` gives the calibrated (``off``) or design-equivalent (``on``)
    plant itself.
    """
    cal = TruthParameters.calibrated()
    if switched == "off":
        return cal if item == "none" else replace(cal, **BUDGET_ITEMS[item])
    if switched == "on":
        base = TruthParameters.calibrated(**{k: v for k, v in _design_switches().items()})
        return base if item == "none" else replace(base, **_ON[item])
    raise ValueError(f"switched must be 'off' or 'on', got {switched!r}")


def _design_switches() -> dict:
    return dict(n_elements=1, coupler_compliance=False, sara_lock_compliance=False,
                sara_mass_correction=False, structural_damping=False, air_bearing_drag=False,
                joint_friction=False, torque_limits=False)


def hold_spectral_radius(stiff: StiffPD | None = None, *, scale: float = 1.0,
                         configurations=None, params: TruthParameters | None = None,
                         inst: Instruments | None = None) -> np.ndarray:
    """Spectral radius of the discrete loop under the stiff-PD hold, per configuration.

    The hold of :class:`mmlib.testbed.experiments.StiffPD` (both gains times
    ``scale``) on all three SARA joints, in the loop of
    :func:`discrete_closed_loop`.  ``configurations``: ``(theta_L2, theta_S1,
    theta_S2)`` triples, default the 45 degree grid at both LAURA angles.
    The loop is stable where the value is below one; the structural first
    mode, lightly damped, sits just below one.
    """
    stiff = stiff or StiffPD()
    if configurations is None:
        configurations = [(float(a), s1, s2) for a in TABLE_6_1 for s1 in GRID_DEG
                          for s2 in GRID_DEG]
    out = []
    for tL2, s1, s2 in configurations:
        g = deployment_gains("pped", tL2, s1, s2, stiff=stiff)
        Ad, _ = discrete_closed_loop(tL2, s1, s2, scale * g.stiff_P, scale * g.stiff_D,
                                     params=params, inst=inst)
        out.append(spectral_radius(Ad))
    return np.array(out)


__all__ += ["spectral_radius", "rate_filter_response", "discrete_plant", "discrete_loop_matrix",
            "first_mode_kappa", "discrete_kappa", "MARGIN_OMEGA", "hold_spectral_radius"]
