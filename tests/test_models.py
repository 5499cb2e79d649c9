"""LAURA-SARA design model: structure, invariants and the thesis's numbers."""

import numpy as np
import pytest

from mmlib import thesis
from mmlib.modal import modes
from mmlib.models import (LAURA_SARA_COORDINATES, LAURA_SARA_FRAMES, SARA_JOINTS,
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


# -- one source: the description files (issue 21, item 2) ------------------------
from dataclasses import replace  # noqa: E402

from mmlib import manipulator as mp  # noqa: E402
from mmlib.models import FlexibleLink, laura_sara_parameters, ols_parameters  # noqa: E402


def _edited(tmp_path, name, old, new):
    text = mp.thesis_file(name).read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    f = tmp_path / f"{name}_edited.toml"
    f.write_text(text.replace(old, new), encoding="utf-8")
    return f


def test_defaults_are_the_package_files():
    assert ols_parameters() == OLSParameters() == ols_parameters(mp.thesis_file("ols"))
    assert (laura_sara_parameters() == LauraSaraParameters()
            == laura_sara_parameters(mp.thesis_file("laura_sara")))
    # FlexibleLink's default section is LAURA link 1's
    l1, fl = LauraSaraParameters().link1, FlexibleLink("link", 0.0, 0.0)
    assert [getattr(fl, a) for a in ("length", "E", "width", "thickness", "density")] == [
        getattr(l1, a) for a in ("length", "E", "width", "thickness", "density")]
    # every instance has its own bodies dict
    p = LauraSaraParameters()
    p.bodies.pop("SARA3")
    assert "SARA3" in LauraSaraParameters().bodies


def test_ols_parameters_read_the_file(tmp_path):
    """A heavier SARA1 in ols.toml: M_yy grows by the added mass, M_S1S1 by it times r_cg^2."""
    p0 = OLSParameters()
    p1 = ols_parameters(_edited(tmp_path, "ols", "mass_kg = 2.062", "mass_kg = 3.062"))
    assert p1.bodies["SARA1"].mass == 3.062
    assert replace(p1, bodies=dict(p1.bodies, SARA1=p0.bodies["SARA1"])) == p0
    m0, m1 = ols(30.0, -45.0, 0.0, params=p0), ols(30.0, -45.0, 0.0, params=p1)
    dM = m1.M - m0.M
    y, s1 = m0.index(["y_b"])[0], m0.index(["theta_S1"])[0]
    assert_rel_close(dM[y, y], 1.0, 1e-12, "M_yy")
    assert_rel_close(dM[s1, s1], 1.0 * p0.bodies["SARA1"].r_cg**2, 1e-9, "M_S1S1")
    np.testing.assert_array_equal(m1.K, m0.K)


def test_laura_sara_parameters_read_the_file(tmp_path):
    """A heavier LAURA2 joint (Table 2.4 note b) and a stiffer shoulder gearbox in the file."""
    f = _edited(tmp_path, "laura_sara", "mass_kg = 7.558", "mass_kg = 8.558")
    f.write_text(f.read_text().replace("k_g_Nm_per_rad = 18000.0", "k_g_Nm_per_rad = 36000.0"))
    p0, p1 = LauraSaraParameters(), laura_sara_parameters(f)
    assert p1.bodies["LAURA2_rotor"].mass == 8.558 and p1.shoulder.k_g == 36000.0
    assert replace(p1, bodies=p0.bodies, shoulder=p0.shoulder) == p0
    m0, m1 = laura_sara(-15, 30, 60, params=p0), laura_sara(-15, 30, 60, params=p1)
    x = m0.index(["x_L2"])[0]
    assert_rel_close((m1.M - m0.M)[x, x], 1.0, 1e-12, "M_xx at the elbow")
    assert not np.array_equal(m1.K, m0.K)


def test_files_the_parameters_cannot_hold_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"ols\.toml: \[macro\.chain\]: mmlib\.models reads "
                                         r"LAURA-SARA"):
        laura_sara_parameters(mp.thesis_file("ols"))
    f = _edited(tmp_path, "ols", "[micro.base]", "[[macro.body]]\nname = \"clamp\"\n"
                "frame = \"S1\"\nmass_kg = 1.0\n\n[micro.base]")
    with pytest.raises(ValueError, match=r"ols_edited\.toml: \[macro\.body 'clamp'\]"):
        ols_parameters(f)


def test_defaults_are_the_printed_thesis_values():
    """The files hold what the thesis prints (mmlib.thesis types none of these tables)."""
    p, o = LauraSaraParameters(), OLSParameters()
    b = p.bodies
    # Table 2.4 (mass kg, r_cg m, I_cg kg m^2, L m)
    assert (b["LAURA1_rotor"].I_cg, b["LAURA1_output"].I_cg, b["LAURA1_output"].L) == (
        1.17e-3, 1.42e-1, 0.710)
    assert (b["LAURA2_input"].I_cg, b["LAURA2_output"].I_cg, b["LAURA2_output"].L) == (
        8.13e-3, 6.52e-3, 0.820)
    assert (b["LAURA2_rotor"].mass, b["LAURA2_rotor"].I_cg) == (7.558, 4.30e-4)
    assert [(b[k].mass, b[k].r_cg, b[k].I_cg, b[k].L) for k in ("SARA0", "SARA1", "SARA2")] == [
        (3.946, -0.0262, 3.85e-2, 0.0), (2.062, 0.0704, 1.03e-2, 0.128),
        (1.788, 0.0817, 7.88e-3, 0.128)]
    assert (b["SARA3"].mass, b["SARA3"].r_cg, b["SARA3"].I_cg) == (0.731, 0.0144, 8.01e-4)
    # the harmonic drives' inertias are Table 2.4's
    assert (p.shoulder.I_r, p.shoulder.I_o) == (b["LAURA1_rotor"].I_cg, b["LAURA1_output"].I_cg)
    # Table 2.2: rigid extensions (proximal, distal)
    assert (p.link1.proximal_ext, p.link1.distal_ext) == (0.115, 0.095)
    assert (p.link2.proximal_ext, p.link2.distal_ext) == (0.120, 0.200)
    # §2.3.1: gear ratios 51 / 50, gearbox stiffness 18000 / 10000 Nm/rad, gains 8000 / 4000
    assert (p.shoulder.N, p.shoulder.k_g, p.shoulder.P_compliant) == (51.0, 18000.0, 8000.0)
    assert (p.elbow.N, p.elbow.k_g, p.elbow.P_compliant) == (50.0, 10000.0, 4000.0)
    # §2.1 and §5.2.1: 0.5 m LAURA links, a 1.215 m OLS link, 6.35 mm x 50 mm section
    assert (p.link1.length, p.link2.length, o.link.length) == (0.500, 0.500, 1.215)
    for fl in (p.link1, p.link2, o.link):
        assert (fl.width, fl.thickness) == (0.050, 0.00635)
    assert {k: o.bodies[k] for k in o.bodies} == {k: b[k] for k in o.bodies}
    assert sorted(o.bodies) == ["SARA0", "SARA1", "SARA2", "SARA3"]


# -- one source: VS1-VS4 written from Table 5.1 (VS_SYSTEMS) ----------------------
from mmlib.models import vs_description, write_vs_descriptions  # noqa: E402


@pytest.mark.parametrize("system", list(VS_SYSTEMS))
def test_vs_files_are_written_from_vs_systems(system):
    """Each committed vs*.toml is vs_description(VS_SYSTEMS[...]) byte for byte.

    (That the file builds vs_manipulator to 1e-12 at several angles, locked and base-only,
    is tests/test_manipulator.py::test_vs_files_build_table_5_1.)
    """
    f = mp.thesis_file(system.lower())
    assert f.read_text(encoding="utf-8") == vs_description(VS_SYSTEMS[system]), (
        f"{f} is not what mmlib.models.VS_SYSTEMS[{system!r}] (Table 5.1) writes: do not edit "
        "it by hand; change VS_SYSTEMS and run "
        "`python -c 'import mmlib.models as m; m.write_vs_descriptions()'`")


def test_vs_description_numbers_are_exact():
    d = mp.loads(vs_description(VS_SYSTEMS["VS1"]), "vs1")
    assert d.base.I_cg_kgm2 == 0.5 * 3.0 * 0.1**2  # as vs_manipulator computes it
    assert d.joints[0].I_cg_kgm2 == 1.0 * 0.2**2 / 12.0
    assert (d.links[0].E_Pa, d.links[0].I_m4) == (68.95e9, VS_SYSTEMS["VS1"].I_area)


@pytest.mark.parametrize("variant", [dict(joint_position="rim"), dict(bending="strong"),
                                     dict(joint_position="rim", bending="strong", m_b=2.5,
                                          R_b=0.07, m_r=0.3, E=70.05e9)])
def test_custom_vs_description_builds_vs_manipulator(tmp_path, variant):
    p = VSParameters("custom", L_e=2.0, L_r=0.5, **variant)
    f = tmp_path / "custom.toml"
    f.write_text(vs_description(p), encoding="utf-8")
    d = mp.load(f)
    assert "custom VSParameters" in f.read_text(encoding="utf-8")
    for th in (-120.0, 0.0, 35.0, 90.0):
        a, b = d.model(dict(r=th)), vs_manipulator(p, th)
        assert a.names == b.names == VS_COORDINATES
        for X in ("M", "K"):
            A, B = getattr(a, X), getattr(b, X)
            assert np.abs(A - B).max() <= 1e-12 * np.abs(B).max(), (X, th)


def test_write_vs_descriptions(tmp_path):
    paths = write_vs_descriptions(tmp_path)
    assert [q.name for q in paths] == ["vs1.toml", "vs2.toml", "vs3.toml", "vs4.toml"]
    for q in paths:
        assert q.read_text(encoding="utf-8") == mp.thesis_file(q.stem).read_text(encoding="utf-8")
        assert "Written by mmlib.models.write_vs_descriptions" in q.read_text(encoding="utf-8")


def test_vs_description_refuses_what_a_file_cannot_hold():
    with pytest.raises(ValueError, match="name"):
        vs_description(VSParameters("two\nlines", L_e=1.0, L_r=1.0))
