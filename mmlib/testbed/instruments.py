"""Instruments and discrete-time control of the virtual test bed (§2.5).

* **Encoders** (§2.5.2): quantised joint angles.  LAURA: 214 400 pulses per
  revolution of the gearbox output, measured at the motor, so the quantity
  quantised is the rotor angle (output referred) relative to the joint input
  -- the same angle the proportional gain acts on (eq. 2.3).  SARA: 8000
  (shoulder) and 10 000 (elbow, wrist) pulses per revolution, direct drive.
* **Joint rates** (§2.5.2): backward finite difference of the quantised
  angles at the control rate, smoothed by a 50th-order (51-tap) FIR low-pass
  filter (:func:`rate_filter_taps`).
* **Strain gauges** (§2.4.1, §2.5.2): bending strain sampled at 4000 Hz and
  averaged on line, 40 samples to 100 Hz.  Electrical noise is white and
  Gaussian at the 4000 Hz samples; its average over 40 samples is drawn
  directly from its exact distribution (standard deviation
  ``sigma / sqrt(40)``).
* **Control** (§2.5.1): 4000 Hz, torques held constant over each period
  (zero-order hold), computed from the measurements at the start of the
  period (no further computation delay: the DSPs evaluate the control law in
  under 0.25 ms).

References
----------
Van Vliet (1997), §2.4.1, §2.5.1, §2.5.2, Table 2.1.
"""

from __future__ import annotations

from dataclasses import dataclass, asdict

import numpy as np
import scipy.linalg as sla
from scipy.signal import firwin

from ..closedloop import state_matrix

__all__ = ["Instruments", "quantise", "rate_filter_taps", "discretise", "ENCODER_PPR"]

#: Encoder resolutions (pulses per revolution), §2.5.2.
ENCODER_PPR = {"L1": 214400, "L2": 214400, "S1": 8000, "S2": 10000, "S3": 10000}


@dataclass(frozen=True)
class Instruments:
    """Settings of the instruments and of the controller clock.

    Attributes
    ----------
    control_rate_hz : float
        Control (and encoder, and strain-gauge sampling) rate; 4000 Hz, §2.5.1.
    record_rate_hz : float
        Rate of the stored records; the strain gauges are averaged down to it
        (100 Hz, §2.4.1 "stored at 100 Hz").  Must divide the control rate.
    encoder_ppr : dict
        Pulses per revolution (§2.5.2).
    fir_order : int
        Order of the rate filter (50, §2.5.2).
    fir_cutoff_hz : float
        Cut-off of the FIR low-pass (Hamming window, :func:`scipy.signal.firwin`).
        Not given in the thesis; 100 Hz, well above the 0.4-11 Hz structural
        modes, with a group delay of 25 samples (6.25 ms at 4000 Hz).
    gauge_noise_microstrain : float
        Standard deviation of the electrical noise of one 4000 Hz strain
        sample (microstrain).  Not given in the thesis; 2 microstrain, a
        typical value for a quarter bridge with an instrumentation amplifier.
    """

    control_rate_hz: float = 4000.0
    record_rate_hz: float = 100.0
    encoder_ppr: dict = None
    fir_order: int = 50
    fir_cutoff_hz: float = 100.0
    gauge_noise_microstrain: float = 2.0

    def __post_init__(self):
        if self.encoder_ppr is None:
            object.__setattr__(self, "encoder_ppr", dict(ENCODER_PPR))
        ratio = self.control_rate_hz / self.record_rate_hz
        if not (ratio >= 1 and abs(ratio - round(ratio)) < 1e-9):
            raise ValueError(f"Instruments.record_rate_hz ({self.record_rate_hz}) must divide "
                             f"control_rate_hz ({self.control_rate_hz})")
        if self.fir_order < 0 or int(self.fir_order) != self.fir_order:
            raise ValueError(f"Instruments.fir_order must be a non-negative integer, "
                             f"got {self.fir_order!r}")

    @property
    def decimation(self) -> int:
        """Control samples per record sample (40)."""
        return int(round(self.control_rate_hz / self.record_rate_hz))

    @property
    def dt(self) -> float:
        """Control period (s)."""
        return 1.0 / self.control_rate_hz

    def resolution(self, name: str) -> float:
        """Encoder quantum of joint ``name`` (rad)."""
        return 2.0 * np.pi / self.encoder_ppr[name]

    def describe(self) -> dict:
        """JSON-ready description."""
        return asdict(self)


def quantise(angle: np.ndarray, quantum: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Encoder reading: ``angle`` rounded to a multiple of ``quantum`` (rad).

    With ``out`` (which may be ``angle``) the reading is written there, with the same
    operations (``np.rint`` is ``np.round`` to 0 decimals): the loop of
    :func:`mmlib.testbed.experiments.simulate` allocates nothing per step.
    """
    if out is None:
        return np.round(angle / quantum) * quantum
    np.divide(angle, quantum, out=out)
    np.rint(out, out=out)
    return np.multiply(out, quantum, out=out)


def rate_filter_taps(inst: Instruments) -> np.ndarray:
    """FIR taps of the joint-rate filter (unit DC gain), newest sample first."""
    if inst.fir_order == 0:
        return np.ones(1)
    taps = firwin(inst.fir_order + 1, inst.fir_cutoff_hz, fs=inst.control_rate_hz)
    return taps / taps.sum()


def discretise(M: np.ndarray, C: np.ndarray, K: np.ndarray, Bin: np.ndarray,
               dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``M q'' + C q' + K q = Bin w``.

    Returns ``Phi, Gamma`` with ``x_{k+1} = Phi x_k + Gamma w_k`` for the
    state ``x = [q, q']``, from the matrix exponential of the augmented
    matrix ``[[A, B], [0, 0]] dt``.
    """
    n = M.shape[0]
    m = Bin.shape[1]
    A = np.zeros((2 * n + m, 2 * n + m))
    A[:2 * n, :2 * n] = state_matrix(M, K, C)
    A[n:2 * n, 2 * n:] = np.linalg.solve(M, Bin)
    E = sla.expm(A * dt)
    return E[:2 * n, :2 * n], E[:2 * n, 2 * n:]
