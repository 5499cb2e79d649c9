"""Figures in the style of the thesis: arm mode shapes and surface maps.

References
----------
Van Vliet (1997), Figure 2.6 (model), Figure 2.9 (impact fit), Figures C.1-C.5 (surfaces over the
SARA shoulder and elbow angles).
"""

from __future__ import annotations

import io

import numpy as np

from . import paths
from .io import write_bytes_atomic
from .structures import LinearModel

__all__ = ["arm_polyline", "plot_arm", "plot_surface", "grid_to_matrix", "grid_heatmap", "savefig",
           "figure_2_9", "MAP_NAMES", "BUDGET_LABELS", "require_columns", "records_provenance", "fig_6_4_6_5",
           "ch6_predicted_im", "fig_6_7_to_6_9", "ch6_saturation", "pped_other_experiments",
           "testbed_loss_budget", "zeta_sweep", "retuning_maps", "bound_fraction_map"]


def _hermite(x, L):
    s = x / L
    return (1 - 3 * s**2 + 2 * s**3, L * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3,
            L * (-s**2 + s**3))


def arm_polyline(model: LinearModel, vector: np.ndarray | None = None, scale: float = 1.0,
                 *, n_beam: int = 21) -> np.ndarray:
    """Points along the arm, nominal or displaced by ``scale * vector``.

    The path runs shoulder -> link 1 (cubic Hermite deflection between its
    nodes) -> elbow -> link 2 -> SARA base -> SARA elbow and wrist axes.  Works for any model built by :func:`mmlib.models.laura_sara`.

    Parameters
    ----------
    model : LinearModel
    vector : ndarray, optional
        Displacement of the model's coordinates (a mode shape).
    scale : float
        Multiplier on ``vector`` for display.
    n_beam : int
        Points per flexible link.

    Returns
    -------
    ndarray, shape (k, 2)
    """
    q = np.zeros(model.n) if vector is None else scale * np.asarray(vector, float)
    fr = model.frames

    def at(name):
        f = fr[name]
        d = f.T @ q
        return f.origin + d[:2], d

    pts = [at("ground")[0]]
    for beam, prox, dist in (("link1", "L1o", "L2i"), ("link2", "L2o", "S0")):
        n1, n2 = fr[beam + "_n1"], fr[beam + "_n2"]
        d1, d2 = n1.T @ q, n2.T @ q
        e = n2.origin - n1.origin
        L = np.linalg.norm(e)
        e /= L
        nvec = np.array([-e[1], e[0]])
        v1, v2 = d1[:2] @ nvec, d2[:2] @ nvec
        u1, u2 = d1[:2] @ e, d2[:2] @ e
        for x in np.linspace(0.0, L, n_beam):
            h = _hermite(x, L)
            v = h[0] * v1 + h[1] * d1[2] + h[2] * v2 + h[3] * d2[2]
            u = u1 + (u2 - u1) * x / L
            pts.append(n1.origin + x * e + u * e + v * nvec)
        pts.append(at(dist)[0])
    for name in ("S1", "S2", "S3"):
        if name in fr:
            pts.append(at(name)[0])
    return np.array(pts)


def plot_arm(ax, model: LinearModel, vector=None, *, scale: float = 0.15, label=None,
             nominal: bool = True, **kw):
    """Draw the nominal arm (grey) and its displaced shape on ``ax``.

    ``scale`` is the display size of the largest frame translation in
    ``vector`` (m), so mode shapes of any normalisation look alike.
    """
    if nominal:
        p0 = arm_polyline(model)
        ax.plot(p0[:, 0], p0[:, 1], color="0.7", lw=2, zorder=1)
    if vector is not None:
        v = np.asarray(vector, float)
        trans = max(np.abs(f.T[:2] @ v).max() for f in model.frames.values())
        p = arm_polyline(model, v, scale / trans if trans > 0 else 1.0)
        ax.plot(p[:, 0], p[:, 1], label=label, **kw)
    ax.set_aspect("equal")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    return ax


def grid_to_matrix(df, x: str, y: str, z: str, *, periodic: bool = False):
    """Pivot a tidy table into ``(X, Y, Z)`` mesh arrays for surface plots.

    With ``periodic`` the grid is closed over 360 deg: when the axes run
    -180..165 deg the -180 deg edge is repeated at +180 deg, so the surface
    spans the whole range like the thesis's figures.
    """
    tab = df.pivot_table(index=y, columns=x, values=z)
    xs = tab.columns.to_numpy(float)
    ys = tab.index.to_numpy(float)
    Z = tab.to_numpy(float)
    if periodic:
        if xs[-1] - xs[0] < 360 - 1e-9:
            xs = np.append(xs, xs[0] + 360.0)
            Z = np.hstack([Z, Z[:, :1]])
        if ys[-1] - ys[0] < 360 - 1e-9:
            ys = np.append(ys, ys[0] + 360.0)
            Z = np.vstack([Z, Z[:1]])
    X, Y = np.meshgrid(xs, ys)
    return X, Y, Z


def plot_surface(ax, X, Y, Z, *, zlabel="", title="", cmap="viridis", ticks=(-180, -90, 0, 90, 180),
                 **kw):
    """Surface plot over (theta_S1, theta_S2) like the thesis's figures.

    ``ax`` must be a 3-D axes (``fig.add_subplot(projection="3d")``).
    """
    ax.plot_surface(X, Y, Z, cmap=cmap, linewidth=0.2, edgecolor="k", antialiased=True, **kw)
    ax.set_xlabel(r"$\bar\theta_{S1}$ (deg)")
    ax.set_ylabel(r"$\bar\theta_{S2}$ (deg)")
    ax.set_zlabel(zlabel)
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    if title:
        ax.set_title(title)
    return ax


def grid_heatmap(ax, df, z: str, *, x: str = "theta_s1_deg", y: str = "theta_s2_deg",
                 step: float = 45.0, lo: float = -180.0, norm=None, cmap="viridis",
                 fmt: str = "{:.2f}", missing: str = "none", title: str = "", fontsize=7,
                 outline=None, outline_label: str = "", mark: str | None = None,
                 mark_label: str = ""):
    """A coarse configuration grid as a heat map, every grid point annotated with its value.

    For the 45 deg experiment grids of Chapter 6 (Figures 6.4-6.6), where a
    3-D surface through 8 x 8 points hides the data: each configuration is one
    cell centred on its (θ̄_S1, θ̄_S2), marked with a dot and labelled with
    its value; a configuration without a value (no gains, no accepted fit) is
    hatched and labelled ``missing``.

    Parameters
    ----------
    ax : matplotlib Axes (2-D)
    df : pandas.DataFrame
        Tidy rows with columns ``x``, ``y`` and ``z``; NaN ``z`` counts as missing.
    z : str
        The column drawn.
    x, y : str
        The grid columns (degrees).
    step, lo : float
        The grid spacing and first point: the grid is ``lo, lo + step, ...``
        below ``lo + 360``; points absent from ``df`` are missing.
    norm : matplotlib.colors.Normalize, optional
        The colour scale; pass the same one to panels that must be compared
        (default: the range of this panel).
    cmap : str
    fmt : str
        Format of the annotations.
    missing : str
        The label of a missing configuration.
    title : str
    fontsize : float
        Of the annotations.
    outline : callable, optional
        ``outline(value) -> bool``: cells for which it holds get a black frame
        (a reference value of the thesis, such as its 5 % bound).
    outline_label : str
        Legend label of the framed cells.
    mark : str, optional
        A boolean column of ``df``: cells where it is true get a dashed red
        frame (a value the method cannot trust, such as a saturated record).
    mark_label : str
        Legend label of the marked cells.

    Returns
    -------
    matplotlib.collections.QuadMesh
        For a colour bar (``fig.colorbar(mesh, ax=...)``).
    """
    import matplotlib.colors as mcolors

    pts = lo + step * np.arange(int(round(360.0 / step)))
    tab = df.pivot_table(index=y, columns=x, values=z).reindex(index=pts, columns=pts)
    Z = np.ma.masked_invalid(tab.to_numpy(float))
    if norm is None:
        norm = mcolors.Normalize(float(Z.min()), float(Z.max()))
    edges = np.append(pts, pts[-1] + step) - step / 2
    mesh = ax.pcolormesh(edges, edges, Z, cmap=cmap, norm=norm, edgecolors="w", linewidth=0.5)
    cm = mesh.get_cmap()
    for i, yy in enumerate(pts):
        for j, xx in enumerate(pts):
            if Z.mask is not np.ma.nomask and Z.mask[i, j]:
                ax.add_patch(_hatched(xx - step / 2, yy - step / 2, step))
                ax.text(xx, yy, missing, ha="center", va="center", fontsize=fontsize,
                        color="0.2")
                continue
            v = float(Z[i, j])
            r, g, b, _ = cm(norm(v))
            ink = "k" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "w"
            ax.plot(xx, yy + 0.22 * step, ".", color=ink, ms=2.5)
            txt = fmt.format(v)
            try:
                if float(txt) == 0.0:  # no "-0" for a small negative value
                    txt = fmt.format(0.0)
            except ValueError:
                pass
            ax.text(xx, yy - 0.08 * step, txt, ha="center", va="center",
                    fontsize=fontsize, color=ink)
            if outline is not None and outline(v):
                first = (i, j) == _first(Z, outline)
                ax.add_patch(_frame(xx - 0.45 * step, yy - 0.45 * step, 0.9 * step,
                                    outline_label if first else None))
    if mark is not None:
        from matplotlib.patches import Rectangle

        flagged = df[df[mark].astype(bool)]
        cells = sorted({(float(a), float(b)) for a, b in zip(flagged[x], flagged[y])},
                       key=lambda c: (c[1], c[0]))
        for n, (xx, yy) in enumerate(cells):
            ax.add_patch(Rectangle((xx - 0.42 * step, yy - 0.42 * step), 0.84 * step, 0.84 * step,
                                   fill=False, edgecolor="C3", linestyle="--", linewidth=1.3,
                                   label=mark_label if n == 0 else None))
    ticks = pts[::2] if len(pts) > 8 else pts
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_xlim(edges[0], edges[-1])
    ax.set_ylim(edges[0], edges[-1])
    ax.set_aspect("equal")
    ax.grid(False)
    ax.set_xlabel(r"$\bar\theta_{S1}$ (deg)")
    ax.set_ylabel(r"$\bar\theta_{S2}$ (deg)")
    if title:
        ax.set_title(title)
    return mesh


def _first(Z, pred):
    for i in range(Z.shape[0]):
        for j in range(Z.shape[1]):
            if not np.ma.is_masked(Z[i, j]) and pred(float(Z[i, j])):
                return i, j
    return None


def _frame(x0, y0, size, label):
    from matplotlib.patches import Rectangle

    return Rectangle((x0, y0), size, size, fill=False, edgecolor="k", linewidth=1.6, label=label)


def _hatched(x0, y0, size):
    from matplotlib.patches import Rectangle

    return Rectangle((x0, y0), size, size, facecolor="0.92", edgecolor="0.45", hatch="///",
                     linewidth=0.0)


def savefig(fig, name: str, *, directory=None, dpi: int = 120):
    """Save ``fig`` as ``data/derived/figures/NAME.png``, atomically.

    The PNG carries no timestamp or software metadata, so regenerating an
    unchanged figure leaves the file byte-identical.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    target = (paths.FIGURES if directory is None else directory) / f"{name}.png"
    return write_bytes_atomic(buf.getvalue(), target)


def figure_2_9(fits: list, *, title: str | None = None):
    """Figure 2.9-style plot: each channel's record (dots) and its eq. 2.5 fit (line).

    With the fits' damping trends (``trend=True`` of
    :func:`mmlib.impact.fit_impact_record`) a second column shows each mode's ζ
    per window of the decay against the mode's amplitude at the window's start.

    Parameters
    ----------
    fits : list of mmlib.impact.GaugeFit
        As returned by :func:`mmlib.impact.fit_impact_record`.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt  # optional heavy dependency: only when plotting

    n = len(fits)
    trend = any(getattr(gf, "trend", None) is not None for gf in fits)
    fig, axes = plt.subplots(n, 2 if trend else 1, figsize=(9.6 if trend else 6.4,
                                                             1.9 * n + 0.6),
                             sharex="col", squeeze=False,
                             gridspec_kw=dict(width_ratios=[2, 1]) if trend else None)
    for row, gf in zip(axes, fits):
        ax = row[0]
        f = gf.fit
        sel = gf.t >= f.t_start - 1e-9
        unit = getattr(gf, "unit", "") or "microstrain"
        ax.plot(gf.t, gf.y, ".", ms=2.0, color="0.45", label="data")
        ax.plot(gf.t[sel], f.predict(gf.t[sel]), "-", lw=1.0, color="C0", label="eq. 2.5 fit")
        ax.set_ylabel(f"{gf.gauge} ({'µε' if unit == 'microstrain' else unit})")
        flag = getattr(gf, "flag", "ok")
        ax.set_title(f"{gf.gauge}: " + ", ".join(f"{fh:.3f} Hz" for fh in f.freq_hz)
                     + ", ζ = " + ", ".join(f"{z:.4f}" for z in f.zeta)
                     + f", $r^2$ = {f.r2:.4f}" + ("" if flag == "ok" else f" [{flag}]"),
                     fontsize=9, loc="left")
        if trend:
            ax2 = row[1]
            tr = gf.trend
            if tr is not None:
                for i in range(f.n_modes):
                    ok = np.isfinite(tr.zeta[i])
                    ax2.errorbar(tr.amplitude[i][ok], tr.zeta[i][ok],
                                 yerr=tr.zeta_stderr[i][ok], fmt="o-", ms=3, lw=0.8,
                                 label=f"{f.freq_hz[i]:.3g} Hz: {tr.verdict[i]}")
                ax2.legend(fontsize=6, loc="best")
            ax2.set_ylabel("ζ per window")
    axes[0, 0].legend(loc="upper right", ncol=2, fontsize=8)
    axes[-1, 0].set_xlabel("time after impact (s)")
    if trend:
        unit = getattr(fits[-1], "unit", "") or "microstrain"
        axes[-1, 1].set_xlabel(f"mode amplitude at window start "
                               f"({'µε' if unit == 'microstrain' else unit})")
    rec = fits[0].record if fits else ""
    prov = getattr(fits[0], "provenance", "synthetic") if fits else "synthetic"
    what = "strain gauge data" if all(getattr(g, "unit", "microstrain") == "microstrain"
                                      for g in fits) else "vibration data"
    fig.suptitle(title or f"{rec}: {what} and decaying sinusoid fit (cf. Figure 2.9; "
                          f"{prov} record)",
                 fontsize=10)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------
# Chapter 6 and notebook 08 figures, drawn from the committed tables
# --------------------------------------------------------------------------
#: The long names of the prediction maps (§4.2-4.4), for titles and colour bars.
MAP_NAMES = {"cm": "Coupling Map", "adm": "Accelerative Damping Map", "mim": "Modal Inertia Map"}


def require_columns(df, columns, what: str) -> None:
    """Raise a clear error when a frame lacks a column a figure needs.

    Parameters
    ----------
    df : pandas.DataFrame
    columns : iterable of str
        The columns the figure reads.
    what : str
        The figure (or table) named in the message.

    Raises
    ------
    ValueError
        Naming every missing column and the table the frame should come from.
    """
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"{what}: the frame lacks column(s) {', '.join(missing)} "
                         f"(it needs {', '.join(columns)}; has {', '.join(map(str, df.columns))})")


def records_provenance(kind: str = "deployment", *, root=None) -> str:
    """The provenance of the records a figure is measured on, for its title.

    Reads the ``provenance`` field of every sidecar of ``kind`` (the JSON
    alone, not the samples), so a title says "synthetic" exactly when the
    records are the virtual test bed's.

    Parameters
    ----------
    kind : {"impact", "deployment"}
    root : path, optional
        Records root (default ``data/raw``).

    Returns
    -------
    str
        ``"synthetic"`` or ``"laboratory"`` when every record agrees, else
        ``"synthetic and laboratory"``; ``"no"`` when there is no record.
    """
    import json

    from .data import list_records

    seen = sorted({json.loads(p.read_text(encoding="utf-8")).get("provenance", "unknown")
                   for p in list_records(kind, root=root)})
    return " and ".join(seen) if seen else "no"


def _angles(df):
    return sorted(float(a) for a in df["laura2_deg"].unique())


def _shared_norm(*values, vmin=None):
    import matplotlib.colors as mcolors

    v = np.concatenate([np.asarray(x, float).ravel() for x in values])
    v = v[np.isfinite(v)]
    lo = float(v.min()) if vmin is None else float(vmin)
    return mcolors.Normalize(lo, float(v.max()))


_KAPPA_GRID = ("laura2_deg", "theta_s1_deg", "theta_s2_deg", "method", "kappa_per_s")


def fig_6_4_6_5(kappa, *, provenance: str = "synthetic"):
    """Figures 6.4-6.5: measured κ of P-PED and IM on the 45 deg grid, heat maps.

    One colour scale per LAURA angle, shared by its P-PED and IM panels (the
    thesis's Figures 6.4 and 6.5 are surfaces over the same grid).  Only
    accepted fits (``flag == "ok"``) are drawn; a configuration without one
    is hatched, and a saturated record (column ``saturated``: its decay is a
    torque-limited limit cycle, not the linear κ) is framed.

    Parameters
    ----------
    kappa : pandas.DataFrame
        The ``fig_6_4_6_5`` table (``laura2_deg, theta_s1_deg, theta_s2_deg,
        method, kappa_per_s, flag``).
    provenance : str
        Of the records (:func:`records_provenance`), named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    require_columns(kappa, (*_KAPPA_GRID, "flag"), "fig_6_4_6_5")
    k = kappa[kappa.flag == "ok"]
    angles = _angles(kappa)
    fig, axes = plt.subplots(2, len(angles), figsize=(6 * len(angles), 11.5), squeeze=False,
                             constrained_layout=True)
    for j, a in enumerate(angles):
        at = k[k.laura2_deg == a]
        norm = _shared_norm(at.kappa_per_s, vmin=0.0)
        for i, (meth, label) in enumerate((("pped", "P-PED (Figure 6.4)"),
                                           ("im", "IM (Figure 6.5)"))):
            d = at[at.method == meth]
            sat = int(d.saturated.astype(bool).sum()) if "saturated" in d else 0
            mesh = grid_heatmap(axes[i, j], d, "kappa_per_s", norm=norm, missing="no\ngains",
                                title=f"{label}, θL2 = {a:g}°"
                                      + (f"\n{sat} saturated records framed" if sat else ""),
                                mark="saturated" if sat else None,
                                mark_label="saturated: a torque-limited limit cycle")
            if sat:
                axes[i, j].legend(loc="upper left", bbox_to_anchor=(0, -0.1), fontsize=8)
        fig.colorbar(mesh, ax=axes[:, j], shrink=0.6, label=r"measured $\kappa$ (1/s)")
    fig.suptitle(f"Figures 6.4-6.5: measured κ, {provenance} records of the virtual test bed"
                 if provenance == "synthetic" else
                 f"Figures 6.4-6.5: measured κ ({provenance} records)")
    return fig


def ch6_predicted_im(predicted, measured, *, z: str = "kappa_per_s",
                     provenance: str = "synthetic"):
    """The design model's IM prediction beside the measured Figure 6.5, on one colour scale.

    A 2 x N grid of heat maps (rows: the design model's prediction, the
    records' κ of Figure 6.5; columns: the LAURA angles) sharing one
    normalisation and one colour bar, so a colour is the same κ in every
    panel.  Each title gives the panel's peak beside the thesis's peak of
    Figure 6.5 (§6.2.2, :data:`mmlib.thesis.CH6_IM_KAPPA`).  A prediction
    whose closed loop is unstable (``stable`` False) is hatched like a
    configuration without gains; a saturated record (``saturated``) is framed.

    Parameters
    ----------
    predicted : pandas.DataFrame
        The ``ch6_predicted`` table (``laura2_deg, theta_s1_deg,
        theta_s2_deg, method`` and ``z``; ``stable`` if present).
    measured : pandas.DataFrame
        The ``fig_6_4_6_5`` table (``kappa_per_s``, ``flag``).
    z : {"kappa_per_s", "kappa_fit_per_s"}
        The predicted quantity: the eigenvalue κ of the first-mode pole
        (eq. 4.17-4.18) or the κ fitted to the design model's simulated strain
        energy (as the records are fitted).
    provenance : str
        Of the records, named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from . import thesis

    require_columns(predicted, ("laura2_deg", "theta_s1_deg", "theta_s2_deg", "method", z),
                    "ch6_predicted_im (ch6_predicted)")
    require_columns(measured, (*_KAPPA_GRID, "flag"), "ch6_predicted_im (fig_6_4_6_5)")
    pred = predicted[predicted.method == "im"]
    unstable = int((~pred["stable"].astype(bool)).sum()) if "stable" in pred else 0
    if unstable:
        pred = pred[pred["stable"].astype(bool)]
    meas = measured[(measured.method == "im") & (measured.flag == "ok")]
    angles = _angles(pred)
    norm = _shared_norm(pred[z], meas.kappa_per_s, vmin=0.0)
    fig, axes = plt.subplots(2, len(angles), figsize=(5.6 * len(angles) + 1.2, 11),
                             squeeze=False, constrained_layout=True)
    what = dict(kappa_per_s="eigenvalue κ", kappa_fit_per_s="κ fitted to the simulated decay")[z] \
        if z in ("kappa_per_s", "kappa_fit_per_s") else z
    for j, a in enumerate(angles):
        ref = thesis.CH6_IM_KAPPA.get(a, (np.nan, np.nan))[0]
        for i, (d, col, label) in enumerate(((pred[pred.laura2_deg == a], z,
                                              f"design model ({what})"),
                                             (meas[meas.laura2_deg == a], "kappa_per_s",
                                              f"measured, {provenance} records (Figure 6.5)"))):
            sat = i == 1 and "saturated" in d and bool(d.saturated.astype(bool).any())
            mesh = grid_heatmap(axes[i, j], d, col, norm=norm,
                                missing="no gains\nor unstable" if (i == 0 and unstable)
                                else "no\ngains", mark="saturated" if sat else None,
                                mark_label="saturated: a torque-limited limit cycle",
                                title=f"IM {label}, θL2 = {a:g}°\npeak {d[col].max():.2f} 1/s "
                                      f"(thesis Figure 6.5: {ref:.2f} 1/s)")
            if sat:
                axes[i, j].legend(loc="upper left", bbox_to_anchor=(0, -0.1), fontsize=8)
    fig.colorbar(mesh, ax=axes, shrink=0.5, label=r"IM $\kappa$ (1/s), one scale for all panels")
    fig.suptitle("Impedance Matching: the design model's prediction beside the measured κ of "
                 "Figure 6.5")
    return fig


def fig_6_7_to_6_9(maps, *, cmap: str = "viridis"):
    """Figures 6.7-6.9: the normalised CM, ADM and MIM of LAURA-SARA as surfaces.

    Surfaces over the 15 deg grid like the thesis's (§6.3.1), one column per
    map and one row per LAURA angle.  The z axis is the map divided by its
    maximum over the grid at that LAURA angle (:mod:`mmlib.maps` normalises
    to one), so every panel shares one colour scale and one colour bar.

    Parameters
    ----------
    maps : pandas.DataFrame
        The ``fig_6_7_to_6_9`` table (``laura2_deg, theta_s1_deg,
        theta_s2_deg, map, value``).
    cmap : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.cm as mcm
    import matplotlib.pyplot as plt

    require_columns(maps, ("laura2_deg", "theta_s1_deg", "theta_s2_deg", "map", "value"),
                    "fig_6_7_to_6_9")
    angles = _angles(maps)
    kinds = [m for m in ("cm", "adm", "mim") if m in set(maps["map"])]
    norm = _shared_norm(maps.value, vmin=0.0)
    fig = plt.figure(figsize=(5.2 * len(kinds) + 1.0, 4.6 * len(angles)))
    for i, mp in enumerate(kinds):
        for j, a in enumerate(angles):
            ax = fig.add_subplot(len(angles), len(kinds), len(kinds) * j + i + 1, projection="3d")
            X, Y, Z = grid_to_matrix(maps[(maps["map"] == mp) & (maps.laura2_deg == a)],
                                     "theta_s1_deg", "theta_s2_deg", "value", periodic=True)
            plot_surface(ax, X, Y, Z, cmap=cmap, norm=norm, zlabel=f"{mp.upper()} / its maximum",
                         title=f"Figure 6.{7 + ('cm', 'adm', 'mim').index(mp)}: "
                               f"{MAP_NAMES[mp]}, θL2 = {a:g}°")
            ax.set_zlim(norm.vmin, norm.vmax)
    fig.subplots_adjust(left=0.02, right=0.9, bottom=0.04, top=0.92, wspace=0.12, hspace=0.18)
    cax = fig.add_axes([0.93, 0.25, 0.012, 0.5])
    fig.colorbar(mcm.ScalarMappable(norm=norm, cmap=cmap), cax=cax,
                 label="map value / its maximum over the grid")
    fig.suptitle("Figures 6.7-6.9: normalised prediction maps of LAURA-SARA (design model, "
                 "15° grid)")
    return fig


def ch6_saturation(kappa, *, share_limit: float | None = None, provenance: str = "synthetic"):
    """Measured κ against the share of samples with a SARA torque at its limit.

    Two panels sharing the κ axis: the records with no sample at a limit
    (share exactly 0; the IM records are all there) as a strip per method and
    LAURA angle, spread sideways in κ order so every point shows; and the
    records with some samples at a limit on a share axis, with the share
    above which a record is flagged ``saturated``.

    Parameters
    ----------
    kappa : pandas.DataFrame
        The ``fig_6_4_6_5`` table (``laura2_deg, method, kappa_per_s,
        sat_after_share``).
    share_limit : float, optional
        The ``saturated`` threshold (default
        :data:`mmlib.experiment.SATURATED_SHARE`).
    provenance : str
        Of the records, named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    require_columns(kappa, ("laura2_deg", "method", "kappa_per_s", "sat_after_share"),
                    "ch6_saturation (fig_6_4_6_5)")
    if share_limit is None:
        from .experiment import SATURATED_SHARE as share_limit
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(10, 4.4), sharey=True,
                                 gridspec_kw=dict(width_ratios=[1.3, 2.0]), constrained_layout=True)
    groups = [((m, a), s) for (m, a), s in kappa.groupby(["method", "laura2_deg"])]
    groups.sort(key=lambda g: (g[0][0] != "im", g[0][1]))
    markers = {"im": "o", "pped": "s"}
    names = {"im": "IM", "pped": "P-PED"}
    ticks = []
    for n, ((m, a), s) in enumerate(groups):
        c = f"C{n}"
        lab = f"{names.get(m, m)}, θL2 = {a:g}°"
        zero = s[s.sat_after_share <= 0].sort_values("kappa_per_s")
        if len(zero):
            x = n + 0.32 * (((np.arange(len(zero)) * 0.618034) % 1.0) - 0.5)
            a0.scatter(x, zero.kappa_per_s, s=14, marker=markers.get(m, "o"), color=c,
                       alpha=0.85, label=f"{lab} ({len(zero)})")
        ticks.append(f"{names.get(m, m)}\n{a:g}°")
        some = s[s.sat_after_share > 0]
        if len(some):
            a1.scatter(some.sat_after_share, some.kappa_per_s, s=16, marker=markers.get(m, "o"),
                       color=c, alpha=0.85, label=f"{lab} ({len(some)})")
    a0.set_xticks(range(len(groups)), ticks)
    a0.set_xlim(-0.6, len(groups) - 0.4)
    a0.set_title("no sample at a torque limit (share 0)", fontsize=10)
    a0.set_ylabel(r"measured $\kappa$ (1/s)")
    a0.legend(fontsize=7, loc="upper right", title="records", title_fontsize=7)
    a1.axvline(share_limit, color="k", ls="--", lw=0.9,
               label=f"flagged saturated above {100 * share_limit:g} %")
    a1.set_xlim(0, 1.02)
    a1.set_xlabel("share of samples after the switch with a SARA torque at its limit")
    a1.set_title("some samples at a torque limit", fontsize=10)
    a1.legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Saturated decays are P-PED limit cycles at the structural damping "
                 f"({provenance} records)")
    return fig


def pped_other_experiments(other, *, provenance: str = "synthetic"):
    """§6.2.1's other P-PED experiments beside the diagonal P-PED grid.

    One panel per LAURA angle for the records on the grid (full matrices,
    gains without decoupling) against the grid record at the same
    configuration, with the line of equal κ; and a panel of their own for the
    special configurations (off the grid, so with no grid record to pair
    with): their κ beside the mean κ of the grid's diagonal P-PED at that
    angle.  Open markers: the record's fit was not accepted, or it (or its
    grid partner) is saturated; the claims use only the others.

    Parameters
    ----------
    other : pandas.DataFrame
        The ``pped_other_experiments`` table.
    provenance : str
        Of the records, named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    require_columns(other, ("series", "laura2_deg", "theta_s1_deg", "theta_s2_deg",
                            "kappa_per_s", "flag", "saturated", "kappa_grid_per_s",
                            "saturated_grid", "grid_mean_kappa_per_s"),
                    "pped_other_experiments")
    angles = _angles(other)
    fig, axs = plt.subplots(1, len(angles) + 1, figsize=(4.6 * len(angles) + 4.2, 4.6),
                            sharey=True, constrained_layout=True,
                            gridspec_kw=dict(width_ratios=[1.0] * len(angles) + [0.85]))
    bad = (other.flag != "ok") | other.saturated.astype(bool) | \
        other.saturated_grid.fillna(False).astype(bool)
    top = float(np.nanmax(other[["kappa_per_s", "kappa_grid_per_s"]].to_numpy(float))) * 1.05
    styles = {"full": ("o", "C0", "full matrices"), "undecoupled": ("s", "C1", "without decoupling")}
    for ax, a in zip(axs, angles):
        for series, (mk, c, lab) in styles.items():
            sel = (other.series == series) & (other.laura2_deg == a)
            for flagged in (False, True):
                s = other[sel & (bad == flagged)]
                if len(s):
                    ax.scatter(s.kappa_grid_per_s, s.kappa_per_s, marker=mk, s=18,
                               color=c if not flagged else "none", edgecolors=c,
                               label=f"{lab}" + (", open: it or its grid record saturated, "
                                                 "or fit rejected" if flagged else ""))
        ax.plot([0, top], [0, top], "k:", lw=0.8, label="equal κ")
        ax.set_xlim(0, top)
        ax.set_title(rf"full / undecoupled, $\theta_{{L2}}$ = {a:g}°", fontsize=10)
        ax.set_xlabel(r"diagonal P-PED grid record, same configuration: $\kappa$ (1/s)")
    axs[0].set_ylabel(r"$\kappa$ of the other experiment (1/s)")
    axs[0].legend(fontsize=7, loc="upper left")
    sx = axs[-1]
    pos, labels, x0 = [], [], 0.0
    for n, a in enumerate(angles):
        s = other[(other.series == "special") & (other.laura2_deg == a)].sort_values(
            ["theta_s1_deg", "theta_s2_deg"])
        if not len(s):
            continue
        x = x0 + np.arange(len(s), dtype=float)
        ok = ~bad.loc[s.index].to_numpy()
        c = f"C{2 + n}"
        sx.scatter(x[ok], s.kappa_per_s[ok], marker="*", s=90, color=c,
                   label=f"special, θL2 = {a:g}°")
        if (~ok).any():
            sx.scatter(x[~ok], s.kappa_per_s[~ok], marker="*", s=90, color="none", edgecolors=c)
        g = float(s.grid_mean_kappa_per_s.iloc[0])
        sx.plot([x[0] - 0.4, x[-1] + 0.4], [g, g], "-", color=c, lw=1.5,
                label=f"mean of the diagonal P-PED grid, {a:g}°")
        pos += list(x)
        labels += [f"({r.theta_s1_deg:g}, {r.theta_s2_deg:g})" for r in s.itertuples()]
        x0 = x[-1] + 1.6
    sx.set_xticks(pos, labels, rotation=60, fontsize=7)
    sx.set_xlim(min(pos, default=0) - 0.8, max(pos, default=0) + 0.8)
    sx.set_xlabel(r"special configuration ($\bar\theta_{S1}$, $\bar\theta_{S2}$) (deg)")
    sx.set_title("special configurations (off the grid)", fontsize=10)
    sx.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"§6.2.1: the other P-PED experiments beside the diagonal P-PED grid "
                 f"({provenance} records)")
    return fig


#: Readable names of the loss-budget items (:data:`mmlib.testbed.diagnostics.BUDGET_ITEMS`).
BUDGET_LABELS = {"couplers": "coupler compliance", "sara_mass_corrections": "SARA mass corrections",
                 "lock_compliance": "SARA lock compliance", "structural_damping": "structural damping",
                 "joint_friction": "joint friction", "air_bearing_drag": "air-bearing drag",
                 "eight_elements": "eight beam elements per link", "discrete_loop":
                 "discrete control loop"}


def testbed_loss_budget(budget, *, method: str = "im", source: str = "poles"):
    """The test bed's loss budget: the IM peak κ with each addition switched off or on alone.

    Two panels of horizontal bars, one bar per LAURA angle and item: switched
    off alone from the calibrated test bed, and switched on alone over the
    design model; dotted lines mark the reference of each panel (the
    calibrated test bed, the design model) and dashed lines the thesis's
    measured peaks of Figure 6.5 (§6.2.2, :data:`mmlib.thesis.CH6_IM_KAPPA`),
    each in its angle's colour.  Item names are written as words; the legend
    sits below the panels.

    Parameters
    ----------
    budget : pandas.DataFrame
        The ``testbed_loss_budget`` table (``item, switched, laura2_deg,
        method, peak_kappa_per_s, source``).
    method : {"im", "pped"}
    source : {"poles", "records"}
        Which rows: κ of the continuous truth's first-mode pole, or of the
        simulated records.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from . import thesis

    require_columns(budget, ("item", "switched", "laura2_deg", "method", "peak_kappa_per_s",
                             "source"), "testbed_loss_budget")
    b = budget[(budget.method == method) & (budget.source == source)]
    if b.empty:
        raise ValueError(f"testbed_loss_budget: no rows with method {method!r} and source "
                         f"{source!r}")
    t = b.pivot_table(index="item", columns=["switched", "laura2_deg"], values="peak_kappa_per_s")
    angles = _angles(b)
    colours = {a: f"C{i}" for i, a in enumerate(angles)}
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), sharey=True)
    meth = {"im": "IM", "pped": "P-PED"}.get(method, method)
    h = 0.8 / len(angles)
    items = [i for i in t.index if i != "none"]
    items = sorted(items, key=lambda i: -float(np.nanmean(t.loc[i, "off"]))) if "off" in t else items
    y = np.arange(len(items))
    for ax, sw, ttl in zip(axes, ("off", "on"), ("switched off alone (from the calibrated test bed)",
                                                 "switched on alone (over the design model)")):
        if sw not in t:
            ax.set_visible(False)
            continue
        for n, a in enumerate(angles):
            ax.barh(y + h * (n - (len(angles) - 1) / 2), t.loc[items, (sw, a)], height=h,
                    color=colours[a])
            if "none" in t.index:
                ax.axvline(t.loc["none", (sw, a)], color=colours[a], ls=":", lw=1.6, zorder=4)
            if method == "im" and a in thesis.CH6_IM_KAPPA:
                ax.axvline(thesis.CH6_IM_KAPPA[a][0], color=colours[a], ls="--", lw=1.4,
                           zorder=4, gid=f"thesis_peak_{a:g}")
        ax.set_yticks(y, [BUDGET_LABELS.get(i, i.replace("_", " ")) for i in items])
        ax.set_xlabel(f"{meth} peak κ over the grid (1/s), "
                      + ("first-mode pole" if source == "poles" else f"{source}"))
        ax.set_title(ttl, fontsize=10)
        ax.set_xlim(0, None)
    axes[0].invert_yaxis()  # the largest loss on top
    handles = [Patch(color=colours[a], label=f"θL2 = {a:g}°") for a in angles]
    handles += [Line2D([], [], color="0.3", ls=":", lw=1.4,
                       label="reference of the panel (calibrated test bed / design model)")]
    if method == "im":
        handles += [Line2D([], [], color="0.3", ls="--", lw=1.4,
                           label="thesis, measured peak of Figure 6.5: "
                                 + ", ".join(f"{thesis.CH6_IM_KAPPA[a][0]:.2f} 1/s at {a:g}°"
                                             for a in angles if a in thesis.CH6_IM_KAPPA))]
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(f"Loss budget of the test bed's {meth} κ (first-mode pole of the continuous "
                 "truth)" if source == "poles" else f"Loss budget of the test bed's {meth} κ "
                 f"({source})")
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def zeta_sweep(best, *, im_zeta: float):
    """Notebook 08: mean κ against the IM damping ratio, per system.

    Parameters
    ----------
    best : pandas.DataFrame
        ``system, zeta, mean_kappa_per_s`` (:func:`mmlib.results.beyond.best_zeta`
        of the ``zeta_sweep`` table).
    im_zeta : float
        The thesis's ζ (§5.1.2, :data:`mmlib.recipes.IM_ZETA`), marked.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    require_columns(best, ("system", "zeta", "mean_kappa_per_s"), "zeta_sweep")
    mean = best.pivot(index="system", columns="zeta", values="mean_kappa_per_s")
    fig, ax = plt.subplots(figsize=(6.4, 3.8), constrained_layout=True)
    for s, row in mean.iterrows():
        ax.plot(row.index, row / row.max(), "o-", label=s)
    ax.axvline(im_zeta, color="0.6", lw=0.8, ls="--", label=f"thesis ζ = {im_zeta:g}")
    ax.set_xlabel("IM damping ratio ζ")
    ax.set_ylabel("mean κ over the grid / its best")
    ax.set_xscale("log")
    ax.legend(fontsize=8, ncol=2)
    ax.set_title("IM damping ratio sweep (design models, eigenvalue κ)")
    return fig


def _config_map(ax, pv, norm, cmap):
    m = ax.pcolormesh(pv.columns.to_numpy(float), pv.index.to_numpy(float), pv.to_numpy(float),
                      shading="nearest", cmap=cmap, norm=norm)
    ticks = [t for t in (-180, -90, 0, 90, 180)
             if pv.columns.min() - 1e-9 <= t <= pv.columns.max() + 1e-9]
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_xlabel(r"$\bar\theta_{S1}$ (deg)")
    ax.set_aspect("equal")
    ax.grid(False)
    return m


def retuning_maps(rt, *, system: str = "OLS"):
    """Notebook 08: κ with IM as designed and at its oracle tuning scale, one colour scale.

    The oracle is the best tuning scale per configuration (:func:`mmlib.tuning.im_best_scale`).

    Parameters
    ----------
    rt : pandas.DataFrame
        The ``im_retuning`` table (``system, theta_s1_deg, theta_s2_deg,
        kappa_fixed_per_s, kappa_oracle_scale_per_s``).
    system : str
        A system with a (θ̄_S1, θ̄_S2) grid (``"OLS"``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    cols = ("kappa_fixed_per_s", "kappa_oracle_scale_per_s")
    require_columns(rt, ("system", "theta_s1_deg", "theta_s2_deg", *cols), "im_retuning")
    o = rt[rt.system == system]
    if o.empty:
        raise ValueError(f"im_retuning: no rows of system {system!r}")
    norm = _shared_norm(o[cols[0]], o[cols[1]], vmin=0.0)
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2), sharey=True, constrained_layout=True)
    for ax, col, lab in zip(axes, cols, ("IM as designed", "IM at the oracle tuning scale")):
        m = _config_map(ax, o.pivot(index="theta_s2_deg", columns="theta_s1_deg", values=col),
                        norm, "viridis")
        ax.set_title(lab, fontsize=10)
    axes[0].set_ylabel(r"$\bar\theta_{S2}$ (deg)")
    fig.colorbar(m, ax=axes, shrink=0.85, label="eigenvalue κ (1/s), one scale")
    fig.suptitle(f"{system}: IM retuned by one scale of its tuned frequencies (design model)",
                 fontsize=10)
    return fig


def bound_fraction_map(b, *, system: str = "OLS"):
    """Notebook 08: IM's κ as a fraction of the decentralised-PD bound over the grid.

    Parameters
    ----------
    b : pandas.DataFrame
        The ``damping_bound`` table (``system, theta_s1_deg, theta_s2_deg,
        im_fraction``).
    system : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    require_columns(b, ("system", "theta_s1_deg", "theta_s2_deg", "im_fraction"), "damping_bound")
    o = b[b.system == system]
    if o.empty:
        raise ValueError(f"damping_bound: no rows of system {system!r}")
    pv = o.pivot(index="theta_s2_deg", columns="theta_s1_deg", values="im_fraction")
    fig, ax = plt.subplots(figsize=(5.4, 4.4), constrained_layout=True)
    m = _config_map(ax, pv, mcolors.Normalize(0.0, float(np.nanmax(pv.to_numpy(float)))), "magma")
    fig.colorbar(m, ax=ax, label="IM κ / bound κ (eigenvalue κ)")
    ax.set_ylabel(r"$\bar\theta_{S2}$ (deg)")
    ax.set_title(f"{system}: IM as a fraction of the decentralised-PD bound", fontsize=10)
    return fig


def calibration_family(band, *, tolerance: float | None = None):
    """Notebook T: Table 2.5 rms residual against the IM peak κ of each calibration (issue 25).

    One panel per LAURA angle, one point per member of the ``calibration_band`` table:
    filled where every fitted quantity lies in its plausible range, hollow where not,
    coloured by family (the members of ``calibrate.ALTERNATIVES`` and the wider ones), the
    adopted calibration starred; each point numbered, the key below.  Dashed lines are the
    thesis's measured IM peaks of Figure 6.5 (§6.2.2, :data:`mmlib.thesis.CH6_IM_KAPPA`),
    shaded by ``tolerance`` (relative) when given.

    Parameters
    ----------
    band : pandas.DataFrame
        The ``calibration_band`` table (``calibration, adopted, family, plausible,
        table_2_5_rms_pct, im_peak_m15_per_s, im_peak_60_per_s``).
    tolerance : float, optional
        Relative uncertainty of the thesis's peaks to shade.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import textwrap

    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullFormatter

    from . import thesis

    require_columns(band, ("calibration", "adopted", "family", "plausible", "table_2_5_rms_pct",
                           "im_peak_m15_per_s", "im_peak_60_per_s"), "calibration_band")
    if band.empty:
        raise ValueError("calibration_band: no rows")
    fams = list(dict.fromkeys(band.family))
    colours = {f: f"C{i}" for i, f in enumerate(fams)}
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.6), sharey=True)
    x = band.table_2_5_rms_pct.to_numpy(float)
    for ax, (a, tag) in zip(axes, ((-15.0, "m15"), (60.0, "60"))):
        y = band[f"im_peak_{tag}_per_s"].to_numpy(float)
        lab = thesis.CH6_IM_KAPPA[a][0]
        if tolerance is not None:
            ax.axhspan(lab * (1 - tolerance), lab * (1 + tolerance), color="0.9", zorder=0)
        ax.axhline(lab, color="0.3", ls="--", lw=1.3, gid=f"thesis_peak_{a:g}")
        for n, (xi, yi, fam, ok, ad) in enumerate(zip(x, y, band.family, band.plausible,
                                                      band.adopted)):
            c = colours[fam]
            ax.plot(xi, yi, "*" if ad else "o", ms=13 if ad else 7, mec=c,
                    mfc=c if bool(ok) else "none", mew=1.4, zorder=3)
            ax.annotate(str(n + 1), (xi, yi), xytext=(4, 3), textcoords="offset points",
                        fontsize=7)
        ax.set_xscale("log")
        ax.set_xticks([0.5, 1, 2, 5], ["0.5", "1", "2", "5"])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("Table 2.5 rms residual (%)")
        ax.set_title(f"θL2 = {a:g}°: thesis peak {lab:.2f} 1/s", fontsize=10)
    axes[0].set_ylabel("IM peak κ, continuous truth poles (1/s)")
    handles = [Line2D([], [], marker="o", ls="", color=colours[f], label=f"family: {f}")
               for f in fams]
    handles += [Line2D([], [], marker="o", ls="", mec="0.3", mfc="0.3",
                       label="every fitted value plausible"),
                Line2D([], [], marker="o", ls="", mec="0.3", mfc="none",
                       label="some fitted value outside its plausible range"),
                Line2D([], [], marker="*", ms=12, ls="", color="0.3", label="adopted"),
                Line2D([], [], color="0.3", ls="--",
                       label="thesis, measured IM peak (Figure 6.5)"
                       + ("" if tolerance is None else f", ±{tolerance:.0%} shaded"))]
    fig.legend(handles=handles, loc="lower left", ncol=3, fontsize=8, frameon=False,
               bbox_to_anchor=(0.01, 0.15))
    key = "; ".join(f"{n + 1} {c}" for n, c in enumerate(band.calibration))
    fig.text(0.01, 0.145, "\n".join(textwrap.wrap(key, 170)), fontsize=7, va="top")
    fig.suptitle("Calibration family: Table 2.5 fit against the Chapter 6 IM peak it implies",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.27, 1, 1))
    return fig


__all__.append("calibration_family")
