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
