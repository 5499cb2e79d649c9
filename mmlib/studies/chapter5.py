"""Chapter 5 studies: the VS1-VS4 and OLS simulations and their maps.

Each is computed once (:func:`mmlib.cache.cached`) and read by
:mod:`mmlib.results.ch5` (and the chapters that build on it).

References
----------
Van Vliet (1997), Chapter 5, Figures 5.2-5.16.
"""

from __future__ import annotations

import pandas as pd

from .. import performance as pf
from .. import recipes
from ..cache import cached

__all__ = ["vs_results", "vs_map_results", "ols_results", "ols_map_results", "ols_alternatives",
           "vs_map_r2", "ols_map_r2"]


@cached
def vs_results() -> pd.DataFrame:
    """The VS study (:func:`mmlib.performance.vs_study`), computed once (:func:`mmlib.cache.cached`)."""
    return pf.vs_study()


@cached
def vs_map_results() -> pd.DataFrame:
    """VS prediction maps (:func:`mmlib.performance.vs_maps`)."""
    return pf.vs_maps()


@cached
def ols_results() -> pd.DataFrame:
    """The OLS study with the default matrices (:data:`mmlib.performance.OLS_MATRICES`)."""
    return pf.ols_study()


@cached
def ols_map_results() -> pd.DataFrame:
    """OLS prediction maps (:func:`mmlib.performance.ols_maps`)."""
    return pf.ols_maps()


@cached
def ols_alternatives() -> pd.DataFrame:
    """Eigenvalue κ of OLS with the other matrix structure of each method, and IM with 7 %."""
    other = {m: ("diagonal" if v == "full" else "full") for m, v in pf.OLS_MATRICES.items()}
    a = pf.ols_study(matrices=other, time_history=False)
    b = pf.ols_study(methods=("im",), reduction=recipes.IM_REDUCTION, time_history=False)
    b["matrices"] = "diagonal, 7 % reduction"
    return pd.concat([a, b], ignore_index=True)


def vs_map_r2() -> pd.DataFrame:
    """Figure 5.5: r2 of each map against each method's eigenvalue κ, per VS system."""
    return pf.correlations(vs_results(), vs_map_results(), ["theta_r_deg"], by=["system"])


def ols_map_r2() -> pd.DataFrame:
    """Figure 5.12: r2 of each map against each method's eigenvalue κ, OLS."""
    return pf.correlations(ols_results(), ols_map_results(), ["theta_s1_deg", "theta_s2_deg"])
