"""Strain energy of flexible links from two bending-strain gauges per link.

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

References
----------
Van Vliet (1997), §2.3.1 (links), §2.5.2 (gauges), §4.4 (strain energy, κ).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["link_curvature", "link_strain_energy", "gauge_strain_energy"]


def link_curvature(eps: np.ndarray, x: Sequence[float], half_thickness: float) -> tuple:
    """Curvature ``a + b x`` (1/m) of a link from two gauge strains.

    Parameters
    ----------
    eps : ndarray, shape (k, 2)
        Bending strain (dimensionless, not microstrain) of the two gauges.
    x : (2,) sequence of float
        Gauge positions along the flexible length (m), distinct.
    half_thickness : float
        Distance of the gauged face from the neutral axis (m).

    Returns
    -------
    a, b : ndarray, shape (k,)
    """
    eps = np.atleast_2d(np.asarray(eps, float))
    if eps.shape[1] != 2:
        raise ValueError(f"eps must have two columns (one per gauge), got shape {eps.shape}")
    x1, x2 = (float(v) for v in x)
    if x1 == x2:
        raise ValueError("the two gauges must be at different positions")
    if not half_thickness > 0:
        raise ValueError(f"half_thickness must be positive, got {half_thickness!r}")
    k = -eps / half_thickness
    b = (k[:, 1] - k[:, 0]) / (x2 - x1)
    a = k[:, 0] - b * x1
    return a, b


def link_strain_energy(eps: np.ndarray, x: Sequence[float], half_thickness: float, EI: float,
                       length: float) -> np.ndarray:
    """Bending strain energy (J) of one link from its two gauges (see module notes)."""
    if not (EI > 0 and length > 0):
        raise ValueError("EI and length must be positive")
    a, b = link_curvature(eps, x, half_thickness)
    L = float(length)
    return 0.5 * EI * (a * a * L + a * b * L**2 + b * b * L**3 / 3.0)


def gauge_strain_energy(strain_microstrain: dict, gauges: dict, EI: float,
                        length: float) -> np.ndarray:
    """Total link strain energy (J) from gauge channels and their positions.

    Parameters
    ----------
    strain_microstrain : dict
        Gauge name -> strain samples (microstrain).
    gauges : dict
        Gauge name -> ``{"link": int, "position_m": float, "half_thickness_m": float}``
        (the ``gauge_positions`` field of a record sidecar).  Exactly two
        gauges per link.
    EI : float
        Bending stiffness of the links (N m^2); the design model's is
        ``E I`` of :class:`mmlib.models.FlexibleLink`.
    length : float
        Flexible length (m).

    Returns
    -------
    ndarray
        ``V(t)``, the sum over links.
    """
    by_link: dict = {}
    for name, g in gauges.items():
        by_link.setdefault(int(g["link"]), []).append(name)
    total = None
    for link, names in sorted(by_link.items()):
        if len(names) != 2:
            raise ValueError(f"link {link} needs exactly two gauges, has {names}")
        names = sorted(names, key=lambda n: gauges[n]["position_m"])
        eps = np.column_stack([np.asarray(strain_microstrain[n], float) * 1e-6 for n in names])
        c = float(gauges[names[0]]["half_thickness_m"])
        U = link_strain_energy(eps, [gauges[n]["position_m"] for n in names], c, EI, length)
        total = U if total is None else total + U
    if total is None:
        raise ValueError("no gauges given")
    return total
