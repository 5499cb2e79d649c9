"""The damping measure kappa of §4.4, from a strain-energy record and from poles.

For vibration in one viscously damped mode the strain energy is
``V = exp(-kappa t) V_max sin^2(omega_e t + phi)`` (eq. 4.18), and
``kappa = 2 k`` (eq. 4.17) is the thesis's standard measure of damping
performance.  Two independent ways to obtain it:

1. :func:`fit_decay` -- from a time history ``V(t)`` (simulated or measured);
2. :func:`kappa_from_poles` -- ``kappa = 2 sigma`` of the dominant
   closed-loop pole ``s = -sigma + i omega`` of the linear model.

The named readings
------------------
The compendium reads κ of a closed loop three ways, named in :data:`READINGS`
and computed by :func:`reading` (the one entry point; the Chapter 5 studies,
:func:`mmlib.performance.case_kappa`, report all three):

* ``"first_mode"`` -- ``kappa = -2 Re s`` of the pole carrying the locked first
  structural mode (eq. 4.17; :func:`kappa_from_poles`, ``dominant="first_mode"``);
* ``"slowest_strain"`` -- ``-2 Re s`` of the least-damped pole that carries strain
  energy (``dominant="slowest_strain"``);
* ``"time_history"`` -- the decay constant of the strain energy of a simulated
  release, fitted (eq. 4.18; :func:`mmlib.simulate.free_response`, then
  :func:`fit_decay`).

The model fitted by :func:`fit_decay` (``method="sine2"``)
----------------------------------------------------------
``V(t) = exp(-kappa tau) [a + b cos(Omega tau) + c sin(Omega tau)] (+ d)``,
``tau = t - t_start``, ``Omega = 2 omega_e``.  Eq. 4.18 is the special case
``a = sqrt(b^2 + c^2)`` (``V`` touches zero twice a cycle); the general form
is exact for any single damped mode, including the complex (non-classically
damped) modes of a structure with joint damping, whose coordinates do not
pass through zero together.  ``a, b, c, d`` enter linearly; ``kappa`` and
``Omega`` are found by non-linear least squares
(:func:`scipy.optimize.least_squares`) started from the envelope estimate
below.  The standard error comes from the Jacobian at the solution,
``cov = s^2 (J^T J)^-1`` with ``s^2 = RSS / (n - p)``; it assumes independent
residuals and is optimistic when the model does not fit (beating of two
modes), which the goodness of fit ``r2 = 1 - RSS / TSS`` then shows.

The envelope (``method="envelope"``)
------------------------------------
``V`` is averaged over consecutive windows of exactly one oscillation period
``2 pi / Omega``; for the model above each window mean is
``exp(-kappa t_k)`` times the same constant, so a straight-line fit of
``ln(mean)`` against window centre has slope ``-kappa`` (ordinary least
squares, standard error from its residuals).  Averaging makes it insensitive
to zero-mean noise and to the phase of the oscillation.

References
----------
Van Vliet (1997), §4.4 (eq. 4.17-4.18), §3.4.1 (dominant pole), §5.1.2,
§6.2 (Figure 6.3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import least_squares

from . import checks, simulate
from .modal import dominant_mode, eig_checked, eig_checked_batch

__all__ = ["DecayFit", "fit_decay", "oscillation_frequency", "PoleKappa", "kappa_from_poles",
           "BatchKappa", "kappa_from_poles_batch", "READINGS", "reading"]


# --------------------------------------------------------------------------
# time-history fit
# --------------------------------------------------------------------------
@dataclass
class DecayFit:
    """Result of :func:`fit_decay`.

    Attributes
    ----------
    kappa, stderr : float
        Decay constant of the strain energy and its standard error (1/s).
    omega : float
        Vibration frequency ``omega_e`` (rad/s; ``V`` oscillates at twice it).
    freq_hz : float
        ``omega / 2 pi``.
    r2 : float
        Goodness of fit: ``1 - RSS/TSS`` of ``V`` (``"sine2"``) or of
        ``ln(window mean)`` (``"envelope"``).
    method : str
    t_start, t_end : float
        Fit window actually used (s).
    n : int
        Samples (``"sine2"``) or windows (``"envelope"``) fitted.
    params : dict
        ``a, b, c, d`` of the model (``"sine2"``) or ``intercept`` (``"envelope"``).
    """

    kappa: float
    stderr: float
    omega: float
    freq_hz: float
    r2: float
    method: str
    t_start: float
    t_end: float
    n: int
    params: dict = field(default_factory=dict)

    def predict(self, t) -> np.ndarray:
        """Fitted ``V`` (``"sine2"``) or its period mean (``"envelope"``) at ``t``."""
        tau = np.asarray(t, float) - self.t_start
        e = np.exp(-self.kappa * tau)
        p = self.params
        if self.method == "sine2":
            W = 2.0 * self.omega
            return e * (p["a"] + p["b"] * np.cos(W * tau) + p["c"] * np.sin(W * tau)) + p["d"]
        return np.exp(p["intercept"]) * e


def _pencil(t, V, N):
    """Matrix-pencil poles (continuous time) of V resampled to N uniform points."""
    tu = np.linspace(t[0], t[-1], N)
    y = np.interp(tu, t, V)
    dt = tu[1] - tu[0]
    L = min(max(N // 4, 4), 160)  # pencil parameter; capped to keep the Gram matrix small
    Y = np.lib.stride_tricks.sliding_window_view(y, L + 1)
    M = 4  # decaying mean, the oscillating pair, one spare for a floor/other mode
    # leading right singular vectors of Y from the (L+1)x(L+1) Gram matrix: same subspace as
    # the SVD, at a fraction of its cost
    Ys = Y / max(np.abs(Y).max(), 1e-300)
    w, U = np.linalg.eigh(Ys.T @ Ys)
    Vh = U[:, np.argsort(w)[::-1][:M]].T
    V1, V2 = Vh[:, :-1], Vh[:, 1:]
    z = np.linalg.eigvals(np.linalg.pinv(V1.T) @ V2.T)
    z = z[np.abs(z) > 0]
    return np.log(z.astype(complex)) / dt, dt


def _frequency(t, V):
    """``(Omega, kappa0)``: see :func:`oscillation_frequency`."""
    n = t.size
    N = min(n, 400)
    for _ in range(2):
        s, dt = _pencil(t, V, N)
        osc = s[(s.imag > 1e-9 / dt) & (s.imag < 0.999 * np.pi / dt)]
        if osc.size == 0:
            raise ValueError("V shows no oscillation in the fit window")
        # the oscillating pair of V decays like its mean: take the least damped
        k = int(np.argmin(np.abs(osc.real)))
        Omega, k0 = float(osc[k].imag), float(max(-osc[k].real, 0.0))
        if 2 * np.pi / (Omega * dt) >= 8 or N == n:
            break
        N = min(n, int(np.ceil((t[-1] - t[0]) * Omega / (2 * np.pi) * 12)))
    return Omega, max(k0, 1e-12)


def oscillation_frequency(t, V) -> float:
    """Dominant angular frequency ``Omega`` (rad/s) of the oscillation in ``V``.

    Matrix-pencil estimate (Hua & Sarkar 1990): ``V`` is resampled to at
    most 400 uniform points (more if that would give fewer than eight per
    oscillation), the Hankel matrix of pencil parameter ``N/4`` is reduced
    by singular value decomposition to rank four (the decaying mean, the
    oscillating pair of eq. 4.18 and one spare for a noise floor or another
    mode) and the least-damped oscillating pole gives ``Omega`` (and a first
    ``kappa``).  The rank truncation makes it robust to noise.
    Used to start the fit, which refines it.
    """
    t, V = checks.check_series(t, V, what="V")
    return _frequency(t, V)[0]


def _envelope(t, V, Omega):
    """Period means of V on consecutive windows of length 2 pi / Omega."""
    Tp = 2 * np.pi / Omega
    I = cumulative_trapezoid(V, t, initial=0.0)
    nwin = int(np.floor((t[-1] - t[0]) / Tp + 1e-9))
    starts = t[0] + Tp * np.arange(nwin)
    means = (np.interp(starts + Tp, t, I) - np.interp(starts, t, I)) / Tp
    return starts + 0.5 * Tp, means


def _linfit(x, y):
    X = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    res = y - X @ coef
    dof = max(x.size - 2, 1)
    s2 = res @ res / dof
    cov = s2 * np.linalg.inv(X.T @ X)
    tss = np.sum((y - y.mean()) ** 2)
    r2 = 1.0 - (res @ res) / tss if tss > 0 else 1.0
    return coef, np.sqrt(np.diag(cov)), r2


def fit_decay(t, V, *, t_start: float | None = None, t_end: float | None = None,
              method: str = "sine2", offset: bool = False, min_cycles: float = 3.0,
              min_samples_per_cycle: float = 8.0, min_significance: float = 3.0,
              envelope_floor: float = 1e-9) -> DecayFit:
    """Fit the decay constant ``kappa`` of a strain-energy record (eq. 4.18).

    Parameters
    ----------
    t : ndarray
        Times (s), strictly increasing (any spacing).
    V : ndarray
        Strain energy (J) at ``t``.
    t_start, t_end : float, optional
        Fit window (default the whole record).  Start after the transient of
        faster modes (an initial base deflection also excites the second mode,
        which dies out first) so that one mode dominates, as eq. 4.18 assumes.
    method : {"sine2", "envelope"}
        ``"sine2"`` (default): least squares of the single-mode model of the
        module docstring on every sample.  ``"envelope"``: straight line
        through the logarithm of one-period means.
    offset : bool
        Fit a constant ``d`` as well (``"sine2"`` only): the mean of the noise
        energy in a measured record.  Default False (eq. 4.18 has none).
    min_cycles : float
        Refuse windows with fewer oscillations of ``V`` (period
        ``pi / omega_e``).
    min_samples_per_cycle : float
        Refuse records sampled more coarsely than this per oscillation of ``V``.
    envelope_floor : float
        One-period means below this fraction of the largest are left out of
        the envelope line (round-off of a record that has decayed away); so
        are means less than five standard errors above zero, the noise
        standard deviation being estimated from the second differences of
        ``V`` (median absolute deviation).
    min_significance : float
        Refuse the record as "not decaying" unless ``kappa >= min_significance
        * stderr`` and ``kappa > 0``.

    Returns
    -------
    DecayFit
        With ``kappa`` and ``stderr`` in 1/s.

    Raises
    ------
    ValueError
        For arrays of different length, non-finite values, non-increasing
        ``t``, a window that is empty, too short or too coarsely sampled, or
        a record that is not decaying.

    References
    ----------
    Van Vliet (1997), §4.4, eq. 4.17-4.18; §5.1.2 ("an exponential curve fit
    to the strain energy response").
    """
    t, V = checks.check_series(t, V, what="V")
    if method not in ("sine2", "envelope"):
        raise ValueError(f"method must be 'sine2' or 'envelope', got {method!r}")
    lo = t[0] if t_start is None else float(t_start)
    hi = t[-1] if t_end is None else float(t_end)
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        raise ValueError(f"fit window t_start={lo!r}, t_end={hi!r} is empty or not finite")
    sel = (t >= lo) & (t <= hi)
    if sel.sum() < 16:
        raise ValueError(f"record too short: {int(sel.sum())} samples in the fit window "
                         "(need at least 16)")
    t, V = t[sel], V[sel]
    if np.max(np.abs(V)) == 0:
        raise ValueError("V is identically zero in the fit window")
    T = t[-1] - t[0]
    Omega, k0 = _frequency(t, V)
    t_eff = min(T, np.log(1e3) / k0)  # where a decay at k0 has spent 99.9 % of its energy
    cycles = t_eff * Omega / (2 * np.pi)
    if cycles < min_cycles:
        raise ValueError(f"record too short: {cycles:.2f} oscillations of V in the fit window "
                         f"while it holds most of its energy (need min_cycles = {min_cycles:g}); "
                         "use a longer window or a finer sampling")
    per_cycle = (t.size - 1) / (T * Omega / (2 * np.pi))
    if per_cycle < min_samples_per_cycle:
        raise ValueError(f"record too coarsely sampled: {per_cycle:.1f} samples per oscillation "
                         f"of V (need {min_samples_per_cycle:g})")

    # envelope estimate (also the start of the least-squares fit)
    tc, means = _envelope(t, V, Omega)
    # noise standard deviation from second differences (robust, MAD)
    d2 = np.diff(V, 2)
    sig = 1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0)
    m_win = max(1.0, t.size * (2 * np.pi / Omega) / T)
    ok = (means > envelope_floor * max(means.max(), 0.0)) & (means > 5.0 * sig / np.sqrt(m_win))
    if ok.sum() < 3:
        raise ValueError("record is not decaying: fewer than 3 one-period means of V are positive")
    (b0, b1), (_, se1), r2_env = _linfit(tc[ok] - t[0], np.log(means[ok]))
    kappa0, se0 = -b1, se1

    if method == "envelope":
        res = DecayFit(kappa0, se0, Omega / 2, Omega / (4 * np.pi), r2_env, method, float(t[0]),
                       float(t[-1]), int(ok.sum()), dict(intercept=b0))
    else:
        scale = np.max(np.abs(V))
        y = V / scale
        tau = t - t[0]

        def basis(kap, W):
            e = np.exp(-kap * tau)
            cols = [e, e * np.cos(W * tau), e * np.sin(W * tau)]
            if offset:
                cols.append(np.ones_like(tau))
            return np.column_stack(cols)

        lin0, *_ = np.linalg.lstsq(basis(kappa0, Omega), y, rcond=None)
        p0 = np.concatenate([[kappa0 * T, Omega * T], lin0])

        def resid(p):
            kap, W = p[0] / T, p[1] / T
            return basis(kap, W) @ p[2:] - y

        def jac(p):
            # the exact derivatives of resid: d/dp0 = -tau f / T and d/dp1 = tau
            # e (c cos - b sin) / T, f the decaying part; d/d(a, b, c, d) = the basis
            kap, W = p[0] / T, p[1] / T
            B = basis(kap, W)
            f = B[:, :3] @ p[2:5]
            dW = tau * (p[4] * B[:, 1] - p[3] * B[:, 2])
            return np.column_stack([-tau * f / T, dW / T, B])

        # kappa >= 0 and Omega within 30 % of the spectral estimate keep the
        # fit on the oscillation that the window shows
        lb = np.full(p0.size, -np.inf)
        ub = np.full(p0.size, np.inf)
        lb[0], lb[1], ub[1] = 0.0, 0.7 * Omega * T, 1.3 * Omega * T
        p0[0] = np.clip(p0[0], 0.0, None)
        sol = least_squares(resid, p0, jac=jac, bounds=(lb, ub), method="trf", x_scale="jac")
        J = sol.jac
        r = sol.fun
        dof = max(y.size - p0.size, 1)
        s2 = r @ r / dof
        try:
            cov = s2 * np.linalg.inv(J.T @ J)
        except np.linalg.LinAlgError:
            cov = np.full((p0.size, p0.size), np.inf)
        kap = sol.x[0] / T
        se = float(np.sqrt(abs(cov[0, 0]))) / T
        tss = np.sum((y - y.mean()) ** 2)
        r2 = 1.0 - (r @ r) / tss if tss > 0 else 1.0
        lin = sol.x[2:] * scale
        params = dict(a=lin[0], b=lin[1], c=lin[2], d=lin[3] if offset else 0.0)
        W = abs(sol.x[1] / T)
        res = DecayFit(float(kap), se, W / 2, W / (4 * np.pi), float(r2), method, float(t[0]),
                       float(t[-1]), int(y.size), params)
    if not (res.kappa > 0 and res.kappa >= min_significance * res.stderr):
        raise ValueError(
            f"record is not decaying: kappa = {res.kappa:.4g} 1/s with standard error "
            f"{res.stderr:.3g} (need kappa > 0 and kappa >= {min_significance:g} stderr)")
    return res


# --------------------------------------------------------------------------
# from the closed-loop poles
# --------------------------------------------------------------------------
@dataclass
class PoleKappa:
    """Result of :func:`kappa_from_poles`.

    Attributes
    ----------
    kappa : float
        ``2 sigma`` of the dominant pole (1/s).
    pole : complex
        The dominant pole ``-sigma + i omega`` (upper half plane).
    freq_hz, zeta : float
        Its damped frequency and damping ratio.
    dominant : str
        The rule used.
    poles, strain_share, first_mode_overlap : ndarray
        All oscillatory, non-zero poles (upper half plane) considered, the
        share of strain energy in each (see :func:`kappa_from_poles`) and the
        overlap of its elastic part with the locked dominant mode.
    """

    kappa: float
    pole: complex
    freq_hz: float
    zeta: float
    dominant: str
    poles: np.ndarray
    strain_share: np.ndarray
    first_mode_overlap: np.ndarray


#: The rules :func:`kappa_from_poles` and :func:`kappa_from_poles_batch` pick the pole by.
DOMINANT_RULES = ("first_mode", "slowest_strain", "least_damped", "lowest_frequency")


def _check_inputs(A, M, K, dominant: str) -> None:
    """Finite ``A``, ``M``, ``K`` and a known pole rule, or ValueError."""
    for nm, X in (("A", A), ("M", M), ("K", K)):
        if not np.all(np.isfinite(X)):
            raise ValueError(f"{nm} contains non-finite entries")
    if dominant not in DOMINANT_RULES:
        raise ValueError(f"dominant must be one of {DOMINANT_RULES}, got {dominant!r}")


def kappa_from_poles(A, M, K, *, dominant: str = "first_mode", e_idx=None, mode: int = 0,
                     min_share: float = 0.05, zero_tol: float = 1e-8) -> PoleKappa:
    """``kappa = 2 sigma`` of the dominant closed-loop pole (eq. 4.17-4.18).

    A pole ``s = -sigma + i omega`` with eigenvector ``[v, s v]`` contributes
    ``q_e ~ exp(-sigma t)``, hence strain energy ``~ exp(-2 sigma t)``:
    ``kappa = 2 sigma``.  Only oscillatory poles (``omega > 0``) that are not
    zero are candidates (rigid-body and real, non-oscillating poles do not
    produce the ``sin^2`` decay of eq. 4.18).

    Parameters
    ----------
    A : ndarray, shape (2n, 2n), or object with attribute ``A``
        Closed-loop state matrix for ``x = [q, q']``
        (:func:`mmlib.gains.closed_loop`).
    M, K : ndarray, shape (n, n)
        Mass matrix and *structural* stiffness (joint gains excluded; zero
        rows for the micro-manipulator joints, eq. 3.2).
    dominant : {"first_mode", "slowest_strain", "least_damped", "lowest_frequency"}
        Which pole is dominant.

        * ``"first_mode"`` (default): the pole carrying the locked dominant
          mode -- largest overlap (``K_ee``-metric cosine) of its elastic part
          with mode ``mode`` of ``(M_ee, K_ee)`` among poles with strain share
          ``>= min_share``.  §3.4.1 defines the dominant mode with the
          micro-manipulator locked and §4.4 assumes it dominates ``V``.
        * ``"slowest_strain"``: the least-damped pole with strain share
          ``>= min_share`` (the asymptotic decay rate of ``V`` for a generic
          initial condition).
        * ``"least_damped"``: the least-damped candidate, whatever it carries
          (can be an undamped joint mode with no strain energy).
        * ``"lowest_frequency"``: literal §3.4.1, "the pole which lies
          closest to the real axis".
    e_idx : sequence of int, optional
        Elastic coordinates (default: those with a non-zero row of ``K``).
    mode : int
        Locked mode to track for ``"first_mode"``.
    min_share : float
        Minimum strain share ``v^H K v / (v^H K v + |s|^2 v^H M v)`` (0.5 for
        an undamped structural mode, 0 for a joint mode without structural
        motion).
    zero_tol : float
        Poles with ``|s| <= zero_tol * max|s|`` are zero (rigid) poles;
        ``omega <= zero_tol * max|s|`` is non-oscillatory.

    Raises
    ------
    ValueError
        For inconsistent shapes, non-finite input, an unknown rule, or when no
        pole qualifies.

    References
    ----------
    Van Vliet (1997), §3.4.1, §4.4 (eq. 4.17-4.18).
    """
    A = np.asarray(getattr(A, "A", A), float)
    M = np.asarray(M, float)
    K = np.asarray(K, float)
    n = M.shape[0] if M.ndim == 2 else -1
    if M.ndim != 2 or K.shape != M.shape or A.shape != (2 * n, 2 * n):
        raise ValueError(f"need M, K of shape (n, n) and A of shape (2n, 2n); got M {M.shape}, "
                         f"K {K.shape}, A {A.shape}")
    _check_inputs(A, M, K, dominant)
    if e_idx is None:
        scale = max(np.abs(K).max(), 1e-300)
        e_idx = [i for i in range(n) if np.abs(K[i]).max() > 1e-12 * scale]
    e_idx = list(e_idx)
    if not e_idx:
        raise ValueError("K has no elastic coordinates (all rows zero)")
    s, W = eig_checked(A)
    smax = max(np.abs(s).max(), 1e-300)
    cand = np.flatnonzero((np.abs(s) > zero_tol * smax) & (s.imag > zero_tol * smax))
    if cand.size == 0:
        raise ValueError("no oscillatory, non-zero closed-loop pole")
    s = s[cand]
    Vq = W[:n, cand]
    strain = np.real(np.einsum("ik,ij,jk->k", Vq.conj(), K, Vq))
    kin = np.abs(s) ** 2 * np.real(np.einsum("ik,ij,jk->k", Vq.conj(), M, Vq))
    share = strain / np.where(strain + kin > 0, strain + kin, 1.0)
    Kee = K[np.ix_(e_idx, e_idx)]
    Mee = M[np.ix_(e_idx, e_idx)]
    _, qref = dominant_mode(Mee, Kee, mode=mode, shape_norm="mass")
    Ve = Vq[e_idx]
    num = np.abs(qref @ Kee @ Ve)
    den = np.sqrt((qref @ Kee @ qref) * np.real(np.einsum("ik,ij,jk->k", Ve.conj(), Kee, Ve)))
    overlap = num / np.where(den > 0, den, 1.0)
    sigma = -s.real
    if dominant == "first_mode":
        ok = share >= min_share
        if not ok.any():
            raise ValueError(f"no pole carries strain share >= min_share = {min_share:g}")
        k = int(np.flatnonzero(ok)[np.argmax(overlap[ok])])
    elif dominant == "slowest_strain":
        ok = share >= min_share
        if not ok.any():
            raise ValueError(f"no pole carries strain share >= min_share = {min_share:g}")
        k = int(np.flatnonzero(ok)[np.argmin(sigma[ok])])
    elif dominant == "least_damped":
        k = int(np.argmin(sigma))
    else:
        k = int(np.argmin(s.imag))
    sk = complex(s[k])
    return PoleKappa(float(2 * sigma[k]), sk, float(sk.imag / (2 * np.pi)),
                     float(-sk.real / abs(sk)), dominant, s, share, overlap)


@dataclass
class BatchKappa:
    """Result of :func:`kappa_from_poles_batch`: one entry per closed loop.

    Attributes
    ----------
    kappa : ndarray, shape (N,)
        ``2 sigma`` of the dominant pole (1/s).
    pole : ndarray of complex
    freq_hz, zeta : ndarray
    poles : ndarray of complex, shape (N, 2n)
        Every pole of each closed loop (the decomposition the κ came from), for a
        stability verdict (:func:`mmlib.closedloop.verdict`) without a second one.
    """

    kappa: np.ndarray
    pole: np.ndarray
    freq_hz: np.ndarray
    zeta: np.ndarray
    poles: np.ndarray


def kappa_from_poles_batch(A, M, K, *, dominant: str = "first_mode", e_idx=None, mode: int = 0,
                           min_share: float = 0.05, zero_tol: float = 1e-8,
                           missing: str = "raise") -> BatchKappa:
    """:func:`kappa_from_poles` for a stack of closed loops, decomposed in one call.

    The same candidates (oscillatory, non-zero poles), strain shares,
    first-mode overlaps and dominance rules as :func:`kappa_from_poles`, on
    a 3-D array of state matrices: one :func:`mmlib.modal.eig_checked_batch`
    (eigenvector residual checks kept) and one batched generalized
    eigenproblem for the locked modes (Cholesky of ``M_ee``), instead of a
    Python loop of small decompositions.

    Parameters
    ----------
    A : ndarray, shape (N, 2n, 2n)
    M, K : ndarray, shape (N, n, n) or (n, n)
        Mass and structural stiffness per closed loop (or one for all).
    dominant : {"first_mode", "slowest_strain", "least_damped", "lowest_frequency"}
    e_idx, mode, min_share, zero_tol
        As :func:`kappa_from_poles`; ``e_idx`` defaults to the coordinates
        with a non-zero row of ``K`` in *every* closed loop.
    missing : {"raise", "nan"}
        A closed loop without a qualifying pole raises (default, as
        :func:`kappa_from_poles`) or gets NaN (for optimisers, which must
        treat NaN as infeasible).

    Returns
    -------
    BatchKappa

    Raises
    ------
    ValueError
        For inconsistent shapes, non-finite input, an unknown rule, or when
        no pole of some closed loop qualifies (naming its index).

    References
    ----------
    Van Vliet (1997), §3.4.1, §4.4 (eq. 4.17-4.18).
    """
    A = np.asarray(A, float)
    if A.ndim != 3:
        raise ValueError(f"A must have shape (N, 2n, 2n), got {A.shape}")
    N, m = A.shape[0], A.shape[1]
    n = m // 2
    M = np.broadcast_to(np.asarray(M, float), (N, n, n))
    K = np.broadcast_to(np.asarray(K, float), (N, n, n))
    if A.shape != (N, 2 * n, 2 * n) or m != 2 * n:
        raise ValueError(f"need A of shape (N, 2n, 2n) and M, K of (N, n, n); got A {A.shape}")
    _check_inputs(A, M, K, dominant)
    if e_idx is None:
        scale = np.maximum(np.abs(K).max(axis=(1, 2)), 1e-300)
        nz = np.abs(K).max(axis=2) > 1e-12 * scale[:, None]
        e_idx = [i for i in range(n) if nz[:, i].all()]
    e_idx = list(e_idx)
    if not e_idx:
        raise ValueError("K has no elastic coordinates (all rows zero)")
    s, W = eig_checked_batch(A)
    smax = np.maximum(np.abs(s).max(axis=1), 1e-300)[:, None]
    cand = (np.abs(s) > zero_tol * smax) & (s.imag > zero_tol * smax)
    Vq = W[:, :n, :]
    strain = np.real(np.einsum("Nik,Nij,Njk->Nk", Vq.conj(), K, Vq))
    kin = np.abs(s) ** 2 * np.real(np.einsum("Nik,Nij,Njk->Nk", Vq.conj(), M, Vq))
    tot = strain + kin
    share = strain / np.where(tot > 0, tot, 1.0)
    Kee = K[:, e_idx][:, :, e_idx]
    Mee = M[:, e_idx][:, :, e_idx]
    L = np.linalg.cholesky(Mee)
    Li = np.linalg.inv(L)
    _, U = np.linalg.eigh(Li @ Kee @ np.swapaxes(Li, 1, 2))
    qref = np.einsum("Nji,Nj->Ni", Li, U[:, :, mode])  # L^-T u: mass-normalised mode
    Ve = Vq[:, e_idx, :]
    num = np.abs(np.einsum("Ni,Nij,Njk->Nk", qref, Kee, Ve))
    qq = np.einsum("Ni,Nij,Nj->N", qref, Kee, qref)
    vv = np.real(np.einsum("Nik,Nij,Njk->Nk", Ve.conj(), Kee, Ve))
    den = np.sqrt(qq[:, None] * vv)
    overlap = num / np.where(den > 0, den, 1.0)
    sigma = -s.real
    if dominant in ("first_mode", "slowest_strain"):
        ok = cand & (share >= min_share)
    else:
        ok = cand
    if missing not in ("raise", "nan"):
        raise ValueError(f"missing must be 'raise' or 'nan', got {missing!r}")
    bad = np.flatnonzero(~ok.any(axis=1))
    if bad.size and missing == "raise":
        raise ValueError(f"closed loop {int(bad[0])}: no oscillatory pole qualifies "
                         f"(min_share = {min_share:g}); {bad.size} of {N} closed loops")
    if dominant == "first_mode":
        score = np.where(ok, overlap, -np.inf)
        k = np.argmax(score, axis=1)
    elif dominant in ("slowest_strain", "least_damped"):
        k = np.argmin(np.where(ok, sigma, np.inf), axis=1)
    else:
        k = np.argmin(np.where(ok, s.imag, np.inf), axis=1)
    sk = s[np.arange(N), k]
    sk[bad] = np.nan
    return BatchKappa(2 * (-sk.real), sk, sk.imag / (2 * np.pi), -sk.real / np.abs(sk), s)


# --------------------------------------------------------------------------
# the named readings
# --------------------------------------------------------------------------
#: The κ readings of a closed loop, by name: what each one is (see the module notes).
READINGS = {
    "first_mode": "first-mode pole: kappa = -2 Re s of the closed-loop pole carrying the "
                  "locked first structural mode (eq. 4.17)",
    "slowest_strain": "slowest strain-carrying pole: kappa = -2 Re s of the least-damped "
                      "closed-loop pole with a strain share of at least min_share (eq. 4.17)",
    "time_history": "time history: decay constant of the strain energy of the simulated "
                    "release, fitted over a stated window (eq. 4.18; the studies' window: "
                    "mmlib.performance.FitWindow)",
}


def reading(cl, M, K, name: str = "first_mode", *, x0=None, t=None, **options):
    """κ of the closed loop ``cl`` by the named reading of :data:`READINGS`.

    Parameters
    ----------
    cl : ClosedLoop or ndarray, shape (2n, 2n)
        Closed loop (:func:`mmlib.gains.closed_loop`) or its state matrix ``A``.
    M, K : ndarray, shape (n, n)
        Mass and *structural* stiffness (joint gains excluded, eq. 3.2).
    name : {"first_mode", "slowest_strain", "time_history"}
    x0, t : ndarray
        ``"time_history"`` only: the initial state of the release
        (:func:`mmlib.simulate.base_deflection_state`) and the sample times.
    **options
        Passed on: to :func:`kappa_from_poles` for the pole readings (``e_idx``,
        ``mode``, ``min_share``, ``zero_tol``), to :func:`fit_decay` for
        ``"time_history"`` (``t_start``, ``t_end``, ``method``, ...).

    Returns
    -------
    PoleKappa or DecayFit
        :func:`kappa_from_poles` with ``dominant=name`` for the pole readings; for
        ``"time_history"`` :func:`fit_decay` of ``V = 1/2 q^T K q`` of the exact
        response ``expm(A t) x0`` (:func:`mmlib.simulate.free_response`).  Its
        ``kappa`` is the reading (1/s).

    Raises
    ------
    ValueError
        For an unknown name, a missing or superfluous release, or where the
        computation refuses (no qualifying pole, a record that is not decaying).

    References
    ----------
    Van Vliet (1997), §3.4.1, §4.4 (eq. 4.17-4.18), §5.1.2.
    """
    if name not in READINGS:
        raise ValueError(f"name must be one of {tuple(READINGS)}, got {name!r}")
    if name != "time_history":
        if x0 is not None or t is not None:
            raise ValueError(f"the {name!r} reading is of the poles: x0 and t are for "
                             "'time_history'")
        return kappa_from_poles(cl, M, K, dominant=name, **options)
    if x0 is None or t is None:
        raise ValueError("the 'time_history' reading simulates a release: give x0 and t")
    A = np.asarray(getattr(cl, "A", cl), float)
    K = np.asarray(K, float)
    X = simulate.free_response(A, x0, t)
    V = simulate.strain_energy(X[:, :K.shape[0]], K)
    return fit_decay(t, V, **options)
