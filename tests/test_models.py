"""LAURA-SARA design model: structure, invariants and the thesis's numbers."""

import numpy as np
import pytest

from mmlib import thesis
from mmlib.modal import modes
from mmlib.models import (LAURA_SARA_COORDINATES, LAURA_SARA_FRAMES, SARA_BASE, SARA_JOINTS,
                          LauraSaraParameters, laura_sara, laura_sara_angles, laura_sara_frames)
from mmlib.structures import Assembly
from mmlib.testing import assert_rel_close

CONFIGS = [(0, 0, 0, 0), (-15, 45, -90, 0), (60, 135, 30, 10), (45, 180, 0, 0)]


@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("sara", ["full", "locked", "base"])
def test_matrices_symmetric_and_definite(cfg, sara):
    m = laura_sara(*cfg, sara=sara)
    assert np.allclose(m.M, m.M.T, rtol=0, atol=1e-12 * np.abs(m.M).max())
    assert np.allclose(m.K, m.K.T, rtol=0, atol=1e-12 * np.abs(m.K).max())
    assert np.linalg.eigvalsh(m.M).min() > 1e-9 * np.abs(m.M).max()
    wK = np.linalg.eigvalsh(m.K)
    if sara == "full":
        # the free SARA joints are the only zero-stiffness directions (eq. 3.2)
        assert np.sum(np.abs(wK) < 1e-6) == 3
        Kr = m.K[np.ix_(m.index(SARA_JOINTS), m.index(SARA_JOINTS))]
        assert np.abs(Kr).max() == 0.0
    else:
        assert wK.min() > 1e-9 * wK.max()


def test_coordinates_are_table_2_3():
    assert laura_sara().names == LAURA_SARA_COORDINATES
    assert len(LAURA_SARA_COORDINATES) == 13
    assert laura_sara(sara="locked").n == 10


def test_locking_equals_a_very_stiff_joint():
    # dropping relative joint coordinates is the limit of stiff joint springs
    locked = modes(laura_sara(20, 30, -60, 15, sara="locked")).freq_hz[:3]
    full = laura_sara(20, 30, -60, 15, sara="full")
    idx = full.index(SARA_JOINTS)
    K = full.K.copy()
    K[idx, idx] += 1e9
    stiff = modes(full.M, K, full.names).freq_hz[:3]
    assert_rel_close(stiff, locked, 1e-5, "stiff-joint limit")


def test_wrist_inertia_about_its_axis():
    # M_rr entry of the last joint is I_cg + m r_cg^2 of SARA3 (Table 2.4)
    m = laura_sara(0, 10, 20, 30)
    j = m.index("theta_S3")[0]
    b = LauraSaraParameters().bodies["SARA3"]
    assert_rel_close(m.M[j, j], b.I_cg + b.mass * b.r_cg**2, 1e-12, "SARA3 inertia")


def test_rigid_joints_stiffen():
    for cfg in thesis.IMPACT_CONFIGS.values():
        r = modes(laura_sara(*cfg, joints="rigid", sara="locked")).freq_hz[:2]
        c = modes(laura_sara(*cfg, joints="compliant", sara="locked")).freq_hz[:2]
        assert np.all(r > c)


def test_mirror_symmetry_of_laura2_angle():
    # with SARA straight, +theta_L2 and -theta_L2 are mirror images
    for a in (15.0, 60.0):
        assert_rel_close(modes(laura_sara(a, sara="locked")).freq_hz[:4],
                         modes(laura_sara(-a, sara="locked")).freq_hz[:4], 1e-10, "mirror")


def test_sara_angle_periodicity():
    f1 = modes(laura_sara(30, 45, 90, sara="locked")).freq_hz[:3]
    f2 = modes(laura_sara(30, 45 + 360, 90 - 360, sara="locked")).freq_hz[:3]
    assert_rel_close(f1, f2, 1e-10, "360 deg periodicity")


@pytest.mark.parametrize("bad", [dict(joints="stiff"), dict(sara="partial"),
                                 dict(theta_L2=float("nan"))])
def test_bad_options_rejected(bad):
    with pytest.raises(ValueError):
        laura_sara(**bad)


# -- the shared frame builder (Figure 2.6) ---------------------------------------
def _chain(angles=(30, 45, -90, 20), **kw):
    asm = Assembly(LAURA_SARA_COORDINATES)
    kw.setdefault("P", (8000.0, 4000.0))
    frames = laura_sara_frames(asm, *laura_sara_angles(*angles), params=LauraSaraParameters(),
                               **kw)
    return asm, frames


def test_frame_builder_is_the_design_model():
    asm, frames = _chain()
    m = laura_sara(30, 45, -90, 20)
    assert list(frames) == LAURA_SARA_FRAMES
    np.testing.assert_array_equal(0.5 * (asm.M + asm.M.T), m.M)
    np.testing.assert_array_equal(0.5 * (asm.K + asm.K.T), m.K)
    for name, f in frames.items():
        np.testing.assert_array_equal(f.T, m.frames[name].T)


def test_frame_builder_geometry_follows_table_2_4():
    tL2, t1, t2, t3 = np.radians([30, 45, -90, 20])
    _, f = _chain()
    b = LauraSaraParameters().bodies
    u = lambda a: np.array([np.cos(a), np.sin(a)])  # noqa: E731
    elbow = b["LAURA1_output"].L * u(-tL2)  # link 1 at -theta_L2, global X along link 2
    base = elbow + [b["LAURA2_output"].L, 0.0]
    np.testing.assert_allclose(f["L2i"].origin, elbow, atol=1e-15)
    np.testing.assert_allclose(f["S0"].origin, base, atol=1e-15)
    np.testing.assert_allclose(f["S3"].origin, base + b["SARA1"].L * u(t1)
                               + b["SARA2"].L * u(t1 + t2), atol=1e-15)
    for name, a in dict(L1o=-tL2, L2o=0.0, S0=0.0, S1=t1, S2=t1 + t2, S3=t1 + t2 + t3).items():
        assert f[name].angle == pytest.approx(a, abs=1e-15), name


def test_frame_builder_hooks():
    calls = []
    asm, f = _chain(link=lambda *a: calls.append(a))
    p = LauraSaraParameters()
    assert [(c[0], c[1], c[2].name, c[3].name) for c in calls] == [
        ("link1", p.link1, "L1o", "L2i"), ("link2", p.link2, "L2o", "S0")]
    assert not any(k.startswith("link") for k in asm.frames)  # the hook owns the links
    # the SARA mass corrections of the test bed change M only, and only SARA bodies
    ref, _ = _chain()
    mod, _ = _chain(sara0_cg_lateral=0.03, sara_arm_cg_shift=-0.01)
    np.testing.assert_array_equal(mod.K, ref.K)
    laura = list(range(7))
    np.testing.assert_array_equal(mod.M[np.ix_(laura, laura)], ref.M[np.ix_(laura, laura)])
    assert not np.array_equal(mod.M, ref.M)
    # no arm bodies: the SARA joints carry no inertia (the base model of Table 3.1)
    arm, _ = _chain(sara_arm=False)
    j = [LAURA_SARA_COORDINATES.index(n) for n in SARA_JOINTS]
    assert np.all(arm.M[np.ix_(j, j)] == 0)


def test_frame_builder_angles():
    assert laura_sara_angles(180, 0, -90, 45) == pytest.approx((np.pi, 0, -np.pi / 2, np.pi / 4))
    assert laura_sara_angles(1.0, 2.0, 3.0, 4.0, degrees=False) == (1.0, 2.0, 3.0, 4.0)
    with pytest.raises(ValueError, match="theta_S2"):
        laura_sara_angles(0, 0, float("inf"))
    with pytest.raises(ValueError, match="theta_S3"):
        _chain(angles=(0, 0, 0, float("nan")))


def test_link_density_is_a_parameter():
    p0 = LauraSaraParameters()
    p1 = p0.with_link_property(density=0.0)
    f0 = modes(laura_sara(-15, sara="base", params=p0)).freq_hz[0]
    f1 = modes(laura_sara(-15, sara="base", params=p1)).freq_hz[0]
    assert f1 > f0  # massless links vibrate faster


# -- Chapter 5 manipulators ----------------------------------------------------
from mmlib.models import (OLS_COORDINATES, VS_COORDINATES, VS_SYSTEMS, OLSParameters,  # noqa
                          VSParameters, ols, vs_manipulator)


@pytest.mark.parametrize("system", list(VS_SYSTEMS))
def test_vs_models(system):
    m = vs_manipulator(system, 40.0)
    assert m.names == VS_COORDINATES
    assert np.allclose(m.M, m.M.T) and np.linalg.eigvalsh(m.M).min() > 1e-9 * np.abs(m.M).max()
    p = VS_SYSTEMS[system]
    # joint inertia about the axis: J_r = m_r L_r^2 / 3 (eq. 5.3)
    assert_rel_close(m.M[2, 2], p.J_r, 1e-12, "J_r")
    # massless cantilever: the base stiffness is the eq. 3.25 tip block
    EI = p.E * p.I_area
    assert_rel_close(m.K[:2, :2].ravel(), np.array([12 * EI / p.L_e**3, -6 * EI / p.L_e**2,
                                                    -6 * EI / p.L_e**2, 4 * EI / p.L_e]),
                     1e-12, "VS K_b")
    mirror = modes(vs_manipulator(system, -40.0, locked=True)).freq_hz
    assert_rel_close(modes(vs_manipulator(system, 40.0, locked=True)).freq_hz, mirror, 1e-10,
                     "mirror")


def test_vs_joint_position_option():
    rim = VSParameters("VS2rim", L_e=1.0, L_r=1.0, joint_position="rim")
    f_c = modes(vs_manipulator("VS2", 0.0, locked=True)).freq_hz[0]
    f_r = modes(vs_manipulator(rim, 0.0, locked=True)).freq_hz[0]
    assert f_r < f_c  # the link further out adds inertia
    with pytest.raises(ValueError, match="joint_position"):
        VSParameters("bad", L_e=1.0, L_r=1.0, joint_position="edge")


def test_ols_model():
    m = ols(30.0, -45.0, 0.0)
    assert m.names == OLS_COORDINATES
    assert np.allclose(m.M, m.M.T) and np.linalg.eigvalsh(m.M).min() > 1e-9 * np.abs(m.M).max()
    # link plus extensions equals LAURA straight out (section 5.2.1)
    p = LauraSaraParameters()
    assert_rel_close(OLSParameters().link.total_length,
                     p.bodies["LAURA1_output"].L + p.bodies["LAURA2_output"].L, 1e-12, "length")
    assert ols(sara="locked").n == 2 and ols(sara="base").n == 2
