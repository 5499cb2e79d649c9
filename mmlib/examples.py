"""Small example manipulators for tests and demonstrations.

:func:`single_link` is the simple planar macro-micro manipulator of
Figure 3.3 / §4.3.1: a rigid base body on a massless flexible link with one
rigid micro-manipulator link on a revolute joint.  With the default numbers
it has the properties of the VS_1 manipulator of Table 5.1; the joint is
placed at the base centre (Figure 5.1 is not reproduced in the text, so the
exact VS geometry is left to the Chapter 5 models).

References
----------
Van Vliet (1997), Figure 3.3, §4.3.1, §5.1.1 (Table 5.1).
"""

from __future__ import annotations

from .models import VSParameters, vs_manipulator
from .structures import LinearModel

__all__ = ["single_link"]


def single_link(theta_r: float = 0.0, *, m_b: float = 3.0, R_b: float = 0.1, m_r: float = 1.0,
                L_r: float = 0.2, L_e: float = 1.0, E: float = 68.95e9, width: float = 0.1,
                thickness: float = 0.01, axial: bool = False, degrees: bool = True
                ) -> LinearModel:
    """Base body on a massless cantilevered link, carrying one rigid link.

    Parameters
    ----------
    theta_r : float
        Nominal link angle relative to the flexible link axis (global X).
    m_b, R_b : float
        Base mass (kg) and radius (m); a uniform disc, ``I_b = m_b R_b^2 / 2``.
    m_r, L_r : float
        Rigid link mass (kg) and length (m); uniform rod, joint at the base
        centre, ``J = m_r L_r^2 / 3`` about the joint.
    L_e, E, width, thickness : float
        Flexible link length (m), Young's modulus (Pa) and cross-section
        (m); bending in the plane about the thin direction.
    axial : bool
        Include the axial base coordinate ``x_b`` with stiffness ``E A / L_e``
        (default False: axially rigid, ``q = [y_b, theta_b, theta_r]`` as
        §5.1.1).
    degrees : bool
        ``theta_r`` in degrees.

    Returns
    -------
    LinearModel
        Coordinates ``[x_b,] y_b, theta_b, theta_r``; ``theta_r`` is a relative
        joint angle with no stiffness (eq. 3.2).  Built by
        :func:`mmlib.models.vs_manipulator`.
    """
    p = VSParameters("single_link", L_e=L_e, L_r=L_r, m_b=m_b, R_b=R_b, m_r=m_r, E=E,
                     width=width, thickness=thickness)
    return vs_manipulator(p, theta_r, axially_rigid=not axial, degrees=degrees)
