"""Strain energy of flexible links from their bending-strain gauges.

Derivation (stated here and in notebook 06).  In the design model each
flexible link is one Euler-Bernoulli element (§2.3.1): its transverse
deflection is cubic along the link, so the curvature ``kappa(x) = v''(x)``
is *linear*.  A gauge at ``x_i`` on the face at distance ``c`` (half the
thickness) from the neutral axis reads the bending strain
``eps_i = -c kappa(x_i)`` (tension positive on the ``+y`` face when the link
bends towards ``-y``; the sign does not matter for energy).  Two gauges
therefore determine the curvature everywhere on the element:

.. math:: \\kappa(x) = a + b x, \\quad
          b = \\frac{\\kappa_2 - \\kappa_1}{x_2 - x_1}, \\quad a = \\kappa_1 - b x_1,

and the bending strain energy of the link is

.. math:: U = \\frac{EI}{2} \\int_0^L \\kappa^2 \\, dx
            = \\frac{EI}{2} \\left(a^2 L + a b L^2 + \\frac{b^2 L^3}{3}\\right).

This equals ``1/2 e^T K_tip e`` of the cantilevered element (eq. 3.25) for
its tip deflection and rotation ``e`` relative to the root, i.e. the link
part of ``V = 1/2 q_e^T K_ee q_e`` (§4.4).  The LAURA joint compliances are
not seen by strain gauges; for vibration dominated by one mode the link
strain energy is a fixed fraction of the total and decays at the same rate,
so κ is unaffected (§4.4, eq. 4.18).

Any number of links, each with its own ``EI`` and flexible length (the
sidecar field ``links``), and any number of gauges per link:

* two or more gauges: the linear curvature ``a + b x`` above, fitted by least
  squares (exact for two);
* one gauge: the curvature is taken to have the shape of the first mode of a
  clamped-free beam (cantilever), ``psi(x) = cosh(beta x) + cos(beta x) -
  sigma (sinh(beta x) + sin(beta x))`` with ``beta L = 1.87510`` and
  ``sigma = (cosh beta L + cos beta L) / (sinh beta L + sin beta L)``;
  ``kappa(x) = kappa_g psi(x) / psi(x_g)`` and, since ``int_0^L psi^2 dx = L``
  for this shape, ``U = EI L kappa_g^2 / (2 psi(x_g)^2)``.  A gauge near the
  tip, where ``psi`` vanishes, is refused.

References
----------
Van Vliet (1997), §2.3.1 (links), §2.5.2 (gauges), §4.4 (strain energy, κ).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["link_curvature", "link_strain_energy", "gauge_strain_energy",
           "cantilever_curvature_shape", "single_gauge_link_energy", "CANTILEVER_BETA_L"]

#: First root of ``1 + cos(x) cosh(x) = 0``: ``beta L`` of a cantilever's first mode.
CANTILEVER_BETA_L = 1.8751040687119611
#: A single gauge must see at least this fraction of the root curvature of the mode shape.
MIN_SHAPE = 0.05


def link_curvature(eps: np.ndarray, x: Sequence[float], half_thickness: float) -> tuple:
    """Curvature ``a + b x`` (1/m) of a link from two or more gauge strains.

    Parameters
    ----------
    eps : ndarray, shape (k, m)
        Bending strain (dimensionless, not microstrain) of the ``m >= 2`` gauges.
    x : (m,) sequence of float
        Gauge positions along the flexible length (m), at least two distinct.
    half_thickness : float
        Distance of the gauged face from the neutral axis (m).

    Returns
    -------
    a, b : ndarray, shape (k,)
        Exact for two gauges, least squares for more.
    """
    eps = np.atleast_2d(np.asarray(eps, float))
    xs = np.asarray([float(v) for v in x])
    if eps.shape[1] < 2 or eps.shape[1] != xs.size:
        raise ValueError(f"eps must have one column per gauge (at least two), got shape "
                         f"{eps.shape} for {xs.size} positions")
    if np.ptp(xs) == 0:
        raise ValueError("the gauges must be at different positions")
    if not half_thickness > 0:
        raise ValueError(f"half_thickness must be positive, got {half_thickness!r}")
    k = -eps / half_thickness
    if xs.size == 2:
        b = (k[:, 1] - k[:, 0]) / (xs[1] - xs[0])
        a = k[:, 0] - b * xs[0]
        return a, b
    X = np.column_stack([np.ones_like(xs), xs])
    coef, *_ = np.linalg.lstsq(X, k.T, rcond=None)
    return coef[0], coef[1]


def cantilever_curvature_shape(x, length: float) -> np.ndarray:
    """Curvature shape ``psi(x)`` of a clamped-free beam's first mode (``psi(0) = 2``).

    See the module notes; ``int_0^L psi^2 dx = L``.
    """
    bl = CANTILEVER_BETA_L
    sig = (np.cosh(bl) + np.cos(bl)) / (np.sinh(bl) + np.sin(bl))
    z = bl * np.asarray(x, float) / float(length)
    return np.cosh(z) + np.cos(z) - sig * (np.sinh(z) + np.sin(z))


def single_gauge_link_energy(eps: np.ndarray, x: float, half_thickness: float, EI: float,
                             length: float) -> np.ndarray:
    """Bending strain energy (J) of a link with one gauge (first cantilever mode shape).

    Raises
    ------
    ValueError
        For a gauge outside ``[0, length]`` or so near the tip that the mode
        shape's curvature there is below :data:`MIN_SHAPE` of its root value.
    """
    if not (EI > 0 and length > 0 and half_thickness > 0):
        raise ValueError("EI, length and half_thickness must be positive")
    if not 0.0 <= float(x) <= float(length):
        raise ValueError(f"gauge at {x:g} m is outside the {length:g} m flexible length")
    psi = float(cantilever_curvature_shape(x, length))
    if abs(psi) < MIN_SHAPE * 2.0:
        raise ValueError(f"one gauge at {x:g} m of a {length:g} m link: the first-mode "
                         "curvature nearly vanishes there (tip), so it cannot give the "
                         "link's strain energy; place it nearer the root or add a gauge")
    kg = -np.asarray(eps, float) / half_thickness
    return 0.5 * EI * float(length) * kg * kg / psi**2


def link_strain_energy(eps: np.ndarray, x: Sequence[float], half_thickness: float, EI: float,
                       length: float) -> np.ndarray:
    """Bending strain energy (J) of one link from two or more gauges (see module notes)."""
    if not (EI > 0 and length > 0):
        raise ValueError("EI and length must be positive")
    a, b = link_curvature(eps, x, half_thickness)
    L = float(length)
    return 0.5 * EI * (a * a * L + a * b * L**2 + b * b * L**3 / 3.0)


def gauge_strain_energy(strain_microstrain: dict, gauges: dict, EI: float | None = None,
                        length: float | None = None, *, links: dict | None = None) -> np.ndarray:
    """Total link strain energy (J) from gauge channels and their positions.

    Parameters
    ----------
    strain_microstrain : dict
        Gauge name -> strain samples (microstrain).
    gauges : dict
        Gauge name -> ``{"link": name, "position_m": float, "half_thickness_m": float}``
        (the ``gauge_positions`` field of a record sidecar).  One gauge on a
        link: first cantilever mode shape; two or more: linear curvature
        (module notes).
    EI, length : float, optional
        Bending stiffness (N m^2) and flexible length (m) of every link, when
        `links` is not given (the design model's LAURA link is ``E I`` of
        :class:`mmlib.models.FlexibleLink`, 0.5 m).
    links : dict, optional
        Link name (``str(gauge["link"])``) -> ``(EI_Nm2, flexible_length_m)``.

    Returns
    -------
    ndarray
        ``V(t)``, the sum over links.

    Raises
    ------
    ValueError
        For a gauge on a link not in `links`, outside its flexible length, or
        no gauges.
    """
    by_link: dict = {}
    for name, g in gauges.items():
        by_link.setdefault(str(g["link"]), []).append(name)
    total = None
    for link, names in sorted(by_link.items()):
        if links is not None:
            if link not in links:
                raise ValueError(f"gauge {names[0]} is on link {link!r}, which is not among "
                                 f"the links {sorted(links)}")
            EI_l, L_l = (float(v) for v in links[link])
        else:
            if EI is None or length is None:
                raise ValueError("give EI and length, or links")
            EI_l, L_l = float(EI), float(length)
        if not (EI_l > 0 and L_l > 0):
            raise ValueError("EI and length must be positive")
        for n in names:
            xg = float(gauges[n]["position_m"])
            if not 0.0 <= xg <= L_l + 1e-12:
                raise ValueError(f"gauge {n} at {xg:g} m is outside the {L_l:g} m flexible "
                                 f"length of link {link!r}")
        names = sorted(names, key=lambda n: gauges[n]["position_m"])
        c = float(gauges[names[0]]["half_thickness_m"])
        eps = np.column_stack([np.asarray(strain_microstrain[n], float) * 1e-6 for n in names])
        if len(names) == 1:
            U = single_gauge_link_energy(eps[:, 0], float(gauges[names[0]]["position_m"]), c,
                                         EI_l, L_l)
        else:
            if len({float(gauges[n]["half_thickness_m"]) for n in names}) > 1:
                # strain / c is the curvature: scale each gauge to the first's face
                eps = eps * np.array([c / float(gauges[n]["half_thickness_m"]) for n in names])
            U = link_strain_energy(eps, [gauges[n]["position_m"] for n in names], c, EI_l, L_l)
        total = U if total is None else total + U
    if total is None:
        raise ValueError("no gauges given")
    return total
