"""The compiled time loop of :func:`mmlib.testbed.experiments.simulate` (numba).

One record's 4000 Hz control loop, all of its periods in one call: the encoder
quantisation, LAURA's proportional control (its reference ramped during a
deployment), SARA's PD on the angle and its filtered backward difference (the stiff
hold, then the damping gains), the impact pulse, the torque limits, the 40-sample gauge
averaging, and the plant's step ``[x, y] = Phi_big [x, w]``.

Why compiled (issue 24 item 4): in numpy the loop was one Python step and some twenty
numpy calls per period; at small batches the cost per call was the time (1.9 s per
record alone), at a batch of 64 the plant step streamed the batch's matrices (7.5 MB)
from memory every period (0.46 s per record, at that matmul's floor).  Here a record's
matrix (118 kB) stays in the processor's cache for its 100 040 periods: about 0.2 s per
record at any batch size (``benchmarks/testbed_loop.py``).

The arithmetic is written out: no BLAS call, and numba's default of no fast-math (no
reassociation, no fused multiply-add), so every operation and its order are fixed by this
source rather than by a BLAS kernel chosen for the processor (not yet measured on a
second machine).  The plant step accumulates ``Phi_big[:, j] * xw[j]`` over
``j`` in order for all rows at once (the loop over rows is the one a compiler
vectorises without reordering a sum); the rate filter sums its taps newest first.
These orders differ from numpy's BLAS, so records differ from those of the numpy loop
by rounding, as another machine's did: within the tolerances of
:data:`mmlib.testbed.compare.TOLERANCES` (measured on all 476 records, issue 24).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["plant_step", "record_loop"]


@njit(cache=True, nogil=True)
def plant_step(phiT, xw, z):
    """One period of the plant, ``z = [x, y] = Phi_big [x, w]``, into ``z``.

    Accumulates ``Phi_big[:, j] * xw[j]`` over ``j`` in order, for all rows at once
    (``phiT`` is ``Phi_big`` transposed): the floor of :func:`record_loop`, timed alone by
    ``benchmarks/testbed_loop.py``.
    """
    n_in, n_z = phiT.shape
    for i in range(n_z):
        z[i] = 0.0
    for j in range(n_in):
        a = xw[j]
        for i in range(n_z):
            z[i] += phiT[j, i] * a


@njit(cache=True, nogil=True)
def record_loop(phiT, xw, y, nominal, dev0, quantum, gain_L, stiffP, stiffD, dampP, dampD,
                taps, pole, recursive, limits, limited, force, impact, k0, n_steps, k_first,
                dec, dt, t_ramp0, t_ramp1, t_switch, enc_prev, rec_gauge, rec_enc, rec_tau):
    """Run one record's loop in place (see the module docstring for the order of operations).

    Parameters
    ----------
    phiT : ndarray, (n_x + n_act + 1, n_x + n_y)
        The record's ``Phi_big`` transposed (row ``j`` is column ``j`` of ``Phi_big``).
    xw : ndarray, (n_x + n_act + 1,)
        The plant's input ``[x, w]`` (torques, then the impact force), the initial state
        in ``x``; overwritten.
    y : ndarray, (n_y,)
        The outputs at rest ``[encoders, gauges]``; overwritten with each period's.
    nominal : ndarray, (n_enc,)
        Reference angles (rad): LAURA's final ones and SARA's (deployments), LAURA's held
        ones (impacts).
    dev0 : ndarray, (2,)
        LAURA's start minus final angle (rad), ramped out between ``t_ramp0`` and
        ``t_ramp1`` (deployments; zeros for impacts).
    quantum : ndarray, (n_enc,)
        Encoder quanta (rad).
    gain_L : ndarray, (n_enc,)
        LAURA's proportional gains, 1 in SARA's columns (which the PD law overwrites).
    stiffP, stiffD, dampP, dampD : ndarray, (3, 3)
        SARA's hold gains (before ``t_switch``) and damping gains (from it).
    taps : ndarray
        Rate-filter numerator, newest first; ``pole``: its feedback coefficient when
        ``recursive``.
    limits, limited : ndarray (n_act,), bool
        Torque limits and whether they apply.
    force : ndarray, (n_steps,)
        The impact force per period (impacts).
    impact : bool
    k0, n_steps, k_first, dec : int
        First period, periods, first recorded period, periods per record sample.
    dt, t_ramp0, t_ramp1, t_switch : float
    enc_prev : ndarray, (n_enc,)
        The encoder reading before the first period (deployments: SARA's at rest).
    rec_gauge, rec_enc, rec_tau : ndarray
        Recorded gauge averages, encoder readings and limited torques, filled.
    """
    n_in, n_z = phiT.shape
    n_enc = quantum.shape[0]
    n_act = limits.shape[0]
    n_x = n_in - n_act - 1
    n_g = n_z - n_x - n_enc
    ntap = taps.shape[0]
    hist = np.zeros((3, ntap))  # the backward differences, newest first
    enc = np.empty(n_enc)
    ref = nominal.copy()
    err = np.empty(n_enc)
    tau = np.empty(n_act)
    rate = np.zeros(3)
    rate_prev = np.zeros(3)
    gauge_sum = np.zeros(n_g)
    z = np.empty(n_z)
    ramp_done = impact
    for step in range(n_steps):
        k = k0 + step
        t = k * dt
        for i in range(n_enc):  # quantise(nominal + y_enc, quantum)
            enc[i] = np.rint((nominal[i] + y[i]) / quantum[i]) * quantum[i]
        if not ramp_done:  # LAURA's reference: nominal + dev0 (1 - frac)
            frac = min(max((t - t_ramp0) / (t_ramp1 - t_ramp0), 0.0), 1.0)
            for i in range(2):
                ref[i] = nominal[i] + dev0[i] * (1.0 - frac)
            ramp_done = frac == 1.0
        for i in range(n_enc):
            err[i] = ref[i] - enc[i]
            tau[i] = gain_L[i] * err[i]
        if impact:
            xw[n_x + n_act] = force[step]
        else:
            # SARA: PD on the angle and its filtered backward difference
            for i in range(3):
                for m in range(ntap - 1, 0, -1):
                    hist[i, m] = hist[i, m - 1]
                hist[i, 0] = (enc[2 + i] - enc_prev[2 + i]) / dt
                r = 0.0
                for m in range(ntap):
                    r += hist[i, m] * taps[m]
                if recursive:
                    r = r + pole * rate_prev[i]
                    rate_prev[i] = r
                rate[i] = r
            if t < t_switch:
                Pm, Dm = stiffP, stiffD
            else:
                Pm, Dm = dampP, dampD
            for i in range(3):
                a = 0.0
                b = 0.0
                for j in range(3):
                    a += Pm[i, j] * err[2 + j]
                    b += Dm[i, j] * rate[j]
                tau[2 + i] = a - b
        for i in range(n_act):  # np.minimum(np.maximum(tau, -lim), lim); NaN stays NaN
            v = tau[i]
            if limited:
                if v < -limits[i]:
                    v = -limits[i]
                if v > limits[i]:
                    v = limits[i]
            xw[n_x + i] = v
        for i in range(n_g):  # the 100 Hz sample averages the 40 gauge samples ending at it
            gauge_sum[i] += y[n_enc + i]
        if k >= k_first and (k - k_first) % dec == 0:
            jr = (k - k_first) // dec
            for i in range(n_g):
                rec_gauge[jr, i] = gauge_sum[i] / dec
                gauge_sum[i] = 0.0
            for i in range(n_enc):
                rec_enc[jr, i] = enc[i]
            for i in range(n_act):
                rec_tau[jr, i] = xw[n_x + i]
        for i in range(n_enc):
            enc_prev[i] = enc[i]
        plant_step(phiT, xw, z)  # advance the plant one control period
        for i in range(n_x):
            xw[i] = z[i]
        for i in range(n_enc + n_g):
            y[i] = z[n_x + i]
