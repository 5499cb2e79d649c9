"""Description files (mmlib.manipulator): the thesis's manipulators rebuilt, and validation.

The thesis's manipulators written as description files must build the same M and K as
mmlib.models (an independent code path) to 1e-12 of the largest entry; every physically odd
or malformed description must be refused with one message naming the file, the table and
the key (issue 15, items 1, 2 and 5).
"""

from __future__ import annotations

import numpy as np
import pytest

from mmlib import cli, manipulator as mp, models

RTOL = 1e-12


def _same(a, b):
    assert a.names == b.names
    for X in ("M", "K"):
        A, B = getattr(a, X), getattr(b, X)
        assert np.abs(A - B).max() <= RTOL * np.abs(B).max(), X


@pytest.mark.parametrize("cfg", [(0, 0, 0, 0), (45, 180, 0, 0), (-15, 30, -60, 0),
                                 (60, 135, 45, 0), (-15, -90, 170, 0)])
@pytest.mark.parametrize("sara", ["full", "locked", "base"])
def test_laura_sara_file_builds_the_design_model(cfg, sara):
    d = mp.load(mp.thesis_file("laura_sara")).with_macro(L2=cfg[0])
    _same(d.model(dict(S1=cfg[1], S2=cfg[2], S3=cfg[3]), micro=sara),
          models.laura_sara(*cfg, sara=sara))


def test_laura_sara_coordinates_are_table_2_3():
    d = mp.load(mp.thesis_file("laura_sara"))
    assert d.coordinates() == models.LAURA_SARA_COORDINATES
    assert d.base_coordinates == models.SARA_BASE
    assert d.micro_coordinates == models.SARA_JOINTS


@pytest.mark.parametrize("angles", [(0, 0), (30, -45), (-180, 135)])
@pytest.mark.parametrize("sara", ["full", "locked", "base"])
def test_ols_file_builds_the_ols_model(angles, sara):
    d = mp.load(mp.thesis_file("ols"))
    _same(d.model(dict(S1=angles[0], S2=angles[1]), micro=sara),
          models.ols(*angles, 0.0, sara=sara))


@pytest.mark.parametrize("system", ["VS1", "VS2", "VS3", "VS4"])
def test_vs_files_build_table_5_1(system):
    d = mp.load(mp.thesis_file(system.lower()))
    for th in (-150.0, 0.0, 40.0, 90.0):
        _same(d.model(dict(r=th)), models.vs_manipulator(system, th))
    _same(d.model(micro="locked"), models.vs_manipulator(system, 0.0, locked=True))
    _same(d.model(micro="base"), models.vs_manipulator(system, base_only=True))


def test_gauges_carry_the_sidecar_fields():
    d = mp.load(mp.thesis_file("laura_sara"))
    assert [(g.name, g.link, g.position_m) for g in d.gauges] == [
        ("S1", "link1", 0.1), ("S2", "link1", 0.4), ("S3", "link2", 0.1), ("S4", "link2", 0.4)]


def test_editing_a_value_changes_the_model():
    """The file is read, not ignored: doubling EI of the OLS link raises the first frequency."""
    from mmlib.modal import modes
    text = mp.thesis_file("ols").read_text()
    stiff = mp.loads(text.replace("E_Pa = 70.05e9", "E_Pa = 140.1e9"), "ols2.toml")
    f0 = modes(mp.load(mp.thesis_file("ols")).model(micro="locked")).freq_hz[0]
    f1 = modes(stiff.model(micro="locked")).freq_hz[0]
    assert f1 > 1.3 * f0


# --------------------------------------------------------------------------
# validation (item 1 and 5): every message names file, table and key
# --------------------------------------------------------------------------
ARM = """\
[manipulator]
name = "arm"
[macro]
chain = [
  { type = "spring", name = "J1", k_Nm_per_rad = 4.0e4 },
  { type = "link", name = "upper", length_m = 1.2, EI_Nm2 = 3.0e3, EA_N = 2.0e7, mass_per_length_kg_m = 1.5 },
  { type = "spring", name = "J2", k_Nm_per_rad = 1.5e4, angle_deg = 45.0 },
  { type = "link", name = "fore", length_m = 1.0, EI_Nm2 = 1.5e3, EA_N = 1.0e7, mass_per_length_kg_m = 1.0 },
]
body = [{ name = "elbow motor", frame = "J2i", mass_kg = 4.0, I_cg_kgm2 = 0.02 }]
[micro]
base = { name = "B", mass_kg = 2.0, I_cg_kgm2 = 0.01 }
joint = [
  { name = "W1", length_m = 0.3, mass_kg = 1.2, r_cg_m = 0.15, I_cg_kgm2 = 0.009 },
  { name = "W2", length_m = 0.2, mass_kg = 0.6, r_cg_m = 0.10, I_cg_kgm2 = 0.002 },
]
"""

BAD = {
    "missing key": (("EI_Nm2 = 1.5e3, ", ""), "macro.chain #4 'fore'", "EI_Nm2", "missing"),
    "unknown key": (("k_Nm_per_rad = 4.0e4", "k_Nm_per_rad = 4.0e4, stiffnes = 1"),
                    "macro.chain #1 'J1'", "stiffnes", "unknown key"),
    "zero-length link": (("length_m = 1.2,", "length_m = 0.0,"), "macro.chain #2 'upper'",
                         "length_m", "must be positive"),
    "non-positive mass": (("mass_kg = 0.6", "mass_kg = 0.0"), "micro.joint #2 'W2'", "mass_kg",
                          "must be positive"),
    "negative body mass": (("mass_kg = 4.0", "mass_kg = -4.0"), "macro.body #1", "mass_kg",
                           "non-negative"),
    "frame that does not close": (
        ("length_m = 1.0,", "length_m = 1.0, flexible_length_m = 0.8, proximal_rigid_m = 0.1, "
         "distal_rigid_m = 0.2,"), "macro.chain #4 'fore'", "distal_rigid_m", "does not close"),
    "flexible part longer than the link": (
        ("length_m = 1.0,", "length_m = 1.0, flexible_length_m = 1.1,"),
        "macro.chain #4 'fore'", "flexible_length_m", "does not close"),
    "body in an unknown frame": (('frame = "J2i"', 'frame = "elbow"'), "macro.body #1", "frame",
                                 "not a frame"),
    "joint outside its range": (("r_cg_m = 0.10,", "r_cg_m = 0.10, angle_deg = 100.0, "
                                 "range_deg = [-90.0, 90.0],"), "micro.joint #2 'W2'",
                                "angle_deg", "outside range_deg"),
    "wrong type": (("k_Nm_per_rad = 1.5e4", 'k_Nm_per_rad = "stiff"'), "macro.chain #3 'J2'",
                   "k_Nm_per_rad", "must be a number"),
    "two links in a row": (('{ type = "spring", name = "J2", k_Nm_per_rad = 1.5e4, '
                            'angle_deg = 45.0 },\n', ""), "macro.chain", "type", "two links"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_descriptions_name_file_table_and_key(case):
    (old, new), table, key, what = BAD[case]
    assert old in ARM
    with pytest.raises(mp.DescriptionError) as e:
        mp.loads(ARM.replace(old, new, 1), "arm.toml")
    msg = str(e.value)
    assert msg.startswith("arm.toml: [")
    assert table in msg and f"'{key}'" in msg and what in msg, msg


def test_the_arm_itself_is_accepted():
    d = mp.loads(ARM, "arm.toml")
    assert d.coordinates() == ["theta_J1", "x_J2", "y_J2", "theta_J2i", "theta_J2", "x_B", "y_B",
                               "theta_B", "theta_W1", "theta_W2"]


def test_singular_stiffness_is_refused():
    """A harmonic drive at the ground with P = 0: the rotor (and all behind it) turns freely."""
    text = mp.thesis_file("laura_sara").read_text().replace("P_Nm_per_rad = 8000.0",
                                                           "P_Nm_per_rad = 0.0")
    with pytest.raises(mp.DescriptionError, match=r"ls\.toml: \[macro\.chain #1 'L1'\] key "
                                                  r"'P_Nm_per_rad': singular stiffness"):
        mp.loads(text, "ls.toml")


def test_invalid_toml_names_the_file():
    with pytest.raises(mp.DescriptionError, match=r"^x\.toml: not valid TOML"):
        mp.loads("[manipulator\nname = 1", "x.toml")


def test_angle_override_outside_range_is_refused():
    d = mp.load(mp.thesis_file("laura_sara"))
    with pytest.raises(mp.DescriptionError, match=r"micro\.joint 'S3'.*outside range_deg"):
        d.model(dict(S3=10.0))
    with pytest.raises(mp.DescriptionError, match="no micro joint 'S9'"):
        d.model(dict(S9=0.0))


@pytest.mark.parametrize("case", ["zero-length link", "frame that does not close",
                                  "joint outside its range", "missing key"])
def test_cli_refuses_a_bad_file_in_one_line(case, tmp_path, capsys):
    (old, new), table, key, _ = BAD[case]
    f = tmp_path / "arm.toml"
    f.write_text(ARM.replace(old, new, 1))
    rc = cli.main(["advise", str(f), "--grid", "90"])
    err = capsys.readouterr().err
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err
    assert "arm.toml" in lines[0] and table in lines[0] and key in lines[0]


def test_cli_missing_file_is_one_line(tmp_path, capsys):
    rc = cli.main(["advise", str(tmp_path / "nope.toml")])
    err = capsys.readouterr().err
    assert rc == 1 and err.startswith("error: ") and "nope.toml" in err


# --------------------------------------------------------------------------
# the format expresses the thesis's alternatives too (item 2)
# --------------------------------------------------------------------------
def test_rigid_joints_are_a_large_P():
    """Table 2.6 "rigid": P = 1e9 (§2.3.1) written in the file."""
    text = (mp.thesis_file("laura_sara").read_text()
            .replace("P_Nm_per_rad = 8000.0", "P_Nm_per_rad = 1.0e9")
            .replace("P_Nm_per_rad = 4000.0", "P_Nm_per_rad = 1.0e9"))
    d = mp.loads(text, "rigid.toml").with_macro(L2=45.0)
    _same(d.model(dict(S1=180.0), micro="locked"),
          models.laura_sara(45.0, 180.0, joints="rigid", sara="locked"))


def test_vs_variants_rim_joint_strong_bending_axial_link():
    from dataclasses import replace
    base = models.VS_SYSTEMS["VS2"]
    text = mp.thesis_file("vs2").read_text()

    def edit(*pairs):  # the file's text with each line edited (each edit must hit a line)
        out = text
        for old, new in pairs:
            assert old in out, f"vs2.toml has no line {old!r}"
            out = out.replace(old, new)
        return out

    rim = mp.loads(edit(("joint_offset_m = 0.0", "joint_offset_m = 0.1")), "rim.toml")
    _same(rim.model(dict(r=60.0)),
          models.vs_manipulator(replace(base, joint_position="rim"), 60.0))
    strong = mp.loads(edit(("width_m = 0.1\n", "width_m = 0.01\n"),
                           ("thickness_m = 0.01\n", "thickness_m = 0.1\n")), "strong.toml")
    _same(strong.model(dict(r=60.0)),
          models.vs_manipulator(replace(base, bending="strong"), 60.0))
    axial = mp.loads(edit(("axially_rigid = true", "axially_rigid = false"),
                          ('variant = "A"', 'variant = "both"')), "axial.toml")
    _same(axial.model(dict(r=60.0)), models.vs_manipulator("VS2", 60.0, axially_rigid=False))
