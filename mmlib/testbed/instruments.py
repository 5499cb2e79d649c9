"""Instruments and discrete-time control of the virtual test bed (§2.5).

* **Encoders** (§2.5.2): quantised joint angles.  LAURA: 214 400 pulses per
  revolution of the gearbox output, measured at the motor, so the quantity
  quantised is the rotor angle (output referred) relative to the joint input
  -- the same angle the proportional gain acts on (eq. 2.3).  SARA: 8000
  (shoulder) and 10 000 (elbow, wrist) pulses per revolution, direct drive.
* **Joint rates** (§2.5.2): backward finite difference of the quantised
  angles at the control rate, smoothed by a 50th-order (51-tap) FIR low-pass
  filter (:func:`rate_filter_taps`); the other readings of §2.5.2 are named
  options (:attr:`Instruments.rate_estimate`, :func:`rate_filter`).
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

__all__ = ["Instruments", "quantise", "rate_filter_taps", "rate_filter", "discretise",
           "ENCODER_PPR", "RATE_ESTIMATES"]

#: Encoder resolutions (pulses per revolution), §2.5.2.
ENCODER_PPR = {"L1": 214400, "L2": 214400, "S1": 8000, "S2": 10000, "S3": 10000}

#: The rate estimates of :attr:`Instruments.rate_estimate` (§2.5.2).
RATE_ESTIMATES = ("fir", "difference_lowpass", "difference")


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
    rate_estimate : {"fir", "difference_lowpass", "difference"}
        How the joint rate is estimated from the encoder angles (§2.5.2, a
        reading).  §2.5.2: "the rate is calculated by using the finite
        difference scheme ... this simple method results in very noisy rate
        approximations.  FIR and IIR filter functions have been written to
        smooth the calculated velocity.  The above mentioned 4000 Hz sample
        rate can be maintained with a 50th order FIR filter".  The thesis names
        a backward difference smoothed by FIR *or* IIR filters and says that a
        50th-order FIR can run at 4000 Hz; it does not say which filter the
        experiments of Chapter 6 used, nor its cut-off.  The options:

        ``"fir"`` (default, the records of ``data/raw``)
            the backward difference through the FIR of ``fir_order`` and
            ``fir_cutoff_hz`` (:func:`rate_filter_taps`): group delay
            ``fir_order / 2`` samples plus half a sample of the difference;
        ``"difference_lowpass"``
            the backward difference through a first-order low-pass of
            cut-off ``lowpass_cutoff_hz`` (the "IIR" of §2.5.2 in its
            simplest form), discretised by Tustin's rule with the cut-off
            pre-warped (the discrete filter's -3 dB point is exactly
            ``lowpass_cutoff_hz``; unit DC gain; no added sample of delay):
            low-frequency delay ``T / (2 tan(pi f_c T))`` (about ``1 / (2 pi f_c)``)
            plus half a sample;
        ``"difference"``
            the raw backward difference (half a sample of delay, the noisiest).
    lowpass_cutoff_hz : float
        Cut-off of the first-order low-pass of ``"difference_lowpass"``
        (not given in the thesis; 100 Hz, the FIR's cut-off).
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
    rate_estimate: str = "fir"
    lowpass_cutoff_hz: float = 100.0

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
        if self.rate_estimate not in RATE_ESTIMATES:
            raise ValueError(f"Instruments.rate_estimate must be one of {RATE_ESTIMATES}, "
                             f"got {self.rate_estimate!r}")
        if not (0 < self.lowpass_cutoff_hz < 0.5 * self.control_rate_hz):
            raise ValueError(f"Instruments.lowpass_cutoff_hz must lie between 0 and the "
                             f"Nyquist frequency, got {self.lowpass_cutoff_hz!r}")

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
        """JSON-ready description.

        The rate-estimate fields appear only when the estimate is not the default
        ``"fir"`` (so the sidecars of the committed records, written with the FIR, keep
        their description); ``lowpass_cutoff_hz`` only with ``"difference_lowpass"``.
        """
        d = asdict(self)
        if self.rate_estimate == "fir":
            del d["rate_estimate"]
        if self.rate_estimate != "difference_lowpass":
            del d["lowpass_cutoff_hz"]
        return d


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
    """Numerator taps of the joint-rate filter (unit DC gain), newest sample first.

    The filter acts on the backward difference ``(theta_k - theta_{k-1}) / dt``
    (:attr:`Instruments.rate_estimate`): the FIR of ``fir_order`` /
    ``fir_cutoff_hz`` for ``"fir"``, ``[1]`` for ``"difference"``, and the
    numerator ``[b0, b1]`` of the Tustin low-pass for ``"difference_lowpass"``
    (whose denominator :func:`rate_filter` gives).
    """
    if inst.rate_estimate == "difference":
        return np.ones(1)
    if inst.rate_estimate == "difference_lowpass":
        return rate_filter(inst)[0]
    if inst.fir_order == 0:
        return np.ones(1)
    taps = firwin(inst.fir_order + 1, inst.fir_cutoff_hz, fs=inst.control_rate_hz)
    return taps / taps.sum()


def rate_filter(inst: Instruments) -> tuple[np.ndarray, np.ndarray]:
    """The joint-rate filter on the backward difference as ``(b, a)``, newest first.

    ``rate_k = sum_i b[i] d_{k-i} - sum_{i>=1} a[i] rate_{k-i}`` with
    ``d_k = (theta_k - theta_{k-1}) / dt`` and ``a[0] = 1``: for ``"fir"`` and
    ``"difference"`` ``b`` is :func:`rate_filter_taps` and ``a = [1]``; for
    ``"difference_lowpass"`` the first-order low-pass ``w_c / (s + w_c)`` by
    Tustin's rule ``s = (2 / T) (1 - z^-1) / (1 + z^-1)`` with the cut-off
    pre-warped, ``w_c = (2 / T) tan(pi f_c T)``: with ``c = tan(pi f_c T)``,
    ``b = c / (1 + c) [1, 1]`` and ``a = [1, (c - 1) / (c + 1)]`` (unit DC
    gain, ``|H| = 1 / sqrt(2)`` at ``f_c``, a zero at Nyquist).

    Returns
    -------
    b, a : ndarray
        Numerator and denominator coefficients of powers of ``z^-1``.
    """
    if inst.rate_estimate != "difference_lowpass":
        return rate_filter_taps(inst), np.ones(1)
    # Tustin with pre-warping: H(z) = c (1 + z^-1) / ((1 + c) + (c - 1) z^-1), c = tan(pi fc T)
    c = np.tan(np.pi * inst.lowpass_cutoff_hz * inst.dt)
    b = np.array([c, c]) / (1.0 + c)
    a = np.array([1.0, (c - 1.0) / (1.0 + c)])
    return b, a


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
