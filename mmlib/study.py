"""The Chapter 5 study of a described manipulator: what the thesis did for OLS, for your arm.

:func:`study` runs, on a manipulator read from a description file
(:mod:`mmlib.manipulator`), the study of thesis Chapter 5 -- the same code as
the OLS study of the compendium (:func:`mmlib.performance.grid_study`, of
which :func:`mmlib.performance.ols_study` is the OLS case):

* per configuration of the micro joint grid (:mod:`mmlib.grids`'s
  convention) and per gain method (:func:`mmlib.advise.design_gains`: IM,
  P-PED, and behind an axially rigid link P-PED_A / P-PED_B by name), three
  κ readings, each named:

  - ``kappa_per_s``: the first-mode pole, ``2 sigma`` of the closed-loop pole
    carrying the locked first mode (eq. 4.17-4.18,
    :func:`mmlib.kappa.kappa_from_poles`) -- the κ of Figures 5.8-5.10;
  - ``kappa_slowest_per_s``: the slowest strain-carrying pole (the damping
    a pole other than the first mode may leave);
  - ``kappa_fit_per_s``: the time-history κ, the strain-energy decay fitted
    to the simulated release from the base deflection ``q_b0`` (``1 cm``
    along the base's transverse coordinate, §5.1.2; eq. 4.18 and the
    window of :class:`mmlib.performance.FitWindow`), with its standard
    error and r²;

  and for IM the change of the dominant frequency and mode shape under the
  IM compliance (Figures 5.11, 5.16);
* the release metrics of the same simulated release (:data:`RELEASE_METRICS`,
  :func:`mmlib.simulate.release_metrics`): peak joint torque, excursion and
  rate, the budget a comparison of methods must state (§1.3, §3.4.1);
* the three prediction maps CM, ADM and MIM on the same grid (§4.1-4.3,
  Figures 5.13-5.15), normalised to a maximum of one;
* the r² of each map against each method's κ surface (Figure 5.12), against
  the first-mode pole κ (as the thesis) and against the time-history κ;
* each map's pick with its regret (the best κ on the grid minus κ at the
  pick) and each method's κ-best configurations (:func:`mmlib.advise.rank_picks`).

Configurations the method cannot trust are flagged per row (``flag``:
:data:`mmlib.performance.FLAGS`), never silently used: they take part in no
best, pick or r².

``python -m mmlib study FILE`` prints the report and writes the tidy CSVs
(:func:`write`).

References
----------
Van Vliet (1997), Chapter 5 (§5.1.2 release, §5.1.3 r², §5.2 OLS),
§3.3-3.4 (gains), §4.1-4.4 (maps, κ).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from . import advise, kappa, maps, performance
from .io import ensure_writable_dir, write_csv_atomic
from .manipulator import Description
from .stats import r2

__all__ = ["Study", "MAPS", "KAPPA_READINGS", "RELEASE_METRICS", "study", "release_deflection", "report",
           "summary", "write"]

#: The prediction maps (§4.1-4.3).
MAPS = ("cm", "adm", "mim")
#: The κ readings of every row, by column: what each one is (the named readings of
#: :data:`mmlib.kappa.READINGS` that :data:`mmlib.performance.KAPPA_COLUMNS` puts in
#: each column; the time history over the window of :class:`mmlib.performance.FitWindow`).
KAPPA_READINGS = {col: kappa.READINGS[name]
                  for col, name in performance.KAPPA_COLUMNS.items()}
#: The release metrics of every row with a simulated release, by column.
RELEASE_METRICS = {
    "peak_torque_Nm": "largest |P q_r + D q_r'| of any joint over the release",
    "peak_excursion_rad": "largest |q_r| of any joint (rad) over the release",
    "peak_rate_rad_per_s": "largest |q_r'| of any joint (rad/s) over the release",
}
#: Base deflection at release: 1 cm along the base's transverse coordinate (§5.1.2).
DEFLECTION_M = 0.01


@dataclass
class Study:
    """What :func:`study` found (tidy tables; angles in degrees, κ in 1/s).

    Attributes
    ----------
    description : Description
    methods : tuple of str
    grid_joints : list of str
        Gridded micro joints (column ``<name>_deg``).
    base : list of str
        Base coordinates deflected at release, with ``q_b0``.
    q_b0 : tuple of float
    kappa : DataFrame
        Per configuration and method: the angles, ``method, matrices, flag,
        stable`` and the κ readings of :data:`KAPPA_READINGS` with
        ``kappa_fit_stderr_per_s, fit_r2, fit_t_start_s``, the release metrics
        of :data:`RELEASE_METRICS` over ``[0, release_t_end_s]`` (NaN without
        a simulated release); IM rows also ``freq_change`` (fraction) and
        ``mode_shape_error``.
    maps : DataFrame
        Tidy: the angles, ``map, value`` (normalised to a maximum of one).
    r2 : DataFrame
        ``map, method, r2_pole, r2_fit, n_configurations``.
    picks, best : DataFrame
        :func:`mmlib.advise.rank_picks` on the first-mode pole κ.
    warnings : list of str
    """

    description: Description
    methods: tuple
    grid_joints: list
    base: list
    q_b0: tuple
    kappa: pd.DataFrame
    maps: pd.DataFrame
    r2: pd.DataFrame
    picks: pd.DataFrame
    best: pd.DataFrame
    warnings: list = field(default_factory=list)

    @property
    def angle_columns(self) -> list[str]:
        return [f"{n}_deg" for n in self.grid_joints]


def release_deflection(desc: Description) -> tuple[list[str], tuple]:
    """Base coordinates and their initial values for the release (§5.1.2).

    ``1 cm`` along ``y`` of the micro base (transverse to an axially rigid
    link; the global ``y`` otherwise), every other base coordinate zero: the
    OLS and VS deflection ``q_b0 = [1 cm, 0]`` of the thesis.
    """
    base = list(desc.base_coordinates)
    y = f"y_{desc.base.name}"
    return base, tuple(DEFLECTION_M if q == y else 0.0 for q in base)


def study(desc: Description, *, methods: Sequence[str] | None = None, step_deg: float = 15.0,
          axes: Mapping[str, Sequence[float]] | None = None,
          window: performance.FitWindow = performance.DEFAULT_WINDOW,
          time_history: bool = True, top: int = 3, progress=None) -> Study:
    """The Chapter 5 study over the micro joint grid of a described manipulator.

    Parameters
    ----------
    desc : Description
        From :func:`mmlib.manipulator.load` (macro configuration: the file's,
        see :meth:`Description.with_macro`).
    methods : sequence of str, optional
        Names of the gain-method registry (:mod:`mmlib.gainmethods`); default the
        file's ``[design] methods``.  On ``mmlib/manipulators/ols.toml``, ``("pped_a", "pped_b",
        "im")`` are the three methods of Figures 5.8-5.10.
    step_deg : float
        Grid step of the joints with a range (:func:`mmlib.grids.span`).
    axes : mapping, optional
        Explicit grid angles per gridded joint name, instead of ``step_deg``.
    window : FitWindow
        Sampling and fit window of the time-history κ.
    time_history : bool
        Also simulate and fit each release (``kappa_fit_*`` NaN otherwise).
    top : int
        κ-best configurations kept per method.
    progress : file-like or False, optional
        Progress lines (default the terminal).

    Returns
    -------
    Study
    """
    methods = advise.check_methods(desc, desc.design.methods if methods is None else methods)
    names, configs = advise.grid_configurations(desc, step_deg, axes)
    cols = [f"{n}_deg" for n in names]
    rows = [{f"{n}_deg": c[n] for n in names} for c in configs]

    fixed = advise.fixed_quantities(desc, pped=any(m != "im" for m in methods))
    d = desc.design
    matrices = {"im": d.im_matrices}
    built: dict = {}

    def models(row):  # built once per configuration: the gains and the maps use them
        key = tuple(row[c] for c in cols)
        if key not in built:
            c = {n: row[f"{n}_deg"] for n in names}
            built[key] = (desc.model(c), desc.model(c, micro="locked"))
        return built[key]

    def design(row, meth):
        full, locked = models(row)
        extra = dict(matrices=matrices.get(meth, d.pped_matrices))
        try:
            gs = advise.design_gains(desc, meth, {n: row[f"{n}_deg"] for n in names},
                                     full=full, locked=locked, fixed=fixed)
        except ValueError:  # eq. 3.37 without a real solution: a flag, not a result
            return None, dict(extra, flag="im_no_real_gains")
        return gs, extra

    base, q_b0 = release_deflection(desc)
    kt = performance.grid_study(rows, design, methods, base, window=window, q_b0=q_b0,
                                time_history=time_history, flags=True, metrics=True,
                                label=f"study {desc.name}", progress=progress)
    for c in ("kappa_per_s", "kappa_slowest_per_s", "kappa_fit_per_s",
              "kappa_fit_stderr_per_s", "fit_r2", "fit_t_start_s", *RELEASE_METRICS,
              "release_t_end_s"):
        if c not in kt:
            kt[c] = np.nan
    kt["stable"] = kt["stable"].astype(bool)
    bad = kt.flag != "ok"
    kt.loc[bad, ["kappa_per_s", "kappa_slowest_per_s", "kappa_fit_per_s",
                 "kappa_fit_stderr_per_s", "fit_r2", *RELEASE_METRICS]] = np.nan
    lead = cols + ["method", "matrices", "flag", "stable"] + list(KAPPA_READINGS)
    kt = kt[lead + [c for c in kt.columns if c not in lead]]

    wide = pd.DataFrame([dict(r, **advise.configuration_maps(desc, models(r)[0])) for r in rows])
    for m in MAPS:
        wide[m] = maps.normalise(wide[m].to_numpy())
    picks, best = advise.rank_picks(kt, wide, cols, methods, top)
    tidy = wide.melt(id_vars=cols, value_vars=list(MAPS), var_name="map")
    return Study(desc, methods, names, base, q_b0, kt, tidy, _r2(kt, tidy, cols, methods),
                 picks, best, warnings=advise.description_warnings(desc))


def _r2(kt: pd.DataFrame, tidy: pd.DataFrame, cols, methods) -> pd.DataFrame:
    """r² of each map against each method's κ over the configurations flagged ``ok``."""
    rows = []
    for meth in methods:
        km = kt[(kt.method == meth) & (kt.flag == "ok")]
        for mp in MAPS:
            j = km.merge(tidy[tidy["map"] == mp], on=cols)
            row = dict(map=mp, method=meth, n_configurations=len(j))
            for col, name in (("kappa_per_s", "r2_pole"), ("kappa_fit_per_s", "r2_fit")):
                ok = np.isfinite(j[col]) & np.isfinite(j["value"])
                try:
                    row[name] = r2(j.loc[ok, "value"], j.loc[ok, col])
                except ValueError:  # fewer than three points, or a constant surface
                    row[name] = np.nan
            rows.append(row)
    return pd.DataFrame(rows, columns=["map", "method", "r2_pole", "r2_fit", "n_configurations"])


# --------------------------------------------------------------------------
# outputs
# --------------------------------------------------------------------------
_num = advise.json_number


def summary(st: Study) -> dict:
    """The report's facts as plain data (the ``--json`` output)."""
    cols = st.angle_columns
    out = dict(manipulator=st.description.name, file=str(st.description.file),
               methods=list(st.methods),
               grid={n: [float(a) for a in sorted(st.kappa[f"{n}_deg"].unique())]
                     for n in st.grid_joints},
               configurations=int(len(st.kappa) // max(len(st.methods), 1)),
               release=dict(zip(st.base, st.q_b0)),
               kappa_readings=KAPPA_READINGS, release_metrics=RELEASE_METRICS,
               warnings=list(st.warnings))
    per = {}
    for meth in st.methods:
        k = st.kappa[st.kappa.method == meth]
        ok = k[k.flag == "ok"]
        entry = dict(flags={f: int((k.flag == f).sum()) for f in performance.FLAGS})
        for c in KAPPA_READINGS:
            v = ok[c].dropna()
            entry[c] = (None if v.empty else
                        dict(mean=_num(v.mean()), min=_num(v.min()), max=_num(v.max()),
                             n=int(len(v))))
        entry["release"] = {}
        for c in RELEASE_METRICS:
            v = ok[c].dropna()
            entry["release"][c] = (None if v.empty else
                                   dict(median=_num(v.median()), max=_num(v.max()), n=int(len(v))))
        b = st.best[st.best.method == meth] if len(st.best) else st.best
        entry["best"] = [dict({c: float(r[c]) for c in cols}, kappa_per_s=_num(r.kappa_per_s))
                         for _, r in b.iterrows()]
        per[meth] = entry
    out["kappa"] = per
    out["r2"] = [dict(map=r["map"], method=r["method"], r2_pole=_num(r.r2_pole),
                      r2_fit=_num(r.r2_fit), n_configurations=int(r.n_configurations))
                 for _, r in st.r2.iterrows()]
    out["picks"] = [dict({c: float(r[c]) for c in cols}, map=r["map"], method=r["method"],
                         kappa_per_s=_num(r.kappa_per_s), flag=r["flag"],
                         kappa_best_per_s=_num(r.kappa_best_per_s),
                         regret_per_s=_num(r.regret_per_s))
                    for _, r in st.picks.iterrows()]
    return out


def _k(v) -> str:
    return "   n/a" if v is None else f"{v:6.3f}"


def report(st: Study) -> str:
    """Plain-text report: grid, κ per method and reading, r² table, picks and regret."""
    s = summary(st)
    grid = ", ".join(f"{n} {len(a)} angles" for n, a in s["grid"].items()) or "one configuration"
    rel = ", ".join(f"{q} = {v:g}" for q, v in s["release"].items())
    lines = [f"study of {s['manipulator']} ({s['file']}): {s['configurations']} configurations "
             f"({grid}), methods {', '.join(s['methods'])}",
             f"release from {rel} (m, rad; §5.1.2)"]
    lines += [f"warning: {w}" for w in s["warnings"]]
    lines.append("")
    lines.append("kappa (1/s) over the configurations flagged ok:")
    lines.append(f"  {'method':<8} {'reading':<20} {'mean':>6} {'min':>6} {'max':>6}    n")
    for meth, e in s["kappa"].items():
        for c in KAPPA_READINGS:
            v = e[c]
            lines.append(f"  {meth:<8} {c:<20} " + (" ".join(_k(v[x]) for x in ("mean", "min", "max"))
                                                     + f" {v['n']:4d}" if v else "   n/a"))
        r = e["release"]
        if r["peak_torque_Nm"]:
            lines.append(f"  {meth:<8} release peaks (median / max): torque "
                         f"{r['peak_torque_Nm']['median']:.3g} / {r['peak_torque_Nm']['max']:.3g} Nm, "
                         f"excursion {r['peak_excursion_rad']['median']:.3g} / "
                         f"{r['peak_excursion_rad']['max']:.3g} rad, rate "
                         f"{r['peak_rate_rad_per_s']['median']:.3g} / "
                         f"{r['peak_rate_rad_per_s']['max']:.3g} rad/s")
        flagged = {f: n for f, n in e["flags"].items() if f != "ok" and n}
        if flagged:
            lines.append(f"  {meth:<8} flagged " + ", ".join(f"{n} {f}" for f, n in flagged.items()))
    lines.append("")
    lines.append("r2 of each map against each method (pole kappa as Figure 5.12; fit kappa):")
    lines.append(f"  {'map':<4} {'method':<8} {'r2_pole':>7} {'r2_fit':>7}")
    for r in s["r2"]:
        f = lambda v: "    n/a" if v is None else f"{v:7.3f}"  # noqa: E731
        lines.append(f"  {r['map']:<4} {r['method']:<8} {f(r['r2_pole'])} {f(r['r2_fit'])}")
    lines.append("")
    lines.append("each map's pick (its maximum) and the regret (best kappa minus kappa there):")
    for r in s["picks"]:
        where = ", ".join(f"{c.replace('_deg', '')} {r[c]:g}" for c in st.angle_columns)
        lines.append(f"  {r['map']:<4} {r['method']:<8} at ({where}): kappa {_k(r['kappa_per_s'])}"
                     f", best {_k(r['kappa_best_per_s'])}, regret {_k(r['regret_per_s'])}"
                     + ("" if r["flag"] == "ok" else f" [{r['flag']}]"))
    return "\n".join(lines)


def write(st: Study, out: Path | str) -> list[Path]:
    """Tidy CSVs into ``out``: ``kappa.csv``, ``maps.csv``, ``r2.csv``, ``picks.csv``, ``best.csv``.

    Each file is written atomically (:func:`mmlib.io.write_csv_atomic`), so an
    interrupted run never leaves a half-written table.
    """
    out = ensure_writable_dir(out)
    return [write_csv_atomic(getattr(st, nm), out / f"{nm}.csv", index=False)
            for nm in ("kappa", "maps", "r2", "picks", "best")]
