"""The test bed's own Chapter 6 studies: why its κ differs from the thesis's and the design model's.

The studies that need the truth model, the discrete loop or simulated records, on the
test bed's side of the rule that the analysis never imports it; read by
:mod:`mmlib.results.testbed_budget`, which describes the tables:

* :func:`full_matrix_stability_study` -- diagonal and full P-PED and IM, and the stiff PD of
  the deployment hold, on the design model, the continuous truth model and the discrete
  4000 Hz loop: verdicts, spectral radius, delay margins, rank of P;
* :func:`pole_budget` and :func:`record_budget` -- the loss budget: each truth-model
  addition switched off alone and on alone (first-mode poles), and each instrument
  effect switched off alone in simulated records;
* :func:`calibration_band_study` -- each calibration of
  :data:`mmlib.testbed.calibrate.ALTERNATIVES` and the wider family of
  :data:`mmlib.testbed.calibrate.FAMILY` (issue 25), with its plausibility and the Chapter 6
  κ it implies;
* :func:`pped_special_study` -- §6.2.1's other experiments predicted on the design model;
* :func:`reconstruction_study` -- the two-gauge strain energy against the truth model's;
* :func:`regeneration_ensemble_study` -- how far another machine's rounding moves a record.

References
----------
Van Vliet (1997), §2.4.4, §3.3.4, §3.4.1-3.4.2, §6.2.1-6.2.2, Chapter 7.
"""

from __future__ import annotations

import contextlib
import functools
import os
import tempfile
from dataclasses import replace

import numpy as np
import pandas as pd

from .. import experiment, grids, kappa, paths
from .. import gains as gains_mod
from ..cache import cached
from ..closedloop import discrete_verdict, verdict
from ..data import read_record
from ..models import SARA_JOINTS, laura_sara
from ..parallel import pmap
from ..progress import Progress
from ..recipes import laura_sara_gains, pped_stiff_share
from ..stats import r2
from ..studies import chapter6 as ch6
from . import calibrate, campaign, sensitivity
from . import diagnostics as dg
from . import experiments as tb_experiments
from . import records as tb_records
from .experiments import strain_energy_check
from .instruments import ENCODER_PPR, Instruments
from .truth import GAUGES, TruthParameters

__all__ = ["calibration_alternatives", "hold_radius", "MATRICES", "BUDGET_ITEMS", "ADOPTED",
           "RESIDUAL_TOLERANCE", "BUDGET_RECORD_ONLY", "BUDGET_JOBS",
           "full_matrix_stability_study", "budget_case", "pole_budget", "record_variant",
           "record_budget_specs", "noise_free_record", "record_budget", "record_summary", "calibration_band_study", "N_SPECIAL",
           "calibration_family", "adopted_refit", "member_kappa_points",
           "pped_special_study", "RECONSTRUCTION_CASES", "RECONSTRUCTION_T0_S",
           "reconstruction_study", "regeneration_ensemble_study", "regeneration_tolerances"]

#: The gain-matrix structures and the loss-budget items of :mod:`mmlib.testbed.diagnostics`,
#: and the adopted calibration, as the tables and claims name them.
MATRICES = dg.MATRICES
BUDGET_ITEMS = dg.BUDGET_ITEMS
ADOPTED = calibrate.ADOPTED
#: How far a Table 2.5 residual may move in a re-fit (:data:`mmlib.testbed.calibrate.RESIDUAL_TOLERANCE`):
#: calibrations closer than this Table 2.5 cannot tell apart.
RESIDUAL_TOLERANCE = calibrate.RESIDUAL_TOLERANCE


_GRID = grids.EXPERIMENT_DEG


#: Frequency grid of the delay margins (coarser than the module default, 0.01-2000 Hz).
_OMEGA = 2 * np.pi * np.logspace(-2, np.log10(2000.0), 400)


#: Loss-budget items that only a simulated record can show (nonlinear or random):
#: label -> (TruthParameters changes, Instruments changes) that switch the effect *off*.
#: Measured on simulated IM records (:func:`budget_records`).
BUDGET_RECORD_ONLY = {
    "torque_limits": (dict(torque_limits=False), {}),
    "encoder_quantisation": ({}, dict(encoder_ppr={j: 2 ** 48 for j in ENCODER_PPR})),
    "gauge_noise": ({}, dict(gauge_noise_microstrain=0.0)),
}


def _cases():
    for tL2 in ch6.LAURA2_DEG:
        for s1 in _GRID:
            for s2 in _GRID:
                yield float(tL2), float(s1), float(s2)


@cached
def full_matrix_stability_study() -> pd.DataFrame:
    """Per configuration of the 45 deg grid, method and matrices: the verdicts and margins (see :func:`mmlib.results.testbed_budget.full_matrix_stability`)."""
    rows = []
    bar = Progress("full-matrix stability", 2 * len(_GRID) ** 2)
    for tL2, s1, s2 in _cases():
        # the plant's frequency response and its discretisation, the same for every gain set
        G = dg.sara_response(tL2, s1, s2, omega=_OMEGA)
        Pd = dg.discrete_plant(tL2, s1, s2)
        for meth in ("pped", "im", "stiff"):
            for mat in (dg.MATRICES if meth != "stiff" else ("diagonal",)):
                row = dict(laura2_deg=tL2, theta_s1_deg=s1, theta_s2_deg=s2, method=meth,
                           matrices=mat)
                try:
                    g = dg.deployment_gains("im" if meth == "stiff" else meth, tL2, s1, s2,
                                            matrices=mat)
                except ValueError:
                    rows.append(row)
                    continue
                P, D = (g.stiff_P, g.stiff_D) if meth == "stiff" else (g.P, g.D)
                # design model: the gains on the design model's SARA (all three joints)
                m = laura_sara(tL2, s1, s2, 0.0)
                cl = gains_mod.closed_loop(m.M, m.K, P, D, m.index(list(SARA_JOINTS)))
                row["design_max_real_per_s"] = float(cl.poles.real.max())
                row["design_stable"] = bool(cl.stable)
                A, M, K = dg.truth_closed_loop(tL2, s1, s2, P, D)
                lam = np.linalg.eigvals(A)
                stable = verdict(lam) != "unstable"
                lam = lam[np.abs(lam) > 1e-9 * np.abs(lam).max()]  # SARA drift poles at 0
                row["truth_max_real_per_s"] = float(lam.real.max())
                row["truth_stable"] = stable
                row["truth_kappa_per_s"] = kappa.kappa_from_poles(A, M, K).kappa
                Ad, _ = dg.discrete_loop_matrix(Pd, P, D)
                rho = dg.spectral_radius(Ad)
                row["discrete_spectral_radius"] = rho
                cls = discrete_verdict(rho)
                row["discrete_stable"] = cls == "stable"
                row["discrete_class"] = cls
                row["p_rank"] = int(np.linalg.matrix_rank(P, tol=1e-9 * np.abs(P).max()))
                row["delay_margin_continuous_ms"] = 1e3 * dg.delay_margin(
                    tL2, s1, s2, P, D, omega=_OMEGA, response=G)
                row["delay_margin_discrete_ms"] = (1e3 * dg.delay_margin(
                    tL2, s1, s2, P, D, controller="discrete", omega=_OMEGA, response=G)
                    if cls != "unstable" else 0.0)
                rows.append(row)
        bar.step()
    return pd.DataFrame(rows)


def budget_case(tp: TruthParameters, item: str, switched: str, discrete: bool) -> list[dict]:
    """κ of diagonal P-PED and IM at every configuration of the 45 deg grid on truth parameters ``tp``."""
    kap = dg.discrete_kappa if discrete else dg.first_mode_kappa
    return [dict(item=item, switched=switched, laura2_deg=tL2, theta_s1_deg=s1,
                 theta_s2_deg=s2, method=meth, kappa_per_s=kap(tL2, s1, s2, P, D, params=tp)[0])
            for tL2, s1, s2, meth, P, D in _deployment_gain_cases()]


@cached
def pole_budget() -> pd.DataFrame:
    """Per configuration κ (first-mode pole) of every loss-budget case, truth-model additions switched off alone and on alone."""
    rows = []
    items = ["none"] + list(dg.BUDGET_ITEMS) + ["discrete_loop"]
    bar = Progress("loss budget", 2 * len(items))
    for item in items:
        for sw in ("off", "on"):
            if item == "discrete_loop":
                # off alone: the calibrated truth in continuous time; on alone: the
                # design-equivalent plant in the discrete loop
                tp = dg.budget_params("none", "off" if sw == "off" else "on")
                rows += budget_case(tp, item, sw, discrete=sw == "on")
            else:
                rows += budget_case(dg.budget_params(item, sw), item, sw, discrete=False)
            bar.step()
    return pd.DataFrame(rows)


def record_budget_specs():
    """The grid records of :mod:`mmlib.testbed.campaign` (both methods, seeds as recorded)."""
    return [s for s in campaign.all_specs() if s.kind == "deployment" and s.series == "grid"]


def record_variant(item: str) -> tuple[TruthParameters, Instruments]:
    """Truth parameters and instruments of the calibrated test bed with ``item`` switched off
    (``none``: as recorded).

    Only ``off`` is simulated.  Switched on alone over the design-equivalent plant would
    need that plant in the discrete loop, and there it is linearly unstable (spectral
    radius about 1.0002 at (60, 0, 0) under the hold and under IM: with no damping at all,
    the phase lag of the held torques and the FIR wins), so its records diverge.
    """
    tp, inst = TruthParameters.calibrated(), Instruments()
    if item != "none":
        tc, ic = BUDGET_RECORD_ONLY[item]
        tp, inst = replace(tp, **tc), replace(inst, **ic)
    return tp, inst


#: Worker processes of the record budget (its eight simulations are independent;
#: :func:`mmlib.parallel.pmap`).
BUDGET_JOBS = min(2, os.cpu_count() or 1)


def noise_free_record(spec, inst: Instruments | None = None):
    """The committed record of ``spec`` with its gauge noise switched off.

    The test bed adds the gauge noise after the loop and never feeds it back
    (:func:`mmlib.testbed.experiments.gauge_noise`), so the record without it is the
    committed one minus that noise, rounded to the record format's digits as a written
    record is: the same simulation as the ``none`` rows (no second run of the loop, whose
    last digits would differ on another machine), with only the noise removed.

    Returns
    -------
    mmlib.data.Record
    """
    inst = inst if inst is not None else Instruments()
    csv, _ = tb_records.record_path(paths.DATA_RAW, spec.record_id, spec.kind)
    rec = read_record(csv)
    frame = rec.frame.copy()
    cols = [f"{g}_microstrain" for g in GAUGES]
    digits = tb_records.FLOAT_FORMATS["microstrain"]
    clean = frame[cols].to_numpy() - tb_experiments.gauge_noise(spec, inst, len(frame))
    clean = np.round(clean, digits)
    clean[clean == 0] = 0.0
    frame[cols] = clean
    return replace(rec, frame=frame)


def _fitted_row(item: str, spec, rec) -> dict:
    """The record-budget row of one record (``item`` switched off): κ, its flag, saturation."""
    with np.errstate(over="ignore", invalid="ignore"):  # huge, growing records
        k = experiment.experiment_kappa(rec, experiment.KAPPA_WINDOW)
    sat = experiment.saturation_share(rec)
    return dict(item=item, switched="off", laura2_deg=spec.theta_L2,
                theta_s1_deg=spec.theta_S1, theta_s2_deg=spec.theta_S2, method=spec.method,
                kappa_per_s=k.kappa if k.flag == "ok" else np.nan, flag=k.flag,
                sat_after_share=sat["sat_after_share"])


def _budget_task(task: tuple[str, float, str]) -> list[dict]:
    """Simulate, write, read and fit the grid records of one (item, LAURA angle, method);
    ``gauge_noise`` reads the committed records without their noise (:func:`noise_free_record`)."""
    item, tL2, method = task
    tp, inst = record_variant(item)
    stiff = tb_experiments.StiffPD()
    specs = [s for s in record_budget_specs() if s.theta_L2 == tL2 and s.method == method]
    if item == "gauge_noise":
        return [_fitted_row(item, s, noise_free_record(s)) for s in specs]
    with np.errstate(over="ignore", invalid="ignore"):  # a loop without limits may diverge
        recs = tb_experiments.simulate(specs, params=tp, inst=inst, stiff=stiff)
    rows = []
    with tempfile.TemporaryDirectory(prefix="mmlib-budget-") as tmp:
        for r in recs:
            if not np.isfinite(r.data.to_numpy()).all():
                rows.append(dict(item=item, switched="off", laura2_deg=r.spec.theta_L2,
                                 theta_s1_deg=r.spec.theta_S1, theta_s2_deg=r.spec.theta_S2,
                                 method=method, kappa_per_s=np.nan, flag="diverged",
                                 sat_after_share=np.nan))
                continue
            csv, _ = tb_records.write_record(tmp, r, params=tp, inst=inst,
                                             pulse=tb_experiments.ImpactPulse(), stiff=stiff)
            rows.append(_fitted_row(item, r.spec, read_record(csv)))
    return rows


@cached
def record_budget() -> pd.DataFrame:
    """Per record κ of the record-budget cases (see :func:`mmlib.results.testbed_budget.budget_records`)."""
    # as recorded: the committed records themselves (the same simulation, written and read)
    k = ch6.measured_kappa()
    rows = [dict(item="none", switched="off", laura2_deg=r.laura2_deg,
                 theta_s1_deg=r.theta_s1_deg, theta_s2_deg=r.theta_s2_deg, method=r.method,
                 kappa_per_s=r.kappa_per_s if r.flag == "ok" else np.nan,
                 flag="ok" if r.flag == "ok" else r.flag, sat_after_share=r.sat_after_share)
            for r in k.itertuples()]
    tasks = [(it, tL2, m) for it in BUDGET_RECORD_ONLY for tL2 in ch6.LAURA2_DEG
             for m in ("pped", "im")]
    bar = Progress("loss budget: simulated records", len(tasks))
    with contextlib.closing(pmap(_budget_task, tasks, jobs=BUDGET_JOBS, progress=bar)) as parts:
        for part in parts:  # in task order: deterministic
            rows += part
    return pd.DataFrame(rows)


def record_summary(g: pd.DataFrame, method: str) -> dict:
    """Peak, mean, r2 against ADM / MIM and accepted count of one method's κ, per LAURA angle."""
    m = ch6.map_grid()
    out = {}
    for a in ch6.LAURA2_DEG:
        s = g[(g.laura2_deg == a) & (g.method == method)].dropna(subset=["kappa_per_s"])
        r = {}
        for mp in ("adm", "mim"):
            j = s.merge(m[(m.laura2_deg == a) & (m["map"] == mp)],
                        on=["laura2_deg", "theta_s1_deg", "theta_s2_deg"])
            r[mp] = r2(j.value, j.kappa_per_s) if len(j) >= 3 else np.nan
        out[a] = dict(peak_kappa_per_s=float(s.kappa_per_s.max()) if len(s) else np.nan,
                      mean_kappa_per_s=float(s.kappa_per_s.mean()) if len(s) else np.nan,
                      r2_adm=r["adm"], r2_mim=r["mim"], n_accepted=len(s))
    return out


@cached
def calibration_alternatives() -> dict:
    """The calibration family: :func:`mmlib.testbed.calibrate.fit_alternatives` from
    ``TruthParameters()`` (label -> :class:`~mmlib.testbed.calibrate.FrequencyFit`), computed
    once for ``calibration_band``, notebook T's table and the calibration tests."""
    return calibrate.fit_alternatives()


@cached
def hold_radius(stiff: tb_experiments.StiffPD, scale: float) -> np.ndarray:
    """:func:`mmlib.testbed.diagnostics.hold_spectral_radius` of the hold ``stiff`` with both
    gains times ``scale``, on the 45 degree grid at both LAURA angles, computed once for notebook
    T and the hold's tests."""
    return dg.hold_spectral_radius(stiff, scale=scale)


@cached
def adopted_refit():
    """The adopted calibration (:data:`mmlib.testbed.calibrate.ADOPTED`) fitted again to
    Table 2.5 by :func:`mmlib.testbed.calibrate.fit_member` (a
    :class:`~mmlib.testbed.calibrate.MemberFit`), computed once for ``calibration_band``,
    notebook T and the calibration tests."""
    return calibrate.fit_member(calibrate.ADOPTED)


@cached
def calibration_family() -> dict:
    """The wider members of :data:`mmlib.testbed.calibrate.FAMILY` (issue 25), each fitted
    to Table 2.5 by :func:`mmlib.testbed.calibrate.fit_member` (label ->
    :class:`~mmlib.testbed.calibrate.MemberFit`; the adopted one is :func:`adopted_refit`),
    computed once for ``calibration_band``."""
    labels = [k for k, m in calibrate.FAMILY.items() if m.family == "wider"]
    return {k: adopted_refit() if k == calibrate.ADOPTED else calibrate.fit_member(k)
            for k in labels}


@functools.lru_cache(maxsize=1)
def _deployment_gain_cases() -> tuple:
    """``(theta_L2, theta_S1, theta_S2, method, P, D)`` of diagonal P-PED and IM on the 45 deg
    grid: the design-model gains of the recorded experiments, the same for every calibration
    and every budget item (computed once per process)."""
    out = []
    for tL2, s1, s2 in _cases():
        for meth in ("pped", "im"):
            try:
                g = dg.deployment_gains(meth, tL2, s1, s2)
            except ValueError:
                continue
            out.append((tL2, s1, s2, meth, g.P, g.D))
    return tuple(out)


def member_kappa_points(tp: TruthParameters) -> pd.DataFrame:
    """κ of diagonal P-PED and IM (first-mode pole of the continuous truth loop) at every
    configuration of the 45 deg grid on truth parameters ``tp``: :func:`budget_case` with
    ``discrete=False``, without its item columns."""
    return pd.DataFrame(budget_case(tp, "", "", False)).drop(columns=["item", "switched"])


def _fmt_range(p) -> str:
    lo, hi = p.plausible
    return f"{lo:.4g}-{hi:.4g}" if np.isfinite(hi) else f">= {lo:.4g}"


@cached
def calibration_band_study() -> pd.DataFrame:
    """Per calibration: Table 2.5 residuals and the Chapter 6 IM κ and r2 of its continuous
    truth poles; the members of :data:`mmlib.testbed.calibrate.ALTERNATIVES` first, then the
    wider ones of :data:`mmlib.testbed.calibrate.FAMILY` with their plausibility."""
    fits = {label: calibrate.assess_member(label, fit)
            for label, fit in calibration_alternatives().items()}
    fits.update(calibration_family())
    rows = []
    bar = Progress("calibration band", len(fits))
    for label, mf in fits.items():
        fit = mf.fit
        tp = mf.params
        tp = replace(tp, c_air_bearing=calibrate.fit_air_bearing_drag(tp))
        pts = member_kappa_points(tp)
        sc = ch6.surface_claims(pts)
        row = dict(calibration=label, adopted=label == calibrate.ADOPTED,
                   table_2_5_rms_pct=100 * fit.rms, table_2_5_max_pct=100 * fit.max_abs,
                   c_air_bearing=tp.c_air_bearing)
        for c, cfg in enumerate(("I", "II", "III", "IV")):
            for mnum in (0, 1):
                row[f"residual_{cfg}_mode{mnum + 1}_pct"] = 100 * fit.residuals[c, mnum]
        for a in ch6.LAURA2_DEG:
            tag = "m15" if a < 0 else "60"
            row[f"im_peak_{tag}_per_s"] = sc["peak"][(a, "im")]
            row[f"im_mean_{tag}_per_s"] = sc["mean"][(a, "im")]
            row[f"r2_adm_im_{tag}"] = sc["r2"][(a, "adm", "im")]
            row[f"r2_mim_im_{tag}"] = sc["r2"][(a, "mim", "im")]
        row["im_surfaces_r2"] = sc["same_r2"]
        # issue 25: the member, its plausibility and the rest of the Chapter 6 numbers
        member = calibrate.FAMILY[label]
        ps = [calibrate.FREE_PARAMETERS[f] for f in fit.values]
        row["family"] = member.family
        row["n_free"] = len(fit.values)
        row["fields"] = "; ".join(fit.values)
        row["table_2_5_n_within_rounding"] = mf.n_within
        row["plausible"] = mf.plausible
        row["out_of_range"] = "; ".join(f"{p.name} (plausible {_fmt_range(p)} {p.unit})"
                                        for p in ps if not mf.in_range[p.name])
        row["at_box_edge"] = "; ".join(
            p.name for p in ps
            if min(abs(_x(p, fit.values[p.name]) - _x(p, b)) for b in _box(member, p)) < 1e-3)
        for a in ch6.LAURA2_DEG:
            tag = "m15" if a < 0 else "60"
            row[f"pped_mean_{tag}_per_s"] = sc["mean"][(a, "pped")]
        for f in _band_fields():
            row[f"fit_{f}"] = fit.values.get(f, np.nan)
        rows.append(row)
        bar.step()
    return pd.DataFrame(rows)


def _band_fields() -> list:
    """The quantities some :data:`mmlib.testbed.calibrate.FAMILY` member fits, in the order
    of :data:`mmlib.testbed.calibrate.FREE_PARAMETERS` (``calibration_band``'s ``fit_*``)."""
    used = {f for m in calibrate.FAMILY.values() for f in m.fields}
    return [f for f in calibrate.FREE_PARAMETERS if f in used]


def _box(member, p) -> tuple:
    """The fit box of quantity ``p`` in ``member``'s fit (:func:`mmlib.testbed.calibrate.fit_table_2_5`
    bounds an offset by its plausible range)."""
    if member.family == "alternatives" and p.name in calibrate.OFFSET_BOUNDS:
        return calibrate.OFFSET_BOUNDS[p.name]
    return p.box


def _x(p, v: float) -> float:
    """A fitted quantity in the fit's variable (``log`` or linear), for the box-edge test."""
    return float(np.log(v)) if p.log else float(v)


#: Special configurations per LAURA angle (smallest share of the stiff direction): the
#: test bed's campaign records them (:data:`mmlib.testbed.campaign.N_SPECIAL`).
N_SPECIAL = campaign.N_SPECIAL


def _pped_variants(tL2: float, s1: float, s2: float) -> dict:
    """Stiff-direction share of diagonal P-PED and κ (design poles) of the P-PED variants."""
    g = laura_sara_gains("pped", tL2, s1, s2, 0.0, diagonal=True)
    m = g.model
    idx = m.index(list(SARA_JOINTS))

    def kap(P, D):
        cl = gains_mod.closed_loop(m.M, m.K, P, D, idx)
        return kappa.kappa_from_poles(cl, m.M, m.K).kappa

    gf = laura_sara_gains("pped", tL2, s1, s2, 0.0, diagonal=False)
    gu = laura_sara_gains("pped", tL2, s1, s2, 0.0, diagonal=True, decouple=False)
    return dict(stiff_share=pped_stiff_share(g), kappa_diagonal_per_s=kap(g.P, g.D),
                kappa_full_per_s=kap(gf.P, gf.D),
                kappa_undecoupled_per_s=kap(gu.P, gu.D))


@cached
def pped_special_study() -> pd.DataFrame:
    """§6.2.1's other experiments predicted on the design model, 15 deg grid, and the test bed at the special configurations."""
    rows = []
    bar = Progress("P-PED special configurations", 2 * len(ch6.MAP_GRID_DEG))
    for tL2 in ch6.LAURA2_DEG:
        for s1 in ch6.MAP_GRID_DEG:
            for s2 in ch6.MAP_GRID_DEG:
                rows.append(dict(laura2_deg=float(tL2), theta_s1_deg=float(s1),
                                 theta_s2_deg=float(s2), **_pped_variants(tL2, s1, s2)))
            bar.step()
    d = pd.DataFrame(rows)
    special = {c[:3] for c in campaign.special_configurations()}
    d["special"] = [(a, b, c) in special for a, b, c in
                    zip(d.laura2_deg, d.theta_s1_deg, d.theta_s2_deg)]
    for i in d.index[d.special]:
        r = d.loc[i]
        g = dg.deployment_gains("pped", r.laura2_deg, r.theta_s1_deg, r.theta_s2_deg)
        d.loc[i, "truth_kappa_per_s"] = dg.first_mode_kappa(
            r.laura2_deg, r.theta_s1_deg, r.theta_s2_deg, g.P, g.D)[0]
        Ad, _ = dg.discrete_closed_loop(r.laura2_deg, r.theta_s1_deg, r.theta_s2_deg, g.P, g.D)
        d.loc[i, "discrete_spectral_radius"] = dg.spectral_radius(Ad)
    return d


#: Configurations of the reconstruction check: (theta_L2, theta_S1, theta_S2, method), IM and
#: P-PED records of both LAURA angles, the Figure 6.2 case first.
RECONSTRUCTION_CASES = ((60.0, -45.0, -90.0, "im"), (60.0, -45.0, 135.0, "im"),
                        (-15.0, 45.0, -90.0, "im"), (-15.0, 0.0, -45.0, "pped"),
                        (60.0, -45.0, 135.0, "pped"), (-15.0, 135.0, 90.0, "im"))


#: The comparison starts this long after the switch (s), as the κ window does.
RECONSTRUCTION_T0_S = 1.0


@cached
def reconstruction_study() -> pd.DataFrame:
    """The two-gauge strain energy against the truth model's at :data:`RECONSTRUCTION_CASES`."""
    rows = []
    for a, s1, s2, meth in RECONSTRUCTION_CASES:
        c = strain_energy_check(a, s1, s2, meth)
        err = c.ratio[c.t >= RECONSTRUCTION_T0_S] - 1.0
        rows.append(dict(laura2_deg=a, theta_s1_deg=s1, theta_s2_deg=s2, method=meth,
                         V_err_median_pct=100 * np.median(np.abs(err)),
                         V_err_max_pct=100 * np.abs(err).max(),
                         kappa_truth_per_s=c.kappa_truth, kappa_gauges_per_s=c.kappa_gauges,
                         kappa_err_pct=100 * (c.kappa_gauges / c.kappa_truth - 1)))
    return pd.DataFrame(rows)


@cached
def regeneration_ensemble_study() -> pd.DataFrame:
    """The jitter ensemble of :func:`mmlib.testbed.sensitivity.sensitivity_ensemble` on its default sample."""
    return sensitivity.sensitivity_ensemble(progress=None)  # progress to the terminal


def regeneration_tolerances() -> pd.DataFrame:
    """:func:`mmlib.testbed.sensitivity.tolerance_table` of :func:`regeneration_ensemble_study`."""
    return sensitivity.tolerance_table(regeneration_ensemble_study())
