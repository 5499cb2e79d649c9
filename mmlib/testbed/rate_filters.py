"""The joint-rate estimate of the test bed: the readings of §2.5.2 and what each changes.

§2.5.2: "There is no direct method of measuring the joint rates.  Instead, the rate is
calculated by using the finite difference scheme ... this simple method results in very
noisy rate approximations.  FIR and IIR filter functions have been written to smooth the
calculated velocity.  The above mentioned 4000 Hz sample rate can be maintained with a
50th order FIR filter, with significantly improved rate estimates."  The thesis does not
say which filter the experiments of Chapter 6 ran, nor its cut-off.  The test bed records
with the 50th-order FIR at 100 Hz (:class:`mmlib.testbed.instruments.Instruments`,
``rate_estimate="fir"``); this module measures, without simulating records, what the
other readings (:data:`OPTIONS`: shorter FIRs, the backward difference through a
first-order low-pass, the raw difference) change:

* :func:`rate_delay_s` -- how far the rate estimate lags the true derivative, as a delay,
  at the structural frequencies (:data:`DELAY_HZ`);
* :func:`rate_noise_sd` -- the rate noise that encoder quantisation alone makes (the
  quantisation error as white noise of variance ``q^2 / 12``, through the filter);
* :func:`hold_zeta_limit` -- the largest stiff-PD hold ``zeta`` that keeps the hold's
  6 dB rule (:class:`mmlib.testbed.experiments.StiffPD`) with the option;
* :func:`rate_filter_study` -- per option and LAURA angle, over the 45 degree grid: the
  spectral radius of the adopted stiff-PD hold with both gains doubled
  (:data:`mmlib.testbed.experiments.HOLD_GAIN_MARGIN`), its ``zeta`` limit, the share of configurations where
  diagonal P-PED, full P-PED and diagonal IM are stable in the discrete truth loop
  (:func:`mmlib.testbed.diagnostics.discrete_closed_loop`), and the mean first-mode κ of
  that loop for IM and P-PED -- eigenvalues of the discrete truth loop, not records: a
  predictor of the Chapter 6 verdicts that records with the option would give.

References
----------
Van Vliet (1997), §2.5.1-2.5.2, §6.1-6.2.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from .. import grids
from ..cache import cached
from ..closedloop import discrete_verdict
from ..progress import Progress
from . import diagnostics as dg
from .experiments import HOLD_GAIN_MARGIN, TABLE_6_1, StiffPD
from .instruments import Instruments, rate_filter

__all__ = ["OPTIONS", "DELAY_HZ", "rate_filter_options", "rate_delay_s", "rate_noise_sd",
           "rate_filter_study", "CASES", "hold_zeta_limit", "ZETA_STEP", "ZETA_CAP",
           "N_PROBE", "HIGH_HZ"]

#: The rate estimates compared: label -> the :class:`Instruments` fields that select it
#: (the first is the test bed's, the records' of ``data/raw``).
OPTIONS = {
    "fir50_100hz": dict(rate_estimate="fir", fir_order=50, fir_cutoff_hz=100.0),
    "fir25_100hz": dict(rate_estimate="fir", fir_order=25, fir_cutoff_hz=100.0),
    "fir10_100hz": dict(rate_estimate="fir", fir_order=10, fir_cutoff_hz=100.0),
    "lowpass_50hz": dict(rate_estimate="difference_lowpass", lowpass_cutoff_hz=50.0),
    "lowpass_100hz": dict(rate_estimate="difference_lowpass", lowpass_cutoff_hz=100.0),
    "lowpass_200hz": dict(rate_estimate="difference_lowpass", lowpass_cutoff_hz=200.0),
    "lowpass_400hz": dict(rate_estimate="difference_lowpass", lowpass_cutoff_hz=400.0),
    "difference": dict(rate_estimate="difference"),
}

#: Frequencies (Hz) of the delay columns: the first two modes of Table 2.5 (0.5, 2.8 Hz),
#: the third peak of §2.4.1 (10.9 Hz) and the joint mode near which the stiff-PD hold
#: loses stability with the FIR (51 Hz, :class:`mmlib.testbed.experiments.StiffPD`).
DELAY_HZ = (0.5, 2.8, 10.9, 51.0)

#: Modes above this frequency (Hz) are the joint modes where the hold is lost (the
#: ``hold_doubled_high_radius_max`` column and the order of :func:`hold_zeta_limit`).
HIGH_HZ = 20.0

#: The damping loops of the study: (method, matrices) of :func:`mmlib.testbed.diagnostics.deployment_gains`.
CASES = (("pped", "diagonal"), ("pped", "full"), ("im", "diagonal"))


def rate_filter_options() -> dict[str, Instruments]:
    """:data:`OPTIONS` as :class:`Instruments` (the other fields the test bed's)."""
    return {k: replace(Instruments(), **v) for k, v in OPTIONS.items()}


def rate_delay_s(inst: Instruments, freq_hz) -> np.ndarray:
    """Lag of the rate estimate behind the true derivative, as a delay (s), at ``freq_hz``.

    The estimate is ``R(z) = (1 - z^-1) / T * B(z^-1) / A(z^-1)``
    (:func:`mmlib.testbed.instruments.rate_filter`); its phase behind that of
    ``j w`` divided by ``w``: the phase delay of the rate estimate, half a sample
    of the backward difference included (the ZOH's half sample, common to every
    option, is not).  For a linear-phase FIR of order ``N`` it is ``(N + 1) / 2``
    samples at every frequency (the group delay); for the (pre-warped Tustin) low-pass
    it tends to ``T / (2 tan(pi f_c T))`` (about ``1 / (2 pi f_c)``) plus half a sample
    at low frequency.
    """
    f = np.atleast_1d(np.asarray(freq_hz, float))
    w = 2 * np.pi * f
    T = inst.dt
    zinv = np.exp(-1j * w * T)
    R = (1 - zinv) / T * dg.rate_filter_response(inst, zinv)
    lag = np.unwrap(np.pi / 2 - np.angle(R))
    return lag / w


def rate_noise_sd(inst: Instruments, joint: str, *, n_impulse: int = 20000) -> float:
    """Standard deviation (rad/s) of the rate noise from encoder quantisation alone.

    The quantisation error of each reading as independent uniform noise of variance
    ``q^2 / 12`` (``q`` the encoder quantum of ``joint``), the standard model where
    the angle moves across many quanta between readings: the rate noise variance is
    ``q^2 / 12 * sum_k h_k^2`` with ``h`` the impulse response of
    ``(1 - z^-1) / T * B / A`` (``n_impulse`` samples; the low-pass's decays in
    ``1 / (2 pi f_c T)`` samples).  At rest the encoders read a constant and the
    estimate is exact; this is the noise of a moving joint.  A joint moving at a
    constant rate makes a periodic quantisation error instead, whose high harmonics a
    low-pass removes: for the test bed's FIR at 0.37 quanta per sample the noise is a
    third of this value (measured, 0.0053 against 0.017 rad/s on S1); the value is the
    white-error model, for comparing the options, not a bound.
    """
    b, a = rate_filter(inst)
    num = np.convolve([1.0, -1.0], b) / inst.dt
    imp = np.zeros(n_impulse)
    imp[0] = 1.0
    h = lfilter(num, a, imp)
    q = inst.resolution(joint)
    return float(q / np.sqrt(12.0) * np.sqrt(np.sum(h * h)))


def _first_mode_index(z: np.ndarray, target: complex) -> int:
    return int(np.argmin(np.abs(z - target)))


#: The hold's damping ratios searched by :func:`hold_zeta_limit` (0.01 steps, the rule of
#: :class:`mmlib.testbed.experiments.StiffPD`), up to :data:`ZETA_CAP`.
ZETA_STEP = 0.01
ZETA_CAP = 1.0
#: Configurations probed first at each step of :func:`hold_zeta_limit`.
N_PROBE = 8


def _hold_unstable(plant, P, D, inst) -> bool:
    Ad, _ = dg.discrete_loop_matrix(plant, P, D, inst=inst)
    return discrete_verdict(dg.spectral_radius(Ad)) == "unstable"


def hold_zeta_limit(plants: list, holds: list, inst: Instruments, order: np.ndarray,
                    *, stiff: StiffPD | None = None,
                    known: dict | None = None) -> tuple[float, bool]:
    """Largest hold ``zeta`` (0.01 steps) stable with both gains doubled at every configuration.

    The rule of :class:`mmlib.testbed.experiments.StiffPD` (5 Hz, a 6 dB gain margin:
    :data:`mmlib.testbed.experiments.HOLD_GAIN_MARGIN`) applied to the rate estimate
    ``inst``.  ``plants`` and ``holds`` are the configurations' discretised plants
    (:func:`mmlib.testbed.diagnostics.discrete_plant`) and the adopted hold's
    ``(P, D)``; the hold at another ``zeta`` has the same ``P`` and ``D`` times
    ``zeta / stiff.zeta``.  Bisection over the steps, assuming one crossing (the loop,
    stable at small ``zeta``, stays unstable once the derivative gain has destabilised
    it, as the scan of the rule assumes); each probe tries the :data:`N_PROBE`
    configurations first in ``order`` (most critical first), and the result is
    verified on every configuration (a configuration found unstable there joins the
    probes and the bisection resumes below it).  ``known``: step -> whether every
    configuration is stable, for steps already computed.

    Returns
    -------
    zeta : float
        The limit; :data:`ZETA_CAP` where the loop is stable there (``capped``).
    capped : bool
    """
    stiff = stiff or StiffPD()
    m = HOLD_GAIN_MARGIN
    full = dict(known or {})
    probes = [int(i) for i in order[:N_PROBE]]

    def unstable_at(i, where):
        zr = i * ZETA_STEP / stiff.zeta
        return any(_hold_unstable(plants[c], m * holds[c][0], m * zr * holds[c][1], inst)
                   for c in where)

    def all_stable(i):
        if i not in full:
            rest = [c for c in order if c not in probes]
            full[i] = not unstable_at(i, probes) and not unstable_at(i, rest)
        return full[i]

    cap = int(round(ZETA_CAP / ZETA_STEP))
    if all_stable(cap):
        return ZETA_CAP, True
    lo, hi = 0, cap  # lo stable (no derivative gain beyond the margin check), hi unstable
    while True:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if mid in full:
                ok = full[mid]
            else:
                ok = not unstable_at(mid, probes)
            if ok:
                lo = mid
            else:
                hi = mid
        if lo == 0 or all_stable(lo):
            return lo * ZETA_STEP, False
        # a configuration outside the probes is unstable at lo: probe it too, go below
        bad = next(c for c in order if c not in probes
                   and unstable_at(lo, [c]))
        probes.append(int(bad))
        hi = lo
        lo = 0


@cached
def rate_filter_study() -> pd.DataFrame:
    """Per option of :data:`OPTIONS` and LAURA angle: delays, rate noise, hold, verdicts, κ.

    See :func:`mmlib.results.testbed_filters.rate_filter_options_table` for the columns.
    Eigenvalues of the discrete truth loop (calibrated truth model, 4000 Hz, exact ZOH, no
    quantisation or limits) over the 45 degree grid; no record is simulated.
    """
    opts = rate_filter_options()
    grid = [(float(a), float(s1), float(s2)) for a in TABLE_6_1
            for s1 in grids.EXPERIMENT_DEG for s2 in grids.EXPERIMENT_DEG]
    hold = StiffPD()
    bar = Progress("rate-filter study", len(grid))
    acc = {}  # (option, laura) -> lists
    plants, holds = [], []
    for tL2, s1, s2 in grid:
        base = dg.discrete_plant(tL2, s1, s2)
        loops = {}
        for meth, mat in CASES:
            try:
                g = dg.deployment_gains(meth, tL2, s1, s2, matrices=mat)
            except ValueError:  # diagonal IM without a real solution (eq. 3.37)
                continue
            _, s = dg.first_mode_kappa(tL2, s1, s2, g.P, g.D)
            loops[(meth, mat)] = (g.P, g.D, s)
        gh = dg.deployment_gains("pped", tL2, s1, s2, stiff=hold)
        plants.append(base)
        holds.append((gh.stiff_P, gh.stiff_D))
        for label, inst in opts.items():
            a = acc.setdefault((label, tL2), dict(hold=[], hold_margin=[],
                                                  **{f"{m}_{x}": [] for m, x in CASES},
                                                  **{f"{m}_{x}_kappa": [] for m, x in CASES}))
            Ad, _ = dg.discrete_loop_matrix(base, HOLD_GAIN_MARGIN * gh.stiff_P,
                                            HOLD_GAIN_MARGIN * gh.stiff_D, inst=inst)
            z = np.linalg.eigvals(Ad)
            a["hold_margin"].append(float(np.abs(z).max()))
            # the modes above 20 Hz (where the hold is lost), to order the zeta search
            hf = np.abs(np.angle(z)) > 2 * np.pi * HIGH_HZ * inst.dt
            a["hold"].append(float(np.abs(z[hf]).max()) if hf.any() else 0.0)
            for (meth, mat), (P, D, s) in loops.items():
                Ad, _ = dg.discrete_loop_matrix(base, P, D, inst=inst)
                z = np.linalg.eigvals(Ad)
                rho = float(np.abs(z).max())
                zz = z[_first_mode_index(z, np.exp(s * inst.dt))]
                a[f"{meth}_{mat}"].append(rho)
                a[f"{meth}_{mat}_kappa"].append(float(-2 * np.log(np.abs(zz)) / inst.dt))
        bar.step()
    rows = []
    for label, inst in opts.items():
        delays = rate_delay_s(inst, DELAY_HZ)
        hm = np.concatenate([acc[(label, float(t))]["hold_margin"] for t in TABLE_6_1])
        hf = np.concatenate([acc[(label, float(t))]["hold"] for t in TABLE_6_1])
        step = int(round(hold.zeta / ZETA_STEP))
        zeta_lim, capped = hold_zeta_limit(
            plants, holds, inst, np.argsort(-hf, kind="stable"), stiff=hold,
            known={step: bool(np.all(discrete_verdict(hm) != "unstable"))})
        for tL2 in TABLE_6_1:
            a = acc[(label, float(tL2))]
            row = dict(option=label, rate_estimate=inst.rate_estimate,
                       fir_order=inst.fir_order if inst.rate_estimate == "fir" else np.nan,
                       cutoff_hz=(inst.fir_cutoff_hz if inst.rate_estimate == "fir" else
                                  inst.lowpass_cutoff_hz
                                  if inst.rate_estimate == "difference_lowpass" else np.nan),
                       test_bed=inst == Instruments(), laura2_deg=float(tL2))
            for f, d in zip(DELAY_HZ, delays):
                row[f"delay_ms_{f:g}_hz".replace(".", "p")] = 1e3 * d
            row["rate_noise_S1_deg_per_s"] = float(np.degrees(rate_noise_sd(inst, "S1")))
            row["rate_noise_S2_deg_per_s"] = float(np.degrees(rate_noise_sd(inst, "S2")))
            hm = np.array(a["hold_margin"])
            row["hold_doubled_radius_max"] = float(hm.max())
            row["hold_doubled_high_radius_max"] = float(np.max(a["hold"]))
            row["hold_doubled_share_unstable"] = float(np.mean(discrete_verdict(hm) ==
                                                               "unstable"))
            row["hold_zeta_limit"] = zeta_lim
            row["hold_zeta_capped"] = capped
            for meth, mat in CASES:
                key = f"{meth}_{mat}"
                r = np.array(a[key])
                v = discrete_verdict(r)
                row[f"{key}_n"] = int(r.size)
                row[f"{key}_share_stable"] = float(np.mean(v == "stable"))
                row[f"{key}_share_unstable"] = float(np.mean(v == "unstable"))
                if mat == "diagonal":
                    k = np.array(a[f"{key}_kappa"])
                    ok = v != "unstable"
                    row[f"{meth}_kappa_mean_per_s"] = float(k[ok].mean()) if ok.any() else np.nan
            rows.append(row)
    return pd.DataFrame(rows)
