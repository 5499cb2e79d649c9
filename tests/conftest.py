"""Shared pytest fixtures for the mmlib test suite."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    """Close every matplotlib figure after each test."""
    yield
    plt.close("all")


@pytest.fixture
def table_registry(monkeypatch):
    """Replace the table registry by an empty one.

    Returns the module :mod:`mmlib.results.registry`, whose ``register`` now
    fills the fresh registry (and which the CLI's ``tables`` command reads); the
    real one is restored after the test.
    """
    from mmlib.results import registry

    monkeypatch.setattr(registry, "REGISTRY", registry.Registry())
    return registry


@pytest.fixture
def ols_im_release():
    """``make(theta_s1_deg, theta_s2_deg)`` -> ``(IM GainSet, its plant, release state)`` on OLS.

    The release of §5.1.2 (1 cm of ``y_b``, ``theta_b`` held at zero, Guyan shape), IM's
    joints rigid at ``t = 0``: the case several tests take their closed loops from.
    """
    from mmlib import recipes, simulate

    def make(a=30.0, b=60.0):
        g = recipes.ols_gains("im", a, b, 0.0)
        m = g.plant()
        x0 = simulate.base_deflection_state(m, ["y_b", "theta_b"], (0.01, 0.0), rigid=g.joints)
        return g, m, x0

    return make
