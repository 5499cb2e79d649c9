"""Strain energy from two gauges equals the cantilever element's strain energy."""

import numpy as np
import pytest

from mmlib.strain import gauge_strain_energy, link_strain_energy
from mmlib.structures import cantilever_tip_stiffness
from mmlib.testing import assert_rel_close

E, b, h, L = 70e9, 0.05, 0.00635, 0.5
I = b * h**3 / 12


def _curvature(x, v, phi):
    # second derivative of the cubic cantilever shape with tip deflection v and rotation phi
    return v * (6 / L**2 - 12 * x / L**3) + phi * (-2 / L + 6 * x / L**2)


@pytest.mark.parametrize("v, phi", [(0.01, 0.0), (0.0, 0.02), (0.005, -0.03), (-0.02, 0.05)])
def test_two_gauges_give_the_element_strain_energy(v, phi):
    x = [0.1, 0.4]
    eps = np.array([[-(h / 2) * _curvature(xi, v, phi) for xi in x]])
    U = link_strain_energy(eps, x, h / 2, E * I, L)[0]
    e = np.array([v, phi])
    K = cantilever_tip_stiffness(E, b * h, I, L)[1:, 1:]
    assert_rel_close(U, 0.5 * e @ K @ e, 1e-10, "bending strain energy")


def test_gauge_dict_interface_sums_links():
    g = {"S1": dict(link=1, position_m=0.1, half_thickness_m=h / 2),
         "S2": dict(link=1, position_m=0.4, half_thickness_m=h / 2),
         "S3": dict(link=2, position_m=0.4, half_thickness_m=h / 2),
         "S4": dict(link=2, position_m=0.1, half_thickness_m=h / 2)}
    s = {"S1": [100.0], "S2": [20.0], "S3": [-5.0], "S4": [50.0]}
    U = gauge_strain_energy(s, g, E * I, L)
    U1 = link_strain_energy(np.array([[100e-6, 20e-6]]), [0.1, 0.4], h / 2, E * I, L)
    U2 = link_strain_energy(np.array([[50e-6, -5e-6]]), [0.1, 0.4], h / 2, E * I, L)
    assert_rel_close(U, U1 + U2, 1e-12, "sum over links")
    with pytest.raises(ValueError, match="not among the links"):
        gauge_strain_energy(s, g, links={"1": (E * I, L)})
    with pytest.raises(ValueError, match="outside the 0.5 m flexible length"):
        gauge_strain_energy({"S1": [1.0]}, {"S1": dict(g["S1"], position_m=0.6)}, E * I, L)
    with pytest.raises(ValueError, match="curvature nearly vanishes"):
        gauge_strain_energy({"S1": [1.0]}, {"S1": dict(g["S1"], position_m=0.5)}, E * I, L)
    with pytest.raises(ValueError, match="different positions"):
        link_strain_energy(np.ones((1, 2)), [0.2, 0.2], h / 2, E * I, L)


def test_three_gauges_least_squares_linear_curvature():
    """Three gauges on a linear curvature recover it exactly (least squares of a + b x)."""
    a, b, c = 0.004, -0.006, h / 2
    x = [0.1, 0.25, 0.4]
    eps = np.array([[-c * (a + b * xi) for xi in x]])
    U = link_strain_energy(eps, x, c, E * I, L)
    assert_rel_close(U, 0.5 * E * I * (a * a * L + a * b * L**2 + b * b * L**3 / 3), 1e-12,
                     "three-gauge energy")
