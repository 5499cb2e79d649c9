"""The heat map of the coarse experiment grids (Figures 6.4-6.6)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from mmlib.plotting import grid_heatmap  # noqa: E402


def _grid(drop=()):
    pts = -180.0 + 45.0 * np.arange(8)
    rows = [dict(theta_s1_deg=a, theta_s2_deg=b, kappa=0.01 * (i + 1))
            for i, (a, b) in enumerate((a, b) for b in pts for a in pts) if (a, b) not in drop]
    return pd.DataFrame(rows)


def test_every_point_annotated_and_missing_hatched():
    fig, ax = plt.subplots()
    df = _grid(drop={(90.0, 0.0), (135.0, 0.0)})
    grid_heatmap(ax, df, "kappa", missing="no gains", outline=lambda v: v > 0.6,
                 outline_label="above")
    texts = [t.get_text() for t in ax.texts]
    assert len(texts) == 64
    assert texts.count("no gains") == 2
    assert "0.01" in texts and "0.64" in texts
    hatched = [p for p in ax.patches if p.get_hatch()]
    assert len(hatched) == 2
    framed = [p for p in ax.patches if not p.get_hatch()]
    assert len(framed) == int((df.kappa > 0.6).sum())
    assert [p.get_label() for p in framed].count("above") == 1  # one legend entry
    plt.close(fig)


def test_shared_norm_is_used():
    fig, (a1, a2) = plt.subplots(1, 2)
    norm = mcolors.Normalize(0.0, 2.0)
    m1 = grid_heatmap(a1, _grid(), "kappa", norm=norm)
    m2 = grid_heatmap(a2, _grid(), "kappa")
    assert m1.norm is norm and (m1.norm.vmin, m1.norm.vmax) == (0.0, 2.0)
    assert (m2.norm.vmin, m2.norm.vmax) == (0.01, 0.64)  # its own range by default
    plt.close(fig)
