"""mmlib.gainmethods: the one registry of gain methods, and that its users take it from there.

The independent references: the method names of the committed Chapter 5 and 6 tables (written by
the recipes before the registry existed) and the thesis's options (zeta = 0.5, §5.1.2; the 7 %
reduction of the experiments, §3.4.2, against none in the simulations).
"""

from __future__ import annotations

import pandas as pd
import pytest

from mmlib import advise, gainmethods as gm, manipulator as mp, recipes
from mmlib.paths import TABLES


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
