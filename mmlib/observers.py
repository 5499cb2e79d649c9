"""State estimation from what the rig measures: joint encoders and link strain gauges.

The Chapter 1 methods of :mod:`mmlib.methods` feed back the full state ``x = [q, q']``
(the "ideal" information).  The rig measures less (§2.5): an incremental encoder on every
joint (no rate sensor: rates are finite differences, §2.5.1) and two strain-gauge bridges
on each flexible link (§2.5.2).  This module turns those measurements into a state
estimate on the design model, so that a method can be evaluated with the estimate in
place of the exact state (the "measured" information).

Measurements (:func:`rig_outputs`), linear in ``q`` on the design model:

* Encoders: the micro-manipulator joint angles (relative, as the model's ``theta_S*``)
  and, on LAURA-SARA, the two LAURA encoders, which sit at the motor (§2.5.1): the rotor
  angle relative to the joint input (``theta_L1r``; ``theta_L2r - theta_L2i``), so the
  harmonic drives' gearbox deflection is not seen.  Noise: the quantisation of the
  resolutions of §2.5.1 (:data:`ENCODER_PULSES_PER_REV`), standard deviation
  ``delta / sqrt(12)``.
* Strain gauges: in the design model each link is one Euler-Bernoulli element (§2.3.1),
  whose curvature is linear along it (:mod:`mmlib.strain`); relative to its root node the
  element has tip deflection ``d = v_2 - v_1 - L theta_1`` and rotation
  ``phi = theta_2 - theta_1`` (local axes), and the curvature at ``x`` is
  ``(6/L^2 - 12 x/L^3) d + (-2/L + 6 x/L^2) phi``.  Each gauge reads
  ``eps = -c kappa(x)`` at the positions of :data:`GAUGE_FRACTIONS` of the element
  length, ``c`` the half thickness of the 6.35 mm links (§2.1); noise
  :data:`GAUGE_NOISE_MICROSTRAIN`.  Two gauges determine ``d`` and ``phi``.  The link
  frames are the model's beam nodes (``<link>_n1``, ``<link>_n2``).

Estimator (:func:`kalman_observer`): the steady-state Kalman filter of the design model
(continuous time), ``x_hat' = A x_hat + B tau + L (y - C x_hat)``, with white
acceleration noise of intensity :data:`ACCEL_NOISE` on every coordinate (the model error
the filter allows for: not given by the thesis, a named option) and white measurement
noise of intensity ``sigma^2 / f_s`` (``f_s`` the 4000 Hz sample rate of §2.5,
:data:`SAMPLE_RATE_HZ`).  The controller uses ``tau = -G x_hat``; the closed loop is plant
plus observer (:meth:`Observer.closed_loop`, state ``[x, x_hat]``), and the release of
§5.1.2 starts the observer at ``x_hat = 0`` (:data:`OBSERVER_START` ``"zero"``: it does
not know the deflection it is released from).

κ of the augmented loop (:meth:`Observer.kappa`): the compendium's pole rule
(:func:`mmlib.kappa.kappa_from_poles`, dominant ``"first_mode"``) applied to the plant
part of each pole's eigenvector (the estimate carries no mass and no strain), so that
the controller's poles and the observer's compete on the same footing.  With the
observer designed on the plant itself the poles are those of ``A - B G`` and of
``A - L C`` (separation).

References
----------
Van Vliet (1997), Chapter 1, §2.1, §2.3.1, §2.5 (sensors, 4000 Hz), §4.4, §5.1.2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla

from .closedloop import state_matrix
from .kappa import kappa_from_poles
from .simulate import joint_peaks
from .structures import LinearModel, rotation_2d

__all__ = ["SAMPLE_RATE_HZ", "ENCODER_PULSES_PER_REV", "GAUGE_FRACTIONS",
           "GAUGE_NOISE_MICROSTRAIN", "LINK_HALF_THICKNESS_M", "ACCEL_NOISE", "OBSERVER_STARTS",
           "OBSERVER_START", "RigOutputs", "rig_outputs", "kalman_gain", "Observer",
           "kalman_observer"]

#: Sample rate of encoders and gauge bridges (Hz, §2.5): sets the measurement-noise intensity.
SAMPLE_RATE_HZ = 4000.0
#: Encoder resolutions of §2.5.1 (pulses per revolution of the joint output): the SARA
#: shoulder 8000, elbow and wrist 10 000, the LAURA harmonic drives 214 400 (at the motor).
ENCODER_PULSES_PER_REV = {"theta_S1": 8000, "theta_S2": 10000, "theta_S3": 10000,
                          "theta_L1r": 214400, "theta_L2r": 214400}
#: The LAURA encoders read the rotor relative to the joint input (the shoulder input is the
#: ground).
ENCODER_RELATIVE_TO = {"theta_L2r": "theta_L2i"}
#: Gauge positions as fractions of the flexible element length (two bridges per link,
#: §2.5.2).  Figure 2.6 shows them, the thesis prints no positions: a named option; with
#: two gauges any two distinct positions determine the link deformation, the positions only
#: weigh its noise.
GAUGE_FRACTIONS = (0.25, 0.75)
#: Strain-gauge noise, microstrain (standard deviation per sample).  Not given by the
#: thesis (§2.5.2 says only that oversampling reduces it): a named option.
GAUGE_NOISE_MICROSTRAIN = 1.0
#: Half the 6.35 mm thickness of the LAURA and OLS link section (§2.1, §5.2.1), m.
LINK_HALF_THICKNESS_M = 0.00635 / 2
#: Intensity of the white acceleration noise on every coordinate that the Kalman filter
#: allows for (m^2/s^3 or rad^2/s^3): the model error; not given by the thesis, a named
#: option, set once to the round value 1 before any result was seen (a larger value makes a
#: faster filter, a smaller one a slower; the measured results depend on it).
ACCEL_NOISE = 1.0
#: Initial estimate at the release, by name.
OBSERVER_STARTS = {
    "zero": "x_hat(0) = 0: the observer does not know the deflection it is released from",
    "exact": "x_hat(0) = x(0): the estimate starts right (the ideal response is reproduced, "
             "a check, not a rig reading)",
}
#: The initial estimate of the release (a key of :data:`OBSERVER_STARTS`).
OBSERVER_START = "zero"


@dataclass
class RigOutputs:
    """Measurement matrix and noise of :func:`rig_outputs`.

    Attributes
    ----------
    C : ndarray, shape (p, 2n)
        ``y = C x`` (positions only: the rig has no rate sensor).
    sigma : ndarray, shape (p,)
        Standard deviation of each channel per sample (rad, or strain).
    labels : list of str
    """

    C: np.ndarray
    sigma: np.ndarray
    labels: list


def _gauge_rows(model: LinearModel, link: str, fractions, half_thickness):
    f1, f2 = model.frames[f"{link}_n1"], model.frames[f"{link}_n2"]
    L = float(np.linalg.norm(np.asarray(f2.origin, float) - np.asarray(f1.origin, float)))
    R = rotation_2d(-float(f1.angle))           # global -> link axes
    u1 = R @ np.asarray(f1.T, float)[:2]
    u2 = R @ np.asarray(f2.T, float)[:2]
    th1, th2 = np.asarray(f1.T, float)[2], np.asarray(f2.T, float)[2]
    d = u2[1] - u1[1] - L * th1
    phi = th2 - th1
    rows = []
    for fr in fractions:
        x = float(fr) * L
        kap = (6 / L**2 - 12 * x / L**3) * d + (-2 / L + 6 * x / L**2) * phi
        rows.append(-half_thickness * kap)
    return rows


def rig_outputs(model: LinearModel, *, fractions: Sequence[float] = GAUGE_FRACTIONS,
                gauge_noise_microstrain: float = GAUGE_NOISE_MICROSTRAIN,
                half_thickness: float = LINK_HALF_THICKNESS_M) -> RigOutputs:
    """The encoder and strain-gauge channels of ``model`` (see module notes).

    Every coordinate named in :data:`ENCODER_PULSES_PER_REV` is an encoder channel
    (relative to :data:`ENCODER_RELATIVE_TO` where given); every beam of
    ``model.info["beams"]`` has a gauge at each of ``fractions``.

    Raises
    ------
    ValueError
        For fewer than two distinct gauge fractions in ``(0, 1)``.
    """
    fr = [float(f) for f in fractions]
    if len(set(fr)) < 2 or not all(0.0 <= f <= 1.0 for f in fr):
        raise ValueError(f"need two or more distinct gauge fractions in [0, 1], got {fr}")
    n = model.n
    rows, sig, lab = [], [], []
    for name, pulses in ENCODER_PULSES_PER_REV.items():
        if name not in model.names:
            continue
        r = np.zeros(n)
        r[model.index(name)[0]] = 1.0
        ref = ENCODER_RELATIVE_TO.get(name)
        if ref is not None and ref in model.names:
            r[model.index(ref)[0]] -= 1.0
        rows.append(r)
        sig.append(2 * np.pi / pulses / np.sqrt(12.0))
        lab.append(f"encoder {name}")
    for link in model.info.get("beams", []):
        for f, row in zip(fr, _gauge_rows(model, link, fr, half_thickness)):
            rows.append(row)
            sig.append(gauge_noise_microstrain * 1e-6)
            lab.append(f"gauge {link} at {f:g} L")
    Cq = np.array(rows)
    C = np.hstack([Cq, np.zeros_like(Cq)])
    return RigOutputs(C, np.array(sig), lab)


def kalman_gain(A: np.ndarray, C: np.ndarray, Gw: np.ndarray, W: np.ndarray,
                V: np.ndarray) -> np.ndarray:
    """Steady-state Kalman gain ``L = P C^T V^-1`` of ``x' = A x + Gw w``, ``y = C x + v``.

    ``P`` the stabilising solution of the filter Riccati equation
    ``A P + P A^T - P C^T V^-1 C P + Gw W Gw^T = 0`` (the dual of the LQR's).

    ``V`` diagonal (independent channels).

    Raises
    ------
    ValueError
        Where the Riccati equation has no stabilising solution (``(A, C)`` not
        detectable): the observer's error poles are checked to be in the left half plane.
    """
    # outputs normalised to unit noise (y_i / sigma_i): the same filter, a better-conditioned
    # Riccati equation (the gauge noise is ~1e-6 of the process noise)
    sv = np.sqrt(np.diag(V))
    if V.shape != (C.shape[0],) * 2 or not np.all(sv > 0) or \
            np.abs(V - np.diag(np.diag(V))).max() > 0:
        raise ValueError("V must be diagonal, positive, one entry per output")
    Cn = C / sv[:, None]
    try:
        P = sla.solve_continuous_are(A.T, Cn.T, Gw @ W @ Gw.T, np.eye(C.shape[0]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(f"no steady-state Kalman filter: {exc}") from exc
    L = (P @ Cn.T) / sv[None, :]
    if not np.all(np.linalg.eigvals(A - L @ C).real < 0):
        raise ValueError("the Kalman filter's error dynamics A - L C are not stable")
    return L


@dataclass
class Observer:
    """A state estimator on the design model and the augmented closed loop it makes.

    Attributes
    ----------
    model : LinearModel
    joints : list of str
        The actuated joints (``tau_r``).
    C : ndarray, shape (p, 2n)
    L : ndarray, shape (2n, p)
    start : str
        Key of :data:`OBSERVER_STARTS`.
    """

    model: LinearModel
    joints: list
    C: np.ndarray
    L: np.ndarray
    start: str = OBSERVER_START

    def _AB(self):
        m = self.model
        n = m.n
        A = state_matrix(m.M, m.K, m.C)
        B = np.zeros((2 * n, len(self.joints)))
        B[n:] = np.linalg.inv(m.M)[:, m.index(list(self.joints))]
        return A, B

    def closed_loop(self, G: np.ndarray) -> np.ndarray:
        """``[[A, -B G], [L C, A - B G - L C]]`` for the state ``[x, x_hat]``."""
        A, B = self._AB()
        BG = B @ np.asarray(G, float)
        LC = self.L @ self.C
        return np.block([[A, -BG], [LC, A - BG - LC]])

    def torque_matrix(self, G: np.ndarray) -> np.ndarray:
        """``[0, G]``: the joint torque ``-G x_hat`` of the augmented state (sign dropped)."""
        G = np.asarray(G, float)
        return np.hstack([np.zeros_like(G), G])

    def initial(self, x0: np.ndarray) -> np.ndarray:
        """``[x0, x_hat(0)]`` for the release (:attr:`start`)."""
        x0 = np.asarray(x0, float)
        if self.start == "zero":
            return np.concatenate([x0, np.zeros_like(x0)])
        if self.start == "exact":
            return np.concatenate([x0, x0])
        raise ValueError(f"start must be one of {tuple(OBSERVER_STARTS)}, got {self.start!r}")

    def kappa(self, A_aug: np.ndarray) -> float:
        """Eigenvalue κ of the augmented loop (module notes); NaN where no pole qualifies."""
        try:
            return float(self.pole_kappa(A_aug).kappa)
        except ValueError:
            return float("nan")

    def pole_kappa(self, A_aug: np.ndarray):
        """The :class:`mmlib.kappa.PoleKappa` of the augmented loop (module notes).

        Raises
        ------
        ValueError
            Where no pole qualifies (as :func:`mmlib.kappa.kappa_from_poles`).
        """
        n = self.model.n
        # reorder [q, q', q_hat, q_hat'] -> [q, q_hat, q', q_hat']: a "2N" system whose
        # second N coordinates (the estimate) carry no mass and no strain
        p = np.r_[0:n, 2 * n:3 * n, n:2 * n, 3 * n:4 * n]
        Ap = A_aug[np.ix_(p, p)]
        Z = np.zeros((n, n))
        Mb = np.block([[self.model.M, Z], [Z, Z]])
        Kb = np.block([[self.model.K, Z], [Z, Z]])
        return kappa_from_poles(Ap, Mb, Kb)

    def joint_peaks(self, A_aug: np.ndarray, x_aug0: np.ndarray, t) -> tuple:
        """Peak joint excursion and rate of the plant (not of the estimate) on ``t``.

        ``inf`` for an unstable loop or an overflowing response, as
        :func:`mmlib.simulate.joint_peaks`.
        """
        return joint_peaks(A_aug, x_aug0, self.model.index(list(self.joints)), t,
                           n=self.model.n)


def kalman_observer(model: LinearModel, joints: Sequence[str], *,
                    accel_noise: float = ACCEL_NOISE, start: str = OBSERVER_START,
                    outputs: RigOutputs | None = None) -> Observer:
    """The steady-state Kalman filter of ``model`` from the rig's channels (module notes).

    Parameters
    ----------
    model : LinearModel
        The design model (the plant the observer runs on).
    joints : sequence of str
        Actuated joints.
    accel_noise : float
        :data:`ACCEL_NOISE`.
    start : str
        :data:`OBSERVER_START`.
    outputs : RigOutputs, optional
        Default :func:`rig_outputs` of ``model``.
    """
    if start not in OBSERVER_STARTS:
        raise ValueError(f"start must be one of {tuple(OBSERVER_STARTS)}, got {start!r}")
    if not accel_noise > 0:
        raise ValueError(f"accel_noise must be positive, got {accel_noise!r}")
    out = rig_outputs(model) if outputs is None else outputs
    n = model.n
    A = state_matrix(model.M, model.K, model.C)
    Gw = np.vstack([np.zeros((n, n)), np.eye(n)])
    W = accel_noise * np.eye(n)
    V = np.diag(out.sigma**2 / SAMPLE_RATE_HZ)
    return Observer(model, list(joints), out.C, kalman_gain(A, out.C, Gw, W, V), start)
