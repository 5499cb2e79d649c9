"""mmlib.gainmethods: the one registry of gain methods, and that its users take it from there.

The independent references: the method names of the committed Chapter 5 and 6 tables (written by
the recipes before the registry existed), the thesis's options (zeta = 0.5, §5.1.2; the 7 %
reduction of the experiments, §3.4.2, against none in the simulations), closed-form IM gains on
hand-made models whose locked frequencies are known (eq. 3.32, 3.39, 5.3), and the OLS gains of
mmlib.recipes (mmlib.models) against those of ``ols.toml`` (mmlib.manipulator), two model
builders.  That the recipes and advise design through the registry's functions is checked by
swapping the registry's entries for counting wrappers.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from mmlib import advise, gainmethods as gm, manipulator as mp, recipes
from mmlib.paths import TABLES
from mmlib.structures import LinearModel


def test_the_chapter_5_and_6_tables_name_the_registrys_methods():
    ols = pd.read_csv(TABLES / "fig_5_8_to_5_10.csv")
    vs = pd.read_csv(TABLES / "fig_5_2.csv")
    ch6 = pd.read_csv(TABLES / "fig_6_4_6_5.csv")
    assert tuple(pd.unique(ols.method)) == gm.names(axially_rigid=True)  # in the tables' order
    assert tuple(pd.unique(vs.method)) == gm.names(axially_rigid=True)
    assert set(ch6.method) == set(gm.names(axially_rigid=False))


def test_recipes_and_advise_take_their_names_from_the_registry():
    assert recipes.METHODS["ols"] == recipes.METHODS["vs"] == ("pped_a", "pped_b", "im")
    assert recipes.METHODS["laura_sara"] == ("pped", "im")
    assert set(advise.METHOD_NAMES) == set(gm.METHODS)
    assert advise.VARIANTS == {"pped_a": "A", "pped_b": "B"}
    assert advise.METHODS == gm.DESIGN_METHODS


def test_the_options_are_the_thesis_s():
    im = gm.get("im")
    assert im.option("zeta").default == 0.5 == recipes.IM_ZETA  # §5.1.2
    assert im.option("reduction").default == 0.0  # the simulations; the experiments 0.07:
    assert recipes.IM_REDUCTION == pytest.approx(0.07)  # §3.4.2
    assert im.option("matrices").choices == ("diagonal", "full")
    assert gm.get("pped").option("variant").choices == ("both", "A", "B")
    d = mp.Design()
    assert (d.im_zeta, d.im_reduction, d.im_matrices) == (0.5, 0.0, "diagonal")
    assert (d.pped_variant, d.pped_matrices) == ("both", "full")


def test_labels_and_bases():
    assert [gm.label(n) for n in gm.names()] == ["P-PED", "P-PED_A", "P-PED_B",
                                                 "Impedance Matching"]
    assert {n for n, m in gm.METHODS.items() if m.base == "axially_rigid"} == {"pped_a", "pped_b"}


def test_an_unknown_method_is_refused_naming_the_registry():
    with pytest.raises(ValueError, match="method must be one of 'pped', 'pped_a', 'pped_b', 'im'"):
        gm.get("lqr")
    with pytest.raises(KeyError, match="options: matrices, zeta, reduction"):
        gm.get("im").option("gain")
    with pytest.raises(mp.DescriptionError, match="unknown method 'lqr'; use 'im' and/or 'pped'"):
        mp.loads(mp.thesis_file("ols").read_text().replace('methods = ["pped", "im"]',
                                                             'methods = ["lqr"]'), "ols.toml")


# --------------------------------------------------------------------------
# the design functions
# --------------------------------------------------------------------------
def test_every_method_has_its_family_s_design_function():
    for m in gm.METHODS.values():
        assert m.design is {"pped": gm.design_pped, "im": gm.design_im}[m.family]


@pytest.fixture
def counted(monkeypatch):
    """The registry with every entry's ``design`` a wrapper that records its calls."""
    calls = []

    def wrap(entry):
        def design(*args, **kw):
            calls.append((entry.name, kw))
            return entry.design(*args, **kw)
        return design

    monkeypatch.setattr(gm, "METHODS", {n: dataclasses.replace(m, design=wrap(m))
                                        for n, m in gm.METHODS.items()})
    return calls


def test_recipes_design_through_the_registry(counted):
    ref = {m: recipes.ols_gains(m, 45.0, -90.0) for m in ("im", "pped_a")}
    assert [c[0] for c in counted] == ["im", "pped_a"]
    assert counted[1][1]["variant"] == "A"
    counted.clear()
    sets = recipes.ols_gain_sets(45.0, -90.0)
    assert [c[0] for c in counted] == list(recipes.METHODS["ols"])
    assert [c[1]["variant"] for c in counted if c[0] != "im"] == ["A", "B"]
    for m, g in ref.items():
        np.testing.assert_array_equal(sets[m].P, g.P)
    counted.clear()
    recipes.laura_sara_gains("pped", 60.0, 45.0, -90.0)
    recipes.laura_sara_gains("im", 60.0, 45.0, -90.0)
    recipes.vs_gains("im", "VS2", 30.0)
    recipes.vs_gains("pped_b", "VS2", 30.0)
    assert [c[0] for c in counted] == ["pped", "im", "im", "pped_b"]
    assert counted[0][1]["variant"] == "both" and counted[1][1]["reduction"] == 0.07


def test_advise_designs_through_the_registry(counted):
    d = mp.load(mp.thesis_file("ols"))  # [design.pped] variant = "A"
    for m in ("im", "pped", "pped_b"):
        advise.design_gains(d, m, dict(S1=45.0, S2=-90.0))
    assert [c[0] for c in counted] == ["im", "pped", "pped_b"]
    assert counted[0][1]["matrices"] == "diagonal"
    assert [c[1]["variant"] for c in counted[1:]] == ["A", "B"]
    counted.clear()
    a = advise.advise(d, axes=dict(S1=[0.0, 90.0], S2=[0.0]), progress=False)
    assert sorted(c[0] for c in counted) == ["im", "im", "pped", "pped"]
    assert len(a.kappa) == 4


def _two_dof(m_b=3.0, k_b=4.0e4, J=0.2, c=0.05):
    """Base translation ``y`` on a spring, one joint ``q`` coupled to it through ``c``.

    With ``q`` locked the model is ``m_b y'' + k_b y = 0``: ``omega = sqrt(k_b / m_b)``.
    """
    return LinearModel(["y", "q"], np.array([[m_b, c], [c, J]]), np.diag([k_b, 0.0]))


@pytest.mark.parametrize("zeta,reduction", [(0.5, 0.0), (0.3, 0.07)])
def test_full_im_on_one_joint_is_eq_5_3(zeta, reduction):
    """``P = J omega^2``, ``D = 2 zeta J omega`` (eq. 5.3, eq. 3.32), ``omega`` the locked
    frequency reduced by ``reduction`` (§3.4.2)."""
    m_b, k_b, J = 3.0, 4.0e4, 0.2
    full = _two_dof(m_b, k_b, J)
    w = np.sqrt(k_b / m_b) * (1 - reduction)
    g = gm.get("im").design(full, full.drop(["q"]), ["q"], matrices="full", zeta=zeta,
                            reduction=reduction)
    assert (g.method, g.joints, g.locked, g.model) == ("im", ["q"], [], full)
    assert g.P == pytest.approx(np.array([[J * w**2]]), rel=1e-12)
    assert g.D == pytest.approx(np.array([[2 * zeta * J * w]]), rel=1e-12)
    assert g.info["omega_tuned"] == pytest.approx([w], rel=1e-12)
    # the closed loop with the base held: the joint at omega with damping ratio zeta
    s = np.roots([J, g.D[0, 0], g.P[0, 0]])
    assert abs(s[0]) == pytest.approx(w, rel=1e-12)
    assert -s[0].real / abs(s[0]) == pytest.approx(zeta, rel=1e-12)
    h = gm.design_im(full, full.drop(["q"]), ["q"], matrices="full", zeta=zeta,
                     reduction=reduction, M_rr=np.array([[2 * J]]))  # the VS recipe's M_rr
    assert h.P == pytest.approx(2 * g.P, rel=1e-12)


def test_diagonal_im_without_joint_coupling_tunes_each_joint_to_one_locked_frequency():
    """Two base translations on springs (locked frequencies sqrt(k_i / m_i)), two joints
    coupled to the base but not to each other: eq. 3.37 gives ``p_i = J_i omega_i^2`` and
    eq. 3.39 ``d_i = 2 zeta J_i omega_i``, the heavier joint on the first mode (§3.4.2)."""
    m, k, J = (2.0, 5.0), (8.0e3, 1.0e5), (0.3, 0.1)
    M = np.diag([m[0], m[1], J[0], J[1]])
    M[0, 2] = M[2, 0] = 0.02
    M[1, 3] = M[3, 1] = 0.01
    full = LinearModel(["x", "y", "q1", "q2"], M, np.diag([k[0], k[1], 0.0, 0.0]))
    w = np.sqrt(np.array(k) / np.array(m))
    assert w[0] < w[1]
    g = gm.design_im(full, full.drop(["q1", "q2"]), ["q1", "q2"], matrices="diagonal",
                     zeta=0.5, reduction=0.0)
    np.testing.assert_allclose(np.diag(g.P), np.array(J) * w**2, rtol=1e-12)
    np.testing.assert_allclose(np.diag(g.D), 2 * 0.5 * np.array(J) * w, rtol=1e-12)
    assert g.joints == ["q1", "q2"] and g.locked == []


def test_design_functions_refuse_unknown_options():
    full = _two_dof()
    with pytest.raises(ValueError, match="matrices must be one of 'diagonal', 'full'"):
        gm.design_im(full, full.drop(["q"]), ["q"], matrices="block", zeta=0.5, reduction=0.0)
    with pytest.raises(ValueError, match="matrices must be one of 'full', 'diagonal'"):
        gm.design_pped(np.eye(2), np.eye(2), 1.0, np.ones((2, 1)), ["q"], variant="A",
                       matrices="block", axially_rigid=True)
    with pytest.raises(ValueError, match="decouple=False"):
        gm.design_pped(np.eye(2), np.eye(2), 1.0, np.ones((2, 1)), ["q"], variant="A",
                       matrices="full", axially_rigid=True, decouple=False)


@pytest.mark.parametrize("s1,s2", [(45.0, -90.0), (0.0, 0.0), (-135.0, 120.0), (90.0, 180.0)])
def test_advise_on_ols_toml_gives_the_recipes_gains(s1, s2):
    """``ols.toml`` (IM diagonal, P-PED full, §5.2.2) through advise against
    recipes.ols_gains: the same gains from two model builders, to 1e-9."""
    d = mp.load(mp.thesis_file("ols"))
    for m, diagonal in (("im", True), ("pped_a", False), ("pped_b", False)):
        a = advise.design_gains(d, m, dict(S1=s1, S2=s2))
        r = recipes.ols_gains(m, s1, s2, 0.0, diagonal=diagonal)
        assert (a.joints, a.locked) == (r.joints, r.locked)
        for x, y in ((a.P, r.P), (a.D, r.D)):
            np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9 * max(np.abs(y).max(), 1e-300))
