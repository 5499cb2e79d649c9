"""Optimal spring and damper gains for the two-mass absorber (P-PED).

The P-PED gains of §3.3.3 are computed separately for each translational
mass-spring-damper system: a base mass ``m_b`` on a spring ``k_b`` to ground,
and the micro-manipulator mass ``m_r`` attached to ``m_b`` by the controlled
spring ``k_r`` and damper ``c_r``.  Torres' criterion is to choose
``(k_r, c_r)`` to "maximize the damping of the system dominant poles", i.e.
the damping of the least-damped pole.

This module provides

- :func:`system_matrix` -- ``A`` of eq. (B.1), derived from Newton's laws
  (the printed eq. B.2 has sign errors, see :func:`printed_system_matrix_B2`);
- :func:`characteristic_polynomial` -- eq. (B.3);
- :func:`optimal_gains_analytic` -- the repeated-pole design, eq. (B.5)-(B.8);
- :func:`optimal_gains_numeric` -- an independent numerical max-min
  optimisation of the same criterion;
- :func:`damping_ratios`, :func:`min_damping_ratio` -- the pole measures used.

Findings (checked in ``tests/test_msd.py``)
------------------------------------------
* Printed B.2 has three sign errors (entries (3,2), (3,4), (4,4), 1-based);
  B.3 is the determinant of the *correct* matrix, not of B.2 as printed.
* For ``m_r < 4 m_b`` B.5-B.8 (evaluated in complex arithmetic) give real
  gains, all four poles at one complex-conjugate location, damping ratio
  ``sqrt(m_r / (4 m_b))``, and this coincides with the numerical max-min
  optimum.
* For ``m_r = 4 m_b`` all four poles coincide at ``-sqrt(k_b/(m_b+m_r))``.
* For ``m_r > 4 m_b`` B.5-B.8 give two distinct *real, stable, double* poles.
  Every pole then has damping ratio 1, so the design is *tied* for the
  maximum of the damping-ratio criterion -- but it is not unique: a whole
  2-D region of ``(k_r, c_r)`` gives four real poles.  Under the natural
  tie-break (fastest decay of the slowest pole) the repeated-pole design is
  *not* optimal; e.g. for ``m_r = 8 m_b`` its slowest pole decays at
  ``0.138 omega_b`` whereas ``0.227 omega_b`` is attainable with all-real
  poles, by a slow triple pole (:func:`triple_root_gains`), which is where
  :func:`optimal_gains_numeric` converges.

References
----------
C. J. Van Vliet (1997), §3.3.3 and Appendix B, eq. (B.1)-(B.8).
M. A. Torres, S. Dubowsky, A. C. Pisoni, Vibration control of deployment
structures' long-reach space manipulators: the P-PED method, Proc. IEEE ICRA,
pp. 2498-2504, 1996.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize as opt

__all__ = [
    "MSDGains",
    "system_matrix",
    "printed_system_matrix_B2",
    "characteristic_polynomial",
    "damping_ratios",
    "min_damping_ratio",
    "repeated_poles_B5_B6",
    "triple_root_gains",
    "optimal_gains_analytic",
    "optimal_gains_numeric",
    "regime",
]

#: Regimes of eq. (B.5)-(B.6), by the sign of ``m_r - 4 m_b``.
REGIMES = ("under-damped", "critical", "over-damped")


@dataclass(frozen=True)
class MSDGains:
    """Absorber gains and the resulting closed-loop poles.

    Attributes
    ----------
    k_r, c_r : float
        Spring and damper gains.
    poles : ndarray of complex, shape (4,)
        Eigenvalues of :func:`system_matrix`, sorted by real part then
        imaginary part.
    min_damping_ratio : float
        ``min_i -Re(s_i)/|s_i|`` (1 when all poles are real and negative).
    regime : str
        ``"under-damped"``, ``"critical"`` or ``"over-damped"``.
    method : str
        ``"B.5-B.8"`` (repeated-pole formulas), ``"triple-root"``
        (:func:`triple_root_gains`) or ``"numeric"``.
    """

    k_r: float
    c_r: float
    poles: np.ndarray
    min_damping_ratio: float
    regime: str
    method: str = "B.5-B.8"

    @property
    def slowest_decay_rate(self) -> float:
        """``-max_i Re(s_i)``: decay rate of the slowest pole (1/s)."""
        return float(-np.max(self.poles.real))


# ---------------------------------------------------------------------------
# validation


def _check_positive(**kwargs: float) -> None:
    for name, value in kwargs.items():
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a positive finite number, got {value!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
        if v <= 0.0:
            raise ValueError(f"{name} must be positive, got {v!r}")


def _check_gains(**kwargs: float) -> None:
    for name, value in kwargs.items():
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")


def regime(m_b: float, m_r: float, *, rtol: float = 1e-12) -> str:
    """Regime of the repeated-pole design from the mass ratio.

    ``"critical"`` if ``|m_r - 4 m_b| <= rtol * 4 m_b``, otherwise
    ``"under-damped"`` for ``m_r < 4 m_b`` and ``"over-damped"`` for
    ``m_r > 4 m_b``.

    References
    ----------
    Van Vliet (1997), Appendix B, text after eq. (B.6); §3.3.3.
    """
    _check_positive(m_b=m_b, m_r=m_r)
    d = m_r - 4.0 * m_b
    if abs(d) <= rtol * 4.0 * m_b:
        return "critical"
    return "under-damped" if d < 0 else "over-damped"


# ---------------------------------------------------------------------------
# model


def system_matrix(m_b: float, m_r: float, k_b: float, k_r: float, c_r: float) -> np.ndarray:
    """System matrix ``A`` of ``x' = A x`` for the two-mass absorber.

    State ``x = [y_b, y_r, y_b', y_r']`` with ``y_b`` the absolute
    displacement of ``m_b`` and ``y_r`` the displacement of ``m_r``
    *relative to* ``m_b`` (eq. B.1).  Newton's laws,

    .. math::

        m_b \\ddot y_b &= -k_b y_b + k_r y_r + c_r \\dot y_r, \\\\
        m_r (\\ddot y_b + \\ddot y_r) &= -k_r y_r - c_r \\dot y_r,

    give ``y_r'' = (k_b/m_b) y_b - k_r (1/m_b + 1/m_r) y_r
    - c_r (1/m_b + 1/m_r) y_r'``, so

    .. code-block:: text

        A = [[ 0,       0,                    1,  0                   ],
             [ 0,       0,                    0,  1                   ],
             [-k_b/m_b, +k_r/m_b,             0, +c_r/m_b             ],
             [ k_b/m_b, -k_r(1/m_b + 1/m_r),  0, -c_r(1/m_b + 1/m_r)  ]]

    ``det(sI - A)`` is exactly eq. (B.3).  The printed eq. (B.2) differs in
    the signs of entries (3,2), (3,4) and (4,4); see
    :func:`printed_system_matrix_B2`.

    Parameters
    ----------
    m_b, m_r : float
        Base and absorber (micro-manipulator) masses, > 0.
    k_b : float
        Base stiffness to ground, > 0.
    k_r, c_r : float
        Absorber spring and damper gains (any finite value).

    Returns
    -------
    A : ndarray, shape (4, 4)

    Raises
    ------
    ValueError
        If ``m_b``, ``m_r`` or ``k_b`` is not finite and positive, or
        ``k_r``/``c_r`` is not finite.

    References
    ----------
    Van Vliet (1997), Appendix B, eq. (B.1)-(B.3) (B.2 corrected).
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    _check_gains(k_r=k_r, c_r=c_r)
    s = 1.0 / m_b + 1.0 / m_r
    return np.array(
        [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k_b / m_b, k_r / m_b, 0.0, c_r / m_b],
            [k_b / m_b, -k_r * s, 0.0, -c_r * s],
        ],
        dtype=float,
    )


def printed_system_matrix_B2(m_b: float, m_r: float, k_b: float, k_r: float, c_r: float) -> np.ndarray:
    """Eq. (B.2) exactly as printed in the thesis (contains sign errors).

    .. code-block:: text

        A_B2 = [[ 0,       0,                   1,  0                  ],
                [ 0,       0,                   0,  1                  ],
                [-k_b/m_b, -k_r/m_b,            0, -c_r/m_b            ],
                [ k_b/m_b, -(k_r/m_b + k_r/m_r), 0, +(c_r/m_b + c_r/m_r)]]

    Compared with :func:`system_matrix`, entries (3,2) and (3,4) should be
    ``+k_r/m_b`` and ``+c_r/m_b`` (the absorber spring and damper *push*
    ``m_b`` towards ``m_r``), and entry (4,4) should be
    ``-c_r(1/m_b + 1/m_r)`` (as printed, the relative motion is
    anti-damped).  Its determinant does not reproduce eq. (B.3): e.g. its
    ``s^3`` coefficient is ``-c_r(1/m_b + 1/m_r)`` and its constant term is
    ``k_b k_r (2/m_b + 1/m_r)/m_b`` instead of ``k_b k_r/(m_b m_r)``.  Kept
    only so the notebook can show the discrepancy.

    References
    ----------
    Van Vliet (1997), Appendix B, eq. (B.2) as printed.
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    _check_gains(k_r=k_r, c_r=c_r)
    return np.array(
        [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k_b / m_b, -k_r / m_b, 0.0, -c_r / m_b],
            [k_b / m_b, -(k_r / m_b + k_r / m_r), 0.0, c_r / m_b + c_r / m_r],
        ],
        dtype=float,
    )


def characteristic_polynomial(m_b: float, m_r: float, k_b: float, k_r: float, c_r: float) -> np.ndarray:
    """Coefficients of the characteristic equation (B.3), highest power first.

    .. math::

        s^4 + c_r\\left(\\tfrac{1}{m_b}+\\tfrac{1}{m_r}\\right)s^3
        + \\left[k_r\\left(\\tfrac{1}{m_b}+\\tfrac{1}{m_r}\\right)
        + \\tfrac{k_b}{m_b}\\right]s^2
        + \\tfrac{k_b c_r}{m_b m_r}s + \\tfrac{k_b k_r}{m_b m_r} = 0

    Returns
    -------
    coeffs : ndarray, shape (5,)
        ``[1, a_3, a_2, a_1, a_0]``; equals ``np.poly(system_matrix(...))``.

    References
    ----------
    Van Vliet (1997), Appendix B, eq. (B.3).
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    _check_gains(k_r=k_r, c_r=c_r)
    s = 1.0 / m_b + 1.0 / m_r
    return np.array(
        [1.0, c_r * s, k_r * s + k_b / m_b, k_b * c_r / (m_b * m_r), k_b * k_r / (m_b * m_r)],
        dtype=float,
    )


# ---------------------------------------------------------------------------
# pole measures


def damping_ratios(poles: np.ndarray) -> np.ndarray:
    """Damping ratio ``zeta = -Re(s)/|s|`` of each pole.

    Equals 1 for a real negative pole, lies in (0, 1) for a stable complex
    pole and is <= 0 for an unstable or marginal pole (a pole at the origin
    is given ``zeta = 0``).
    """
    p = np.asarray(poles, dtype=complex)
    mag = np.abs(p)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(mag > 0, -p.real / np.where(mag > 0, mag, 1.0), 0.0)
    return z


def min_damping_ratio(poles: np.ndarray) -> float:
    """Damping ratio of the least-damped pole, ``min_i -Re(s_i)/|s_i|``."""
    return float(np.min(damping_ratios(poles)))


def _sorted_poles(p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=complex)
    return p[np.lexsort((p.imag, p.real))]


def _make(m_b, m_r, k_b, k_r, c_r, regime_, method) -> MSDGains:
    poles = _sorted_poles(np.linalg.eigvals(system_matrix(m_b, m_r, k_b, k_r, c_r)))
    return MSDGains(
        k_r=float(k_r),
        c_r=float(c_r),
        poles=poles,
        min_damping_ratio=min_damping_ratio(poles),
        regime=regime_,
        method=method,
    )


# ---------------------------------------------------------------------------
# analytic (Appendix B)


def repeated_poles_B5_B6(m_b: float, m_r: float, k_b: float) -> tuple[complex, complex]:
    """Repeated pole locations ``sigma_1, sigma_2`` of eq. (B.5)-(B.6).

    Evaluated in complex arithmetic with principal square roots, so the
    formulas hold on both sides of ``m_r = 4 m_b``:

    * ``m_r < 4 m_b``: the inner root ``sqrt(m_r(m_r - 4 m_b))`` is imaginary
      and ``sigma_1 = conj(sigma_2)`` with negative real part,
      ``|sigma| = sqrt(k_b/(m_b+m_r))`` and damping ratio
      ``sqrt(m_r/(4 m_b))``;
    * ``m_r = 4 m_b``: ``sigma_1 = sigma_2 = -sqrt(k_b/(m_b+m_r))``;
    * ``m_r > 4 m_b``: both real and negative, ``sigma_2 < sigma_1 < 0``.

    Equating coefficients of (B.3) and (B.4) gives ``sigma_1 sigma_2 =
    k_b/(m_b+m_r)`` and ``(sigma_1+sigma_2)^2 = k_b m_r/(m_b(m_b+m_r))``,
    which B.5-B.6 solve.

    Returns
    -------
    sigma_1, sigma_2 : complex

    References
    ----------
    Van Vliet (1997), Appendix B, eq. (B.4)-(B.6).
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    X = m_r + np.sqrt(complex(m_r * (m_r - 4.0 * m_b))) - 2.0 * m_b
    s1 = -np.sqrt(2.0 * k_b * m_b / ((m_b + m_r) * X))
    s2 = -np.sqrt(k_b / (2.0 * m_b * (m_b + m_r)) * X)
    return complex(s1), complex(s2)


def triple_root_gains(m_b: float, m_r: float, k_b: float) -> tuple[float, float, float, float]:
    """Over-damped optimum: a slow *triple* real pole plus one fast pole.

    For ``m_r > 4 m_b`` the numerical optimum of :func:`optimal_gains_numeric`
    (all poles real, slowest pole as fast as possible) is found to have the
    pole pattern ``(s + r)^3 (s + w)`` with ``0 < r < w``.  With
    ``omega_b^2 = k_b/m_b`` and ``omega_c^2 = k_b/(m_b+m_r)``, eq. (B.3) can be
    written ``(s^2 + omega_c^2)(s^2 + a_3 s + q) + (omega_b^2 - omega_c^2)
    s^2`` with ``a_3 = c_r/m_eff``, ``q = k_r/m_eff``, i.e. its coefficients
    satisfy ``a_1 = omega_c^2 a_3`` and ``a_0 = omega_c^2 (a_2 - omega_b^2)``.
    Imposing these on ``(s+r)^3 (s+w)`` gives

    .. math::

        w = r\\frac{3\\omega_c^2 - r^2}{3 r^2 - \\omega_c^2}, \\qquad
        r^3 w = \\omega_c^2 (3 r^2 + 3 r w - \\omega_b^2),

    solved here for the root with ``w > r`` (the other root, a fast triple
    pole, has a slower fourth pole).  At ``m_r = 4 m_b`` both roots merge
    into the quadruple pole of B.5-B.8.

    Returns
    -------
    k_r, c_r, r, w : float
        Gains and the (positive) decay rates of the triple and single pole.

    Raises
    ------
    ValueError
        If ``m_r < 4 m_b`` (no all-real design exists) or bad inputs.

    References
    ----------
    Van Vliet (1997), eq. (B.3) (structure used); this compendium's finding,
    see :func:`optimal_gains_analytic`.
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    if m_r < 4.0 * m_b * (1 - 1e-12):
        raise ValueError(f"m_r must be >= 4 m_b for an all-real design, got m_r/m_b = {m_r / m_b!r}")
    wb2 = k_b / m_b
    wc2 = k_b / (m_b + m_r)
    m_eff = m_b * m_r / (m_b + m_r)

    def w_of(r):
        return r * (3 * wc2 - r * r) / (3 * r * r - wc2)

    def F(r):
        w = w_of(r)
        return r**3 * w - wc2 * (3 * r * r + 3 * r * w - wb2)

    lo, hi = math.sqrt(wc2 / 3.0), math.sqrt(wc2)  # w > r  <=>  r < omega_c
    rs = np.linspace(lo, hi, 4001)[1:]
    Fv = np.array([F(r) for r in rs])
    idx = np.nonzero(np.sign(Fv[:-1]) != np.sign(Fv[1:]))[0]
    if len(idx) == 0:  # m_r == 4 m_b (to rounding): quadruple pole at omega_c
        r = w = math.sqrt(wc2)
    else:
        i = idx[-1]
        r = opt.brentq(F, rs[i], rs[i + 1], xtol=1e-15, rtol=1e-15)
        w = w_of(r)
    a3 = 3 * r + w
    q = 3 * r * r + 3 * r * w - wb2
    return float(q * m_eff), float(a3 * m_eff), float(r), float(w)


def optimal_gains_analytic(m_b: float, m_r: float, k_b: float, *, branch: str = "repeated") -> MSDGains:
    """Absorber gains from the repeated-pole design, eq. (B.5)-(B.8).

    ``k_r = m_eff sigma_1 sigma_2`` and ``c_r = -2 m_eff (sigma_1 + sigma_2)``
    with ``m_eff = m_b m_r/(m_b + m_r)``, which simplify to

    .. math::

        k_r = \\frac{k_b m_b m_r}{(m_b+m_r)^2}, \\qquad
        c_r = 2\\sqrt{k_b m_b}\\left(\\frac{m_r}{m_b+m_r}\\right)^{3/2} .

    Parameters
    ----------
    m_b, m_r, k_b : float
        Base mass, absorber mass, base stiffness (finite, > 0).
    branch : {"repeated", "optimal"}
        Only matters for ``m_r > 4 m_b``.  ``"repeated"`` (default) returns
        the thesis's B.5-B.8 design -- two distinct real double poles
        (B.5-B.6 are real and negative there), ``regime="over-damped"``,
        ``method="B.5-B.8"``; these are the gains the thesis would use.
        ``"optimal"`` returns the all-real design whose slowest pole decays
        fastest, :func:`triple_root_gains` (``method="triple-root"``),
        because in that branch the repeated-pole design is not the optimum
        of the tie-broken criterion: all its poles have damping ratio 1, but
        so do those of a 2-D region of other gains, in which the slowest
        pole can decay faster.  Slowest decay in units of
        ``sqrt(k_b/m_b)``, B.5-B.8 vs optimum: ``m_r/m_b = 5``: 0.2523 vs
        0.3197; ``8``: 0.1381 vs 0.2271; ``20``: 0.0515 vs 0.1340.
        :func:`optimal_gains_numeric` independently converges to the
        triple-root design.  For
        ``m_r <= 4 m_b`` B.5-B.8 *is* the max-min-damping optimum and both
        branches return it.

    Returns
    -------
    MSDGains
        ``method="B.5-B.8"`` (or ``"triple-root"`` for
        ``branch="optimal"`` and ``m_r > 4 m_b``).

    Raises
    ------
    ValueError
        Bad masses/stiffness, or unknown ``branch``.

    References
    ----------
    Van Vliet (1997), Appendix B, eq. (B.5)-(B.8); §3.3.3.
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    if branch not in ("repeated", "optimal"):
        raise ValueError(f"branch must be 'repeated' or 'optimal', got {branch!r}")
    reg = regime(m_b, m_r)
    if branch == "optimal" and reg == "over-damped":
        k_r, c_r, _, _ = triple_root_gains(m_b, m_r, k_b)
        return _make(m_b, m_r, k_b, k_r, c_r, reg, "triple-root")
    s1, s2 = repeated_poles_B5_B6(m_b, m_r, k_b)
    m_eff = m_b * m_r / (m_b + m_r)
    k_r = m_eff * s1 * s2
    c_r = -2.0 * m_eff * (s1 + s2)
    # both are real up to rounding (s1 = conj(s2) or both real)
    scale_k = abs(m_eff * s1 * s2) + 1e-300
    scale_c = abs(2.0 * m_eff * (abs(s1) + abs(s2))) + 1e-300
    if abs(k_r.imag) > 1e-9 * scale_k or abs(c_r.imag) > 1e-9 * scale_c:  # pragma: no cover
        raise RuntimeError("B.7-B.8 gave complex gains; branch error in B.5-B.6")
    return _make(m_b, m_r, k_b, k_r.real, c_r.real, reg, "B.5-B.8")


# ---------------------------------------------------------------------------
# numeric (independent implementation of Torres' criterion)


def _poles_nd(mu: float, logk: np.ndarray, logc: np.ndarray) -> np.ndarray:
    """Poles (units of omega_b) for m_b = k_b = 1, batched over log-gains."""
    k = np.exp(np.asarray(logk, float))
    c = np.exp(np.asarray(logc, float))
    k, c = np.broadcast_arrays(k, c)
    s = 1.0 + 1.0 / mu
    A = np.zeros(k.shape + (4, 4))
    A[..., 0, 2] = 1.0
    A[..., 1, 3] = 1.0
    A[..., 2, 0] = -1.0
    A[..., 2, 1] = k
    A[..., 2, 3] = c
    A[..., 3, 0] = 1.0
    A[..., 3, 1] = -k * s
    A[..., 3, 3] = -c * s
    return np.linalg.eigvals(A)


def _J1(p: np.ndarray) -> np.ndarray:
    """Stage-1 objective: least damping ratio (batched over leading axes)."""
    mag = np.abs(p)
    return np.min(-p.real / np.where(mag > 0, mag, 1.0), axis=-1)


def _J2(p: np.ndarray, weight: float) -> np.ndarray:
    """Stage-2 objective: slowest decay minus an exact penalty on Im parts."""
    return np.min(-p.real, axis=-1) - weight * np.max(np.abs(p.imag), axis=-1)


def _maximise(f, x0: np.ndarray, restarts: int, xatol: float, fatol: float) -> tuple[np.ndarray, float]:
    """Nelder-Mead maximisation, restarted from shrinking, rotated simplices.

    The optimum is a kink (poles coincide there), where a single Nelder-Mead
    run can stall; restarting from fresh simplices around the incumbent
    removes that.
    """
    x = np.asarray(x0, float)
    fx = f(x)
    steps = [0.3, 0.05, 1e-2, 1e-3, 1e-4, 1e-5][: max(int(restarts), 1)]
    for j, step in enumerate(steps):
        rot = 0.25 * np.pi * (j % 2)
        d1 = step * np.array([np.cos(rot), np.sin(rot)])
        d2 = step * np.array([-np.sin(rot), np.cos(rot)])
        simplex = np.array([x, x + d1, x + d2])
        r = opt.minimize(
            lambda z: -f(z),
            x,
            method="Nelder-Mead",
            options=dict(initial_simplex=simplex, xatol=xatol, fatol=fatol, maxiter=800),
        )
        if -r.fun >= fx:
            x, fx = r.x, -r.fun
    return x, fx


def optimal_gains_numeric(
    m_b: float,
    m_r: float,
    k_b: float,
    *,
    grid_points: int = 121,
    decades: tuple[float, float] = (-4.0, 2.0),
    zeta_tol: float = 1e-7,
    penalty: float = 10.0,
    restarts: int = 6,
    xatol: float = 1e-11,
    fatol: float = 1e-12,
) -> MSDGains:
    """Max-min-damping gains found numerically (Torres' criterion).

    Independent of Appendix B: only the eigenvalues of :func:`system_matrix`
    are used.  The problem is non-dimensionalised (``m_b = k_b = 1``, time in
    units of ``1/omega_b``, ``omega_b = sqrt(k_b/m_b)``), so ``k_r = k_b
    kappa`` and ``c_r = sqrt(k_b m_b) gamma``, and optimised over
    ``(log kappa, log gamma)`` (which keeps both gains positive).

    Objective (lexicographic):

    1. maximise ``J_1 = min_i zeta_i``, ``zeta_i = -Re(s_i)/|s_i|``
       (1 for real negative poles, <= 0 for unstable poles);
    2. if ``max J_1 >= 1 - zeta_tol`` -- every pole can be made real and
       negative, which happens for ``m_r >= 4 m_b`` -- the damping ratio no
       longer discriminates, and the "least-damped" pole is taken to be the
       slowest one: maximise ``-max_i Re(s_i)`` over gains with all-real
       poles.  This is implemented as the exact penalty
       ``J_2 = -max_i Re(s_i) - penalty * max_i |Im(s_i)|`` (in units of
       ``omega_b``); imaginary parts grow like the square root of the
       distance from the real-pole region, so the penalty is exact, and the
       result is checked to have real poles.

    Each stage starts from the best point of a ``grid_points**2``
    logarithmic grid spanning ``mu * 10**decades`` in both ``kappa`` and
    ``gamma`` (``mu = m_r/m_b``) and is polished with repeated Nelder-Mead
    runs from shrinking, rotated simplices (the optimum is a kink where poles
    coincide, so gradient methods are unsuitable).

    Parameters
    ----------
    m_b, m_r, k_b : float
        Base mass, absorber mass, base stiffness (finite, > 0).
    grid_points : int
        Grid points per axis for the starting search.
    decades : (float, float)
        Grid span, decades relative to ``m_r/m_b``.
    zeta_tol : float
        Tolerance for "all poles real" in stage 1.
    penalty : float
        Weight of the imaginary-part penalty in stage 2.
    restarts : int
        Number of shrinking-simplex Nelder-Mead runs (1 to 6).
    xatol, fatol : float
        Nelder-Mead tolerances in log-gains and in the objective.

    Returns
    -------
    MSDGains
        ``method="numeric"``.  ``regime`` is ``"under-damped"`` if the
        optimum has ``min zeta < 1 - zeta_tol``; otherwise ``"critical"``
        when the four poles coincide (relative spread of ``|s_i|`` < 1e-3;
        a quadruple root is only resolved to ~eps**(1/4) by ``eigvals``),
        else ``"over-damped"``.

    Raises
    ------
    ValueError
        Bad masses/stiffness.
    RuntimeError
        If stage 2 ends on a design with complex poles (raise ``penalty``).

    References
    ----------
    Torres, Dubowsky & Pisoni (1996); Van Vliet (1997), Appendix B.1
    (criterion) and eq. (B.1)-(B.2) (model, corrected).
    """
    _check_positive(m_b=m_b, m_r=m_r, k_b=k_b)
    mu = m_r / m_b
    g = np.log(mu) + np.log(10.0) * np.linspace(decades[0], decades[1], int(grid_points))
    LK, LC = np.meshgrid(g, g, indexing="ij")
    P = _poles_nd(mu, LK, LC)

    f1 = lambda z: float(_J1(_poles_nd(mu, z[0], z[1])))  # noqa: E731
    J1 = _J1(P)
    i = np.unravel_index(np.argmax(J1), J1.shape)
    x, fx = _maximise(f1, np.array([LK[i], LC[i]]), restarts, xatol, fatol)

    if fx < 1.0 - zeta_tol:
        reg = "under-damped"
    else:
        f2 = lambda z: float(_J2(_poles_nd(mu, z[0], z[1]), penalty))  # noqa: E731
        J2 = _J2(P, penalty)
        i = np.unravel_index(np.argmax(J2), J2.shape)
        x0 = np.array([LK[i], LC[i]])
        if f2(x) > J2[i]:
            x0 = x
        x, fx = _maximise(f2, x0, restarts, xatol, fatol)
        p = _poles_nd(mu, x[0], x[1])
        if _J1(p) < 1.0 - 1e-6:
            raise RuntimeError(f"stage 2 ended with complex poles {p}; increase penalty")
        mag = np.abs(p)
        reg = "critical" if (mag.max() - mag.min()) < 1e-3 * mag.max() else "over-damped"

    k_r = k_b * math.exp(x[0])
    c_r = math.sqrt(k_b * m_b) * math.exp(x[1])
    return _make(m_b, m_r, k_b, k_r, c_r, reg, "numeric")
