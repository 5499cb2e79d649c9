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


# --------------------------------------------------------------------------
# the Chapter 6 and notebook 08 figures, on small synthetic frames
# --------------------------------------------------------------------------
import json  # noqa: E402

import pytest  # noqa: E402

from mmlib import plotting as P  # noqa: E402
from mmlib import thesis  # noqa: E402

PTS = -180.0 + 45.0 * np.arange(8)
ANGLES = (-15.0, 60.0)


def _kappa_frame():
    """fig_6_4_6_5-like rows: both methods, both angles, IM unsaturated, some P-PED saturated."""
    rows = []
    for a in ANGLES:
        for meth in ("pped", "im"):
            for i, (s1, s2) in enumerate((s1, s2) for s2 in PTS for s1 in PTS):
                share = 0.0 if meth == "im" else (0.5 if i % 3 == 0 else 0.0)
                rows.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2, method=meth,
                                 kappa_per_s=(0.9 if meth == "im" else 0.1) * (i + 1) / 64,
                                 flag="ok", sat_after_share=share, saturated=share > 0.05))
    return pd.DataFrame(rows)


def _predicted_frame(top=1.5):
    k = _kappa_frame().drop(columns=["flag", "sat_after_share", "saturated"])
    k["kappa_per_s"] = k.kappa_per_s * top / k.kappa_per_s.max()
    k["stable"] = True
    return k


def _titles(fig):
    return [ax.get_title() for ax in fig.axes] + [fig._suptitle.get_text() if fig._suptitle else ""]


def test_predicted_im_beside_figure_6_5_shares_one_norm_and_one_colour_bar():
    pred, meas = _predicted_frame(top=1.5), _kappa_frame()
    fig = P.ch6_predicted_im(pred, meas, provenance="synthetic")
    meshes = [c for ax in fig.axes for c in ax.collections if hasattr(c, "get_array")
              and c.get_array() is not None and c.get_array().ndim >= 1 and c.get_array().size == 64]
    assert len(meshes) == 4  # two rows (prediction, measured) x two LAURA angles
    assert all(m.norm is meshes[0].norm for m in meshes)
    vmax = max(pred[pred.method == "im"].kappa_per_s.max(), meas[meas.method == "im"].kappa_per_s.max())
    assert meshes[0].norm.vmin == pytest.approx(0.0, abs=1e-12)
    assert meshes[0].norm.vmax == pytest.approx(vmax, rel=1e-12)
    assert len(fig.axes) == 5  # four panels and a single colour bar
    titles = " ".join(_titles(fig))
    for a in ANGLES:  # the thesis's Figure 6.5 peaks, read from mmlib.thesis
        assert f"{thesis.CH6_IM_KAPPA[a][0]:.2f} 1/s" in titles
    assert "synthetic" in titles


def test_predicted_im_hatches_an_unstable_prediction():
    pred = _predicted_frame()
    pred.loc[(pred.method == "im") & (pred.theta_s1_deg == 0) & (pred.theta_s2_deg == 0),
             "stable"] = False
    fig = P.ch6_predicted_im(pred, _kappa_frame())
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert texts.count("no gains\nor unstable") == 2  # one per LAURA angle


def test_loss_budget_draws_the_thesis_peaks_and_keeps_the_legend_off_the_bars():
    rows = []
    for item in ("none", "couplers", "sara_mass_corrections", "air_bearing_drag"):
        for sw in ("off", "on"):
            for a in ANGLES:
                rows.append(dict(item=item, switched=sw, laura2_deg=a, method="im",
                                 peak_kappa_per_s=0.5 + 0.1 * len(item) / 10, source="poles"))
    fig = P.testbed_loss_budget(pd.DataFrame(rows))
    for ax in fig.axes:
        lines = {ln.get_gid(): ln.get_xdata()[0] for ln in ax.lines if ln.get_gid()}
        for a in ANGLES:
            assert lines[f"thesis_peak_{a:g}"] == pytest.approx(thesis.CH6_IM_KAPPA[a][0],
                                                                abs=1e-12)
        assert ax.get_legend() is None  # the legend is the figure's, below the panels
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]  # the panels share them
    assert len(labels) == 3 and not any("_" in s for s in labels)
    assert "SARA mass corrections" in labels
    fig.canvas.draw()
    (leg,) = fig.legends
    top_of_legend = leg.get_window_extent().y1
    assert all(top_of_legend < ax.get_window_extent().y0 for ax in fig.axes)


def test_saturation_figure_draws_every_record_and_says_synthetic():
    k = _kappa_frame()
    fig = P.ch6_saturation(k, provenance="synthetic")
    strip, shares = fig.axes
    n_strip = sum(len(c.get_offsets()) for c in strip.collections)
    n_share = sum(len(c.get_offsets()) for c in shares.collections)
    assert n_strip == int((k.sat_after_share <= 0).sum())
    assert n_share == int((k.sat_after_share > 0).sum())
    im = k[k.method == "im"]
    xs = np.concatenate([c.get_offsets()[:, 0] for c in strip.collections])
    # the IM records (all at share 0) are spread sideways, not stacked on one x
    assert len(np.unique(np.round(xs, 9))) > len(im) // 2
    assert "synthetic" in fig._suptitle.get_text()
    fig = P.ch6_saturation(k, provenance="laboratory")
    assert "synthetic" not in " ".join(_titles(fig))


def _other_frame():
    rows = []
    for a in ANGLES:
        for j, s1 in enumerate(PTS[:5]):
            rows.append(dict(series="full", laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=0.0,
                             kappa_per_s=0.3, flag="ok", saturated=False,
                             kappa_grid_per_s=0.05, saturated_grid=j == 0,
                             grid_mean_kappa_per_s=0.05))
            rows.append(dict(series="undecoupled", laura2_deg=a, theta_s1_deg=s1,
                             theta_s2_deg=0.0, kappa_per_s=0.06, flag="ok", saturated=False,
                             kappa_grid_per_s=0.05, saturated_grid=False,
                             grid_mean_kappa_per_s=0.05))
        for s1 in (-30.0, 150.0, 15.0):
            rows.append(dict(series="special", laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=-15.0,
                             kappa_per_s=0.4, flag="ok", saturated=False, kappa_grid_per_s=np.nan,
                             saturated_grid=np.nan, grid_mean_kappa_per_s=0.05))
    return pd.DataFrame(rows)


def test_special_configurations_sit_on_their_own_axis():
    o = _other_frame()
    fig = P.pped_other_experiments(o, provenance="synthetic")
    *grid_axes, special = fig.axes
    assert len(grid_axes) == len(ANGLES)
    n = {ax: sum(len(c.get_offsets()) for c in ax.collections) for ax in fig.axes}
    assert n[special] == int((o.series == "special").sum())
    for ax, a in zip(grid_axes, ANGLES):
        assert n[ax] == int(((o.series != "special") & (o.laura2_deg == a)).sum())
    assert len(special.get_xticklabels()) == int((o.series == "special").sum())
    assert "synthetic" in fig._suptitle.get_text() and fig._suptitle.get_text().startswith("§6.2.1")


def test_maps_figure_names_each_z_quantity_and_has_a_colour_bar():
    rows = [dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2, map=m,
                 value=(i + 1) / 64)
            for a in ANGLES for m in ("cm", "adm", "mim")
            for i, (s1, s2) in enumerate((s1, s2) for s2 in PTS for s1 in PTS)]
    fig = P.fig_6_7_to_6_9(pd.DataFrame(rows))
    surf = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(surf) == 6
    assert sorted(ax.get_zlabel().split()[0] for ax in surf) == sorted(["CM", "ADM", "MIM"] * 2)
    bars = [ax for ax in fig.axes if ax.name != "3d"]
    assert len(bars) == 1 and "maximum" in bars[0].get_ylabel()


def test_retuning_maps_share_one_scale():
    rows = [dict(system="OLS", theta_s1_deg=s1, theta_s2_deg=s2, kappa_fixed_per_s=0.5,
                 kappa_oracle_scale_per_s=2.0 * (i + 1) / 64)
            for i, (s1, s2) in enumerate((s1, s2) for s2 in PTS for s1 in PTS)]
    fig = P.retuning_maps(pd.DataFrame(rows))
    m1, m2 = (ax.collections[0] for ax in fig.axes[:2])
    assert m1.norm is m2.norm and m1.norm.vmax == pytest.approx(2.0, rel=1e-12)


@pytest.mark.parametrize("call, frame, column", [
    (lambda d: P.fig_6_4_6_5(d), _kappa_frame, "flag"),
    (lambda d: P.ch6_predicted_im(_predicted_frame(), d), _kappa_frame, "kappa_per_s"),
    (lambda d: P.ch6_saturation(d), _kappa_frame, "sat_after_share"),
    (lambda d: P.pped_other_experiments(d), _other_frame, "grid_mean_kappa_per_s"),
    (lambda d: P.testbed_loss_budget(d),
     lambda: pd.DataFrame(dict(item=["none"], switched=["off"], laura2_deg=[-15.0],
                               method=["im"], peak_kappa_per_s=[0.7], source=["poles"])),
     "source"),
])
def test_a_missing_column_is_named(call, frame, column):
    with pytest.raises(ValueError, match=column):
        call(frame().drop(columns=[column]))


def test_records_provenance_reads_the_sidecars(tmp_path):
    def sidecar(name, prov):
        (tmp_path / f"{name}.json").write_text(json.dumps(dict(kind="deployment",
                                                               provenance=prov)))
    sidecar("a", "synthetic")
    sidecar("b", "synthetic")
    assert P.records_provenance("deployment", root=tmp_path) == "synthetic"
    sidecar("c", "laboratory")
    assert P.records_provenance("deployment", root=tmp_path) == "laboratory and synthetic"


def test_marked_cells_are_framed_once_each_with_one_legend_entry():
    df = _grid()
    df["saturated"] = df.kappa > 0.5
    fig, ax = plt.subplots()
    grid_heatmap(ax, df, "kappa", mark="saturated", mark_label="saturated")
    dashed = [p for p in ax.patches if p.get_linestyle() == "--"]
    assert len(dashed) == int(df.saturated.sum())
    assert [p.get_label() for p in dashed].count("saturated") == 1
    centres = {(round(p.get_x() + p.get_width() / 2, 6), round(p.get_y() + p.get_height() / 2, 6))
               for p in dashed}
    assert centres == {(a, b) for a, b in zip(df[df.saturated].theta_s1_deg,
                                              df[df.saturated].theta_s2_deg)}
