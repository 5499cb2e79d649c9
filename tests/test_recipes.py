"""The gain recipes of mmlib.recipes: the thesis's manipulators, METHODS, the carried model."""

import ast
import inspect

import numpy as np
import pytest

from mmlib import gains, maps, msd, paths, recipes, thesis
from mmlib.models import LauraSaraParameters
from mmlib.modal import modes
from mmlib.models import SARA_BASE, SARA_JOINTS, VS_SYSTEMS, laura_sara, ols, vs_manipulator
from mmlib.testing import assert_abs_close, assert_rel_close

#: (manipulator, configuration, fresh model of that configuration)
CASES = [
    ("laura_sara", (-15.0, 45.0, -90.0), lambda: laura_sara(-15.0, 45.0, -90.0, 0.0)),
    ("laura_sara", (60.0, -45.0, 30.0, 10.0), lambda: laura_sara(60.0, -45.0, 30.0, 10.0)),
    ("ols", (30.0, 60.0), lambda: ols(30.0, 60.0, 0.0)),
    ("vs", ("VS2", 45.0), lambda: vs_manipulator("VS2", 45.0)),
]


# -- constants ---------------------------------------------------------------------
def test_im_constants_are_the_thesis_values():
    # §3.4.2: "The model frequencies were therefore reduced by 7%"; §5.1.2/§6.2.2: zeta = 0.5
    assert recipes.IM_REDUCTION == 0.07
    assert recipes.IM_ZETA == 0.5
    sig = inspect.signature(recipes.laura_sara_gains).parameters
    assert sig["reduction"].default is recipes.IM_REDUCTION
    assert sig["zeta"].default is recipes.IM_ZETA
    assert inspect.signature(recipes.im_diagonal_gains).parameters["reduction"].default \
        is recipes.IM_REDUCTION


def test_methods_cover_the_recipes():
    assert set(recipes.METHODS) == {"laura_sara", "ols", "vs"}
    for manip, cfg, _ in CASES:
        for meth in recipes.METHODS[manip]:
            g = recipes.gains_for(manip, meth, *cfg)
            assert g.method == meth
            assert g.P.shape == g.D.shape == (len(g.joints), len(g.joints))


# -- gains_for ---------------------------------------------------------------------
def test_gains_for_is_the_recipe():
    a = recipes.gains_for("laura_sara", "im", -15.0, 45.0, -90.0, diagonal=False)
    b = recipes.laura_sara_gains("im", -15.0, 45.0, -90.0, diagonal=False)
    np.testing.assert_array_equal(a.P, b.P)
    np.testing.assert_array_equal(a.D, b.D)
    a = recipes.gains_for("ols", "pped_b", 30.0, 60.0, diagonal=False)
    b = recipes.ols_gains("pped_b", 30.0, 60.0, diagonal=False)
    np.testing.assert_array_equal(a.P, b.P)
    a = recipes.gains_for("vs", "pped_a", "VS3", 20.0)
    b = recipes.vs_gains("pped_a", "VS3", 20.0)
    np.testing.assert_array_equal(a.D, b.D)


def test_gains_for_rejects_unknown_method_naming_the_valid_ones():
    with pytest.raises(ValueError, match=r"'pped', 'im' for LAURA-SARA, got 'pped_a'"):
        recipes.gains_for("laura_sara", "pped_a", -15.0, 45.0, -90.0)
    with pytest.raises(ValueError, match=r"'pped_a', 'pped_b', 'im' for OLS, got 'pped'"):
        recipes.gains_for("ols", "pped", 30.0, 60.0)
    with pytest.raises(ValueError, match=r"'pped_a', 'pped_b', 'im' for VS, got 'lqr'"):
        recipes.gains_for("vs", "lqr", "VS1", 0.0)
    with pytest.raises(ValueError, match=r"manipulator must be one of 'laura_sara', 'ols', 'vs'"):
        recipes.gains_for("puma", "im", 0.0)


def test_recipes_check_their_method_against_methods():
    with pytest.raises(ValueError, match="for LAURA-SARA"):
        recipes.laura_sara_gains("pped_b", -15.0, 45.0, -90.0)
    with pytest.raises(ValueError, match="for OLS"):
        recipes.ols_gains("both", 30.0, 60.0)
    with pytest.raises(ValueError, match="for VS"):
        recipes.vs_gains("pped", "VS1", 0.0)


# -- the carried model -------------------------------------------------------------
@pytest.mark.parametrize("manip, cfg, fresh", CASES)
def test_carried_model_closed_loop_equals_a_freshly_built_model(manip, cfg, fresh):
    model = fresh()
    for meth in recipes.METHODS[manip]:
        for opts in ([{}] if manip == "vs" else [dict(diagonal=True), dict(diagonal=False)]):
            g = recipes.gains_for(manip, meth, *cfg, **opts)
            # the carried model is the complete one: micro-manipulator free, nothing dropped
            assert g.model.names == model.names
            np.testing.assert_array_equal(g.model.M, model.M)
            np.testing.assert_array_equal(g.model.K, model.K)
            a, b = g.closed_loop(), g.closed_loop(model)
            np.testing.assert_array_equal(a.A, b.A)
            np.testing.assert_array_equal(a.poles, b.poles)
            assert a.stable == b.stable


def test_diagonal_im_locks_the_wrist_of_the_carried_model():
    g = recipes.laura_sara_gains("im", -15.0, 30.0, -60.0)
    assert g.locked == ["theta_S3"] and g.joints == SARA_JOINTS[:2]
    assert "theta_S3" in g.model.names and "theta_S3" not in g.plant().names
    assert g.plant().n == g.model.n - 1
    m, P, D = recipes.im_diagonal_gains(-15.0, 30.0, -60.0)
    assert m.names == g.plant().names
    np.testing.assert_array_equal(m.M, laura_sara(-15.0, 30.0, -60.0, 0.0).drop(["theta_S3"]).M)
    np.testing.assert_array_equal(P, g.P)
    np.testing.assert_array_equal(D, g.D)


def test_im_is_tuned_to_the_locked_frequencies_reduced_by_im_reduction():
    # the locked model the recipe derives (coordinates dropped) is the locked model itself
    cfg = (60.0, 45.0, 90.0, 0.0)
    locked = laura_sara(*cfg, sara="locked")
    g = recipes.laura_sara_gains("im", *cfg)
    w = gains.im_tuning_frequencies(locked, 2, reduction=recipes.IM_REDUCTION)
    np.testing.assert_array_equal(g.info["omega_tuned"], w)
    assert_rel_close(g.info["omega_tuned"], 0.93 * 2 * np.pi * modes(locked).freq_hz[:2], 1e-12,
                     "7 % below the locked model frequencies")
    sim = recipes.laura_sara_gains("im", *cfg, reduction=0.0)
    assert_rel_close(g.info["omega_tuned"] / sim.info["omega_tuned"], [0.93, 0.93], 1e-12,
                     "reduction 0 vs IM_REDUCTION")
    ols_im = recipes.ols_gains("im", 30.0, 60.0)   # simulations: no reduction by default
    np.testing.assert_array_equal(
        ols_im.info["omega_tuned"],
        gains.im_tuning_frequencies(ols(30.0, 60.0, sara="locked"), 2))


# -- the thesis's numbers ------------------------------------------------------------
@pytest.mark.parametrize("system", list(VS_SYSTEMS))
@pytest.mark.parametrize("theta", [0.0, 30.0, 90.0, 135.0, -60.0])
def test_pped_on_vs_geometry_is_eq_5_2(system, theta):
    p = VS_SYSTEMS[system]
    base = vs_manipulator(system, base_only=True)
    k_b = base.K[0, 0]
    # eq. 3.25-type cantilever: 12 EI / L^3 transverse base stiffness, base mass m_b
    assert_rel_close(k_b, 12 * p.E * p.I_area / p.L_e**3, 1e-12, "VS base stiffness")
    opt = msd.optimal_gains_analytic(p.m_b, p.m_r, k_b)
    c = np.cos(np.radians(theta))
    a = recipes.vs_gains("pped_a", system, theta)
    b = recipes.vs_gains("pped_b", system, theta)
    assert_rel_close(a.P[0, 0] + 1.0, 0.25 * opt.k_r * p.L_r**2 * c**2 + 1.0, 1e-12, "p_A")
    assert_rel_close(a.D[0, 0] + 1.0, 0.25 * opt.c_r * p.L_r**2 * c**2 + 1.0, 1e-12, "d_A")
    assert_rel_close(b.P[0, 0], 0.25 * opt.k_r * p.L_r**2, 1e-12, "p_B")
    assert_rel_close(b.D[0, 0], 0.25 * opt.c_r * p.L_r**2, 1e-12, "d_B")


def test_vs_im_gains_eq_5_3():
    p = VS_SYSTEMS["VS3"]
    g = recipes.vs_gains("im", "VS3", 45.0)
    w = g.info["omega_tuned"][0]
    assert_rel_close(w, 2 * np.pi * modes(vs_manipulator("VS3", 45.0, locked=True)).freq_hz[0],
                     1e-12, "omega_e")
    assert_rel_close([g.P[0, 0], g.D[0, 0]], [p.J_r * w**2, 2 * 0.5 * p.J_r * w], 1e-12, "eq. 5.3")


@pytest.mark.parametrize("a", [-15, 60])
def test_laura_sara_pped_uses_eq_6_3_6_4(a):
    g = recipes.laura_sara_gains("pped", a, 45.0, -90.0)
    d = g.info["design"]
    assert_rel_close(d.k_hat, thesis.EQ_6_3_6_4[a], 0.003, f"k_hat at {a} deg")
    # each direction gets the Appendix B optimum for its own mass and stiffness; the
    # micro-manipulator mass is the sum of the SARA1-3 masses of Table 2.4 (4.581 kg)
    bodies = LauraSaraParameters().bodies
    m_r = sum(bodies[k].mass for k in ("SARA1", "SARA2", "SARA3"))
    assert abs(m_r - 4.581) < 1e-12
    for i in range(2):
        opt = msd.optimal_gains_analytic(d.m_hat[i], m_r, d.k_hat[i])
        assert_rel_close([d.k_r_hat[i], d.c_r_hat[i]], [opt.k_r, opt.c_r], 1e-12, "direction")
    # eq. 3.24: the Cartesian gains are diagonal in the principal directions
    assert np.allclose(d.Z.T @ d.K_r @ d.Z, np.diag(d.k_r_hat), rtol=1e-10, atol=1e-8)


@pytest.mark.parametrize("a", [-15, 60])
def test_laura_sara_pped_without_decoupling_uses_the_raw_diagonals_of_eq_6_1_6_2(a):
    # §6.2.1 "gains calculated directly from K_b,-15 and K_b,60": the base x and y taken as
    # principal, their masses and stiffnesses the diagonals of the reduced M_b and K_b; the
    # printed eq. 6.1-6.2 diagonals (1.648e5 and 3.296e3 at -15 deg) are what enters
    g = recipes.laura_sara_gains("pped", a, 45.0, -90.0, decouple=False)
    d = g.info["design"]
    assert g.info["decoupled"] is False
    np.testing.assert_array_equal(d.Z, np.eye(2))
    kb = thesis.EQ_6_1_6_2[a]
    assert_rel_close(d.k_hat, [kb["k_xx"], kb["k_yy"]], 0.003, f"k_hat = diag K_b at {a} deg")
    # decoupling changes the design wherever x and y are coupled (they are, strongly)
    dec = recipes.laura_sara_gains("pped", a, 45.0, -90.0)
    assert dec.info["decoupled"] is True
    assert not np.allclose(dec.P, g.P, rtol=1e-3)


def _share_case(J_cm):
    # a base with principal directions x (stiff) and y (soft), Z = I, on a 2-joint micro
    d = gains.pped_design_principal(np.eye(2), [5.0, 5.0], [1e5, 1e3], 4.0, np.asarray(J_cm),
                                    diagonal=True)
    return gains.GainSet("pped", ["S1", "S2"], d.P, d.D, [], dict(design=d))


def test_pped_stiff_share_is_zero_when_the_reaction_misses_the_stiff_direction():
    # J_cm rows are the base x and y: joints that move the centre of mass along y only put
    # no reaction into the stiff x direction, so the stiff share is 0; along x only, it is 1
    assert abs(recipes.pped_stiff_share(_share_case([[0.0, 0.0], [0.3, 0.1]]))) <= 1e-12
    assert abs(recipes.pped_stiff_share(_share_case([[0.3, 0.1], [0.0, 0.0]])) - 1.0) < 1e-12
    mixed = recipes.pped_stiff_share(_share_case([[0.3, 0.1], [0.2, 0.2]]))
    assert 0.0 < mixed < 1.0


def test_full_and_diagonal_gains_differ_and_are_stable_for_ols():
    full = recipes.ols_gains("im", 30.0, 60.0, diagonal=False)
    diag = recipes.ols_gains("im", 30.0, 60.0, diagonal=True)
    assert full.P.shape == (3, 3) and diag.P.shape == (2, 2) and diag.locked == ["theta_S3"]
    assert np.count_nonzero(np.abs(full.P - np.diag(np.diag(full.P))) > 1e-9) > 0
    for g in (full, diag):
        assert g.closed_loop().stable


# -- the LAURA-SARA prediction-map grid ----------------------------------------------
def test_grid_normalised_and_shape():
    df = recipes.laura_sara_grid(-15, [-90, 0, 90], [-90, 0, 90], progress=False)
    assert len(df) == 9
    for c in ("cm", "adm", "mim"):
        assert_abs_close(df[c + "_norm"].max(), 1.0, 1e-15, f"{c} max")
        assert (df[c] > 1e-9 * df[c].max()).all()
    model = laura_sara(-15.0, 90.0, 0.0, 0.0).drop(["theta_S3"])
    one = maps.prediction_maps(model, SARA_JOINTS[:2], SARA_BASE, norm_coords=SARA_BASE)
    row = df[(df.theta_s1_deg == 90) & (df.theta_s2_deg == 0)].iloc[0]
    for c in ("cm", "adm", "mim"):
        assert_rel_close(row[c], one[c], 1e-12, f"grid {c} = single evaluation")


def test_grid_bad_wrist():
    with pytest.raises(ValueError, match="wrist"):
        recipes.laura_sara_grid(-15, [0], [0], wrist="free")


# -- structure -----------------------------------------------------------------------
#: Library modules with neither function-level imports nor private cross-module imports.
LIBRARY = ["checks", "examples", "fitting", "gains", "kappa", "maps", "modal", "performance",
           "recipes", "simulate", "testbed/experiments"]


@pytest.mark.parametrize("name", LIBRARY)
def test_library_module_imports_are_top_level_and_public(name):
    src = (paths.ROOT / "mmlib" / f"{name}.py").read_text(encoding="utf-8")
    tree = ast.parse(src)
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            inner = [n for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))]
            assert not inner, f"function-level import in {name}.{node.name}"
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            private = [a.name for a in node.names if a.name.startswith("_")]
            assert not private, f"{name} imports private {private} from .{node.module}"
