"""The test bed's joint-rate estimate: the readings of §2.5.2 and what each changes.

A results module of the test bed itself, like :mod:`mmlib.results.testbed_budget`: it
reads one study, :func:`mmlib.testbed.rate_filters.rate_filter_study`, where every
computation of its table lives.  §2.5.2 names a backward difference smoothed by "FIR and
IIR filter functions" and says that a 50th-order FIR can be maintained at 4000 Hz; it
does not say which filter the Chapter 6 experiments used, nor its cut-off.  The test bed
records with the 50th-order FIR at 100 Hz; the table shows what the other readings
would change, from eigenvalues of the discrete truth loop (no records).

Registered tables
-----------------
``rate_filter_options``
    Per rate estimate (:data:`mmlib.testbed.rate_filters.OPTIONS`) and LAURA angle:
    its delay behind the true derivative at the structural frequencies, the rate noise
    of encoder quantisation, the stiff-PD hold's damping limit under the 6 dB rule, and,
    over the 45 degree grid, the shares of stable diagonal P-PED, full P-PED and
    diagonal IM loops and the mean first-mode κ of IM and P-PED.

References
----------
Van Vliet (1997), §2.5.1-2.5.2, §6.1-6.2.
"""

from __future__ import annotations

import pandas as pd

from ..testbed.rate_filters import rate_filter_study
from .registry import register

__all__ = ["rate_filter_options"]


@register("rate_filter_options", description="The joint-rate estimate of §2.5.2 read as a "
          "50th-order FIR (the test bed's), shorter FIRs, a backward difference through a "
          "first-order low-pass or the raw difference: delay, quantisation rate noise, the "
          "stiff-PD hold's zeta limit, and the discrete truth loop's stability shares and "
          "first-mode kappa of P-PED and IM (eigenvalues, 45 deg grid)")
def rate_filter_options() -> pd.DataFrame:
    """``option, rate_estimate`` (``fir``, ``difference_lowpass``, ``difference``),
    ``fir_order``, ``cutoff_hz`` (the FIR's or the low-pass's), ``test_bed`` (the option
    the records of ``data/raw`` were made with), ``laura2_deg``;

    ``delay_ms_0p5_hz`` ... ``delay_ms_51_hz``: the rate estimate's phase lag behind the
    true derivative as a delay, at the first two modes of Table 2.5, the third peak of
    §2.4.1 and the 51 Hz joint mode where the hold is lost (half a sample of the backward
    difference included, the ZOH's half sample not: it is common to all);
    ``rate_noise_S1_deg_per_s``, ``rate_noise_S2_deg_per_s`` (S3 as S2): standard
    deviation of the rate noise from encoder quantisation alone (the error as white noise
    of variance q^2/12 through the estimate; a moving joint);

    ``hold_doubled_radius_max``: largest spectral radius over the grid (at this LAURA
    angle) of the adopted stiff-PD hold (5 Hz, zeta 0.05) with both gains doubled (the
    structural first mode, just below one), ``hold_doubled_high_radius_max`` the same
    over the modes above 20 Hz, ``hold_doubled_share_unstable``; ``hold_zeta_limit``:
    the largest hold zeta (0.01 steps) that keeps the 6 dB rule of the test bed's hold at
    every configuration of both LAURA angles (0.05 for the test bed's FIR),
    ``hold_zeta_capped`` where the search stopped at zeta = 1 still stable;

    for ``pped_diagonal``, ``pped_full`` and ``im_diagonal`` (the design-model gains of
    the records, zeta = 0.5, IM with the 7 % reduction): ``_n`` configurations with
    gains, ``_share_stable`` and ``_share_unstable`` of the discrete truth loop's verdicts
    (the rest marginal: full P-PED's rank-2 P leaves an eigenvalue on the unit circle);
    ``pped_kappa_mean_per_s``, ``im_kappa_mean_per_s``: mean κ of the discrete loop's
    first-mode pole over the configurations where the diagonal loop is not unstable --
    eigenvalue-based on the discrete truth loop, not records (a predictor of the Chapter
    6 verdicts that records made with the option would give).
    """
    return rate_filter_study().copy()
