"""Monte Carlo accuracy of the eq. 2.5 fit against the Cramér-Rao lower bound.

Synthetic two-mode decays with known parameters (close to the impact records:
100 Hz for 10 s, modes near 0.53 and 2.79 Hz with zeta 0.007 and 0.0033) in
white Gaussian noise at several signal-to-noise ratios
``SNR = 10 log10(mean(g^2) / sigma^2)`` are fitted by
:func:`mmlib.fitting.fit_decaying_sinusoids` (DFT start, least squares).  The
sample standard deviation of the fitted frequencies and decay rates is
compared with the bound ``sqrt(diag(J^-1))``, ``J = sum dg/dtheta
dg/dtheta^T / sigma^2`` at the true parameters (:func:`mmlib.fitting.crlb`).
Target: ``std / bound <= 1.5`` at SNR >= 20 dB.

A second, small table fits the same records at 20 dB with Nelder-Mead
(:func:`scipy.optimize.minimize`, the algorithm of MATLAB's ``fmins`` used in
the thesis) on the sum of squares from the same DFT start, to show the cost of
a derivative-free simplex: many more evaluations, and no standard errors; once
with tight tolerances (``xatol=1e-8``, ``fatol=1e-10``) and once with the
defaults of MATLAB's ``fmins`` (``TolX = TolFun = 1e-4``, at most ``200 n``
evaluations).

Run: ``python benchmarks/fit_crlb.py [--trials N]``.  Seeds are fixed
(``numpy.random.default_rng([2005, level, trial])``); the last line is
``worst_std_over_crlb_at_20dB=<x>``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

from mmlib.fitting import DecayingSinusoids, crlb, dft_peaks, fit_decaying_sinusoids  # noqa: E402

FS = 100.0
T = 10.0
FREQ_HZ = np.array([0.53, 2.79])
ZETA = np.array([0.007, 0.0033])
AMPLITUDE = np.array([15.0, 30.0])
PHASE = np.array([0.3, -1.0])
SNR_DB = (0.0, 10.0, 20.0, 30.0, 40.0)
SEED = 2005


def truth():
    w = 2 * np.pi * FREQ_HZ
    k = ZETA * w / np.sqrt(1 - ZETA ** 2)  # zeta = k / sqrt(k^2 + w^2)
    model, theta = DecayingSinusoids.from_modes(AMPLITUDE, k, FREQ_HZ, PHASE)
    return model, theta


def run(trials: int):
    t = np.arange(0.0, T, 1.0 / FS)
    model, theta = truth()
    g = model(t, theta)
    p_sig = np.mean(g ** 2)
    true = dict(f1=FREQ_HZ[0], f2=FREQ_HZ[1], k1=theta[1], k2=theta[5])
    rows = []
    worst20 = 0.0
    for li, snr in enumerate(SNR_DB):
        sigma = np.sqrt(p_sig / 10 ** (snr / 10))
        b = crlb(t, theta, sigma)
        bound = dict(f1=b.freq_hz_std[0], f2=b.freq_hz_std[1], k1=b.decay_std[0],
                     k2=b.decay_std[1])
        est = {q: [] for q in bound}
        fail = 0
        t0 = time.perf_counter()
        for i in range(trials):
            rng = np.random.default_rng([SEED, li, i])
            y = g + sigma * rng.standard_normal(t.size)
            try:
                f = fit_decaying_sinusoids(t, y, 2, clip_run=None)
            except ValueError:
                fail += 1
                continue
            est["f1"].append(f.freq_hz[0])
            est["f2"].append(f.freq_hz[1])
            est["k1"].append(f.decay_per_s[0])
            est["k2"].append(f.decay_per_s[1])
        dt = (time.perf_counter() - t0) / trials
        for q in bound:
            v = np.asarray(est[q])
            sd = float(np.std(v, ddof=1)) if v.size > 2 else np.nan
            ratio = sd / bound[q]
            rows.append(dict(snr_db=snr, param=q, true=true[q], bias=float(v.mean() - true[q])
                             if v.size else np.nan, std=sd, crlb_std=bound[q], ratio=ratio,
                             fits=v.size, refused=fail, ms_per_fit=1e3 * dt))
            if snr >= 20 and np.isfinite(ratio):
                worst20 = max(worst20, ratio)
    return rows, worst20


def nelder_mead(trials: int, snr: float = 20.0):
    """Nelder-Mead on the sum of squares from the same DFT start (fmins of the thesis)."""
    t = np.arange(0.0, T, 1.0 / FS)
    model, theta = truth()
    g = model(t, theta)
    sigma = np.sqrt(np.mean(g ** 2) / 10 ** (snr / 10))
    b = crlb(t, theta, sigma)
    li = SNR_DB.index(snr)
    out = {m: dict(f1=[], k1=[], nfev=[], s=0.0) for m in ("lsq", "nm", "nm4")}
    for i in range(trials):
        rng = np.random.default_rng([SEED, li, i])
        y = g + sigma * rng.standard_normal(t.size)
        t0 = time.perf_counter()
        f = fit_decaying_sinusoids(t, y, 2, clip_run=None)
        out["lsq"]["s"] += time.perf_counter() - t0
        out["lsq"]["f1"].append(f.freq_hz[0])
        out["lsq"]["k1"].append(f.decay_per_s[0])
        out["lsq"]["nfev"].append(f.nfev)
        # same starting point as the least squares: DFT peaks + linear amplitudes
        pk = dft_peaks(t, y, 2)
        w0, k0 = 2 * np.pi * pk.freq_hz, pk.decay_per_s
        B = np.column_stack([np.exp(-k0[j] * t) * fn(w0[j] * t) for j in range(2)
                             for fn in (np.sin, np.cos)])
        lin, *_ = np.linalg.lstsq(B, y, rcond=None)
        a, bb = lin[0::2], lin[1::2]
        x0 = np.column_stack([np.hypot(a, bb), k0, w0, np.arctan2(bb, a)]).ravel()
        for key, opts in (("nm", dict(maxfev=20000, xatol=1e-8, fatol=1e-10)),
                          ("nm4", dict(maxfev=1600, xatol=1e-4, fatol=1e-4))):
            t0 = time.perf_counter()
            res = minimize(lambda p: float(np.sum((model(t, p) - y) ** 2)), x0,
                           method="Nelder-Mead", options=opts)
            out[key]["s"] += time.perf_counter() - t0
            out[key]["f1"].append(res.x[2] / (2 * np.pi))
            out[key]["k1"].append(res.x[1])
            out[key]["nfev"].append(res.nfev)
    rows = []
    for name, d in out.items():
        label = {"lsq": "least_squares (trf)", "nm": "Nelder-Mead, tight tol.",
                 "nm4": "Nelder-Mead, fmins tol."}[name]
        rows.append(dict(method=label,
                         std_f1_over_crlb=np.std(d["f1"], ddof=1) / b.freq_hz_std[0],
                         std_k1_over_crlb=np.std(d["k1"], ddof=1) / b.decay_std[0],
                         median_nfev=float(np.median(d["nfev"])),
                         ms_per_fit=1e3 * d["s"] / trials))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=400, help="fits per SNR (default 400)")
    ap.add_argument("--nm-trials", type=int, default=30,
                    help="Nelder-Mead comparison fits (default 30)")
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    rows, worst20 = run(args.trials)
    print(f"eq. 2.5 fit vs Cramér-Rao bound: {args.trials} trials per SNR, fs = {FS:g} Hz, "
          f"T = {T:g} s, f = {FREQ_HZ.tolist()} Hz, zeta = {ZETA.tolist()}, "
          f"A = {AMPLITUDE.tolist()}")
    hdr = (f"{'SNR dB':>6} {'param':>5} {'true':>10} {'bias':>11} {'std':>10} {'CRLB std':>10} "
           f"{'std/CRLB':>8} {'fits':>5} {'refused':>7} {'ms/fit':>6}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(f"{r['snr_db']:6.0f} {r['param']:>5} {r['true']:10.5f} {r['bias']:11.3e} "
              f"{r['std']:10.3e} {r['crlb_std']:10.3e} {r['ratio']:8.3f} {r['fits']:5d} "
              f"{r['refused']:7d} {r['ms_per_fit']:6.2f}")
    if args.nm_trials > 0:
        print()
        print(f"Nelder-Mead vs least squares at 20 dB, {args.nm_trials} records, same DFT start:")
        for r in nelder_mead(args.nm_trials):
            print(f"  {r['method']:<24} std(f1)/CRLB = {r['std_f1_over_crlb']:6.3f}  "
                  f"std(k1)/CRLB = {r['std_k1_over_crlb']:6.3f}  median evaluations = "
                  f"{r['median_nfev']:7.0f}  {r['ms_per_fit']:8.1f} ms/fit")
    print(f"elapsed {time.perf_counter() - t_all:.1f} s")
    print(f"worst_std_over_crlb_at_20dB={worst20:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
