"""Beam element, rigid body and harmonic-drive pieces against closed forms."""

import numpy as np
import pytest

from mmlib import structures as st
from mmlib import thesis
from mmlib.models import FlexibleLink, RigidBody, LauraSaraParameters
from mmlib.testing import assert_rel_close

E, A, I, L = 70e9, 3e-4, 1e-9, 0.5


def test_cantilever_tip_stiffness_reproduces_eq_3_25():
    fl = FlexibleLink("link", 0.0, 0.0)
    K = st.cantilever_tip_stiffness(fl.E, fl.A, fl.I, fl.length)
    for key, (i, j) in dict(k_xx=(0, 0), k_yy=(1, 1), k_ytheta=(1, 2),
                            k_thetatheta=(2, 2)).items():
        assert_rel_close(K[i, j], thesis.EQ_3_25[key], 1e-3, f"eq. 3.25 {key}")
    assert np.abs(K[0, 1:3]).max() <= 1e-12 * np.abs(K).max()


def test_cantilever_static_deflection_matches_beam_theory():
    # unit tip force on a cantilever: delta = L^3/(3EI), slope = L^2/(2EI)
    K = st.cantilever_tip_stiffness(E, A, I, L)
    d = np.linalg.solve(K, [0.0, 1.0, 0.0])
    assert_rel_close(d[1], L**3 / (3 * E * I), 1e-12, "tip deflection")
    assert_rel_close(d[2], L**2 / (2 * E * I), 1e-12, "tip slope")
    assert_rel_close(np.linalg.solve(K, [1.0, 0, 0])[0], L / (E * A), 1e-12, "axial")


def test_beam_stiffness_has_three_rigid_body_modes():
    K = st.beam_stiffness(E, A, I, L)
    rigid = np.array([[1, 0, 0, 1, 0, 0], [0, 1, 0, 0, 1, 0], [0, 0, 1, 0, L, 1]], float).T
    assert np.abs(K @ rigid).max() < 1e-6 * np.abs(K).max()
    assert np.linalg.matrix_rank(K) == 3


@pytest.mark.parametrize("axial", [True, False])
def test_consistent_mass_sums_to_element_mass(axial):
    m = 2.0
    M = st.beam_mass(m / L, L, axial_inertia=axial)
    ux = np.array([1, 0, 0, 1, 0, 0.0])
    uy = np.array([0, 1, 0, 0, 1, 0.0])
    assert_rel_close(uy @ M @ uy, m, 1e-12, "transverse translation")
    assert_rel_close(ux @ M @ ux if axial else m, m, 1e-12, "axial translation")
    if not axial:
        assert abs(ux @ M @ ux) <= 1e-12 * m
    # rigid rotation about node 1: a rod about its end, m L^2 / 3
    rot = np.array([0, 0, 1, 0, L, 1.0])
    assert_rel_close(rot @ M @ rot, m * L**2 / 3, 1e-12, "rotation about end")


def test_rigid_body_mass_parallel_axis():
    Mb = st.rigid_body_mass(2.0, [0.3, -0.4], 0.1)
    # rotation about the frame origin: I_cg + m r^2
    assert_rel_close(Mb[2, 2], 0.1 + 2.0 * 0.25, 1e-12, "parallel axis")
    assert np.allclose(Mb, Mb.T)
    assert np.all(np.linalg.eigvalsh(Mb) > 1e-9 * np.abs(Mb).max())


def test_harmonic_drive_inertia_eq_2_2():
    Ii, Ir, Io, N = 0.2, 0.01, 0.3, 50.0
    Ih = st.harmonic_drive_inertia(Ii, Ir, Io, N)
    together = np.array([1.0, 1.0, 0.0])   # rotor turns with input: I_r (section 2.3.1)
    assert_rel_close(together @ Ih @ together, Ii + Ir, 1e-12, "rotor with input")
    rel = np.array([0.0, 1.0, 0.0])        # rotor alone: effective N^2 I_r (+ I_r/4)
    assert_rel_close(rel @ Ih @ rel, Ir * (N**2 + 0.25), 1e-12, "rotor relative")
    assert_rel_close(Ih[2, 2], Io, 1e-12, "output inertia")
    assert np.abs(Ih[:2, 2]).max() <= 1e-12 * np.abs(Ih).max()


def test_harmonic_drive_stiffness_series_springs():
    kg, P = 10000.0, 4000.0
    Kh = st.harmonic_drive_stiffness(kg, P)
    # condense the rotor: input-output stiffness is P k_g / (P + k_g)
    a, b = [1], [0, 2]
    Kc = Kh[np.ix_(b, b)] - Kh[np.ix_(b, a)] @ np.linalg.solve(Kh[np.ix_(a, a)], Kh[np.ix_(a, b)])
    assert_rel_close(Kc[0, 0], P * kg / (P + kg), 1e-12, "series stiffness")
    assert_rel_close(-Kc[0, 1], P * kg / (P + kg), 1e-12, "series stiffness coupling")


@pytest.mark.parametrize("call, field", [
    (lambda: st.beam_stiffness(E, A, I, 0.0), "length"),
    (lambda: st.beam_stiffness(-1.0, A, I, L), "E"),
    (lambda: st.beam_mass(-1.0, L), "mass_per_length"),
    (lambda: st.rigid_body_mass(-2.0, [0, 0], 0.1), "mass"),
    (lambda: RigidBody("SARA1", -2.062, 0.0704, 1.03e-2, 0.128), "SARA1.mass"),
    (lambda: RigidBody("SARA1", 2.062, 0.0704, 1.03e-2, -0.1), "SARA1.L"),
    (lambda: FlexibleLink("link1", 0.115, 0.095, length=0.0), "link1.length"),
    (lambda: FlexibleLink("link1", 0.115, 0.095, E=float("nan")), "link1.E"),
])
def test_bad_input_names_the_field(call, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        call()


def test_inconsistent_link_length_rejected():
    from dataclasses import replace
    p = LauraSaraParameters()
    with pytest.raises(ValueError, match="LAURA1_output.L"):
        replace(p, link1=replace(p.link1, length=0.6))


def test_harmonic_drive_gain_location_alternative():
    # P between input and output: the rotor hangs on k_g alone, input-output stiffness P
    Kh = st.harmonic_drive_stiffness(10000.0, 4000.0, gain_location="output")
    a, b = [1], [0, 2]
    Kc = Kh[np.ix_(b, b)] - Kh[np.ix_(b, a)] @ np.linalg.solve(Kh[np.ix_(a, a)], Kh[np.ix_(a, b)])
    assert_rel_close(Kc[0, 0], 4000.0, 1e-12, "parallel reading")
    with pytest.raises(ValueError, match="gain_location"):
        st.harmonic_drive_stiffness(1.0, 1.0, gain_location="input")


@pytest.mark.parametrize("angle", [0.0, 0.7, -2.0])
def test_lateral_centre_of_mass_is_the_frame_y_axis(angle):
    # a body at (a, b) in a frame at `angle` has its centre of mass at R(angle) (a, b):
    # the same mass matrix as a body on the x axis of a frame turned by atan2(b, a)
    a, b, m, J = 0.12, -0.05, 3.0, 0.02
    asm1 = st.Assembly(["x", "y", "t"])
    asm1.add_body(asm1.free_frame("f", (0.0, 0.0), angle, "x", "y", "t"), m, a, J, r_cg_lateral=b)
    asm2 = st.Assembly(["x", "y", "t"])
    asm2.add_body(asm2.free_frame("f", (0.0, 0.0), angle + np.arctan2(b, a), "x", "y", "t"),
                  m, np.hypot(a, b), J)
    np.testing.assert_allclose(asm1.M, asm2.M, rtol=0, atol=1e-15)
    r = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]) @ [a, b]
    assert asm1.M[1, 2] == pytest.approx(m * r[0]) and asm1.M[0, 2] == pytest.approx(-m * r[1])
    with pytest.raises(ValueError, match="r_cg_lateral"):
        asm1.add_body(asm1.frames["f"], m, a, J, r_cg_lateral=np.nan)
