"""Why Chapter 6 differs, measured on the test bed: full-matrix stability, loss budget, calibration band.

This is the one results module allowed to import :mod:`mmlib.testbed`
(``tests/test_structure.py``, layer ``results_testbed``).  The other chapter
modules compare the thesis with what the *records* show, as they would with
laboratory records; the questions of issue 13 -- is the loop the test bed
runs stable with the full gain matrices, which truth-model addition costs the
IM κ, and do the calibrations that Table 2.5 cannot tell apart predict
different Chapter 6 numbers -- are about the test bed itself and need its
truth model (:mod:`mmlib.testbed.diagnostics`).  No other results module may
import this one, so the analysis tables stay free of the test bed.

Registered tables
-----------------
``full_matrix_stability``
    Diagonal and full P-PED and IM, and the stiff PD of the deployment hold,
    on the design model, the truth model in continuous time and the test bed's
    discrete 4000 Hz loop, 45 deg grid, both LAURA angles: stable or not,
    spectral radius, delay margins, rank of P.
``testbed_loss_budget``
    κ (first-mode pole) peak, mean and r2 against ADM / MIM with each truth-model
    addition switched off alone and on alone over the design model.
``calibration_band``
    Each calibration of :data:`mmlib.testbed.calibrate.ALTERNATIVES`: Table 2.5
    residuals and the IM peak / mean κ and r2 it implies (continuous truth poles).

Scorecard group ``ch6.full_matrices`` (§6.2.1-6.2.2 "unstable with the full
matrices", §3.3.4, Chapter 7) and ``ch6.testbed`` (the band and the budget).

References
----------
Van Vliet (1997), §2.4.4, §3.3.4, §3.4.1-3.4.2, §6.2.1-6.2.2, Chapter 7.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from .. import gains as gains_mod
from .. import kappa
from ..cache import cached
from ..models import SARA_JOINTS, laura_sara
from ..progress import Progress
from ..testbed import calibrate, diagnostics as dg
from ..testbed.truth import TruthParameters
from . import ch6
from .registry import register
from .scorecard import claim, claims_group

__all__ = ["full_matrix_stability", "testbed_loss_budget", "calibration_band",
           "BUDGET_RECORD_ONLY"]

_GRID = ch6.EXPERIMENT_GRID_DEG[:-1]
#: Frequency grid of the delay margins (coarser than the module default, 0.01-2000 Hz).
_OMEGA = 2 * np.pi * np.logspace(-2, np.log10(2000.0), 700)

#: Loss-budget items that only a simulated record can show (nonlinear or random):
#: not computed here (the records of ``data/raw`` carry all of them at once).
BUDGET_RECORD_ONLY = ("torque_limits", "encoder_quantisation", "gauge_noise")


def _cases():
    for tL2 in ch6.LAURA2_DEG:
        for s1 in _GRID:
            for s2 in _GRID:
                yield float(tL2), float(s1), float(s2)


@cached
def _full_matrix_stability() -> pd.DataFrame:
    rows = []
    bar = Progress("full-matrix stability", 2 * len(_GRID) ** 2)
    for tL2, s1, s2 in _cases():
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
                lam = lam[np.abs(lam) > 1e-9 * np.abs(lam).max()]  # SARA drift poles at 0
                row["truth_max_real_per_s"] = float(lam.real.max())
                row["truth_stable"] = bool(row["truth_max_real_per_s"] < 0)
                row["truth_kappa_per_s"] = kappa.kappa_from_poles(A, M, K).kappa
                Ad, _ = dg.discrete_closed_loop(tL2, s1, s2, P, D)
                rho = dg.spectral_radius(Ad)
                row["discrete_spectral_radius"] = rho
                row["discrete_stable"] = bool(rho < 1.0 - 1e-7)
                row["discrete_class"] = ("unstable" if rho > 1.0 + 1e-7 else
                                         "marginal" if rho >= 1.0 - 1e-7 else "stable")
                row["p_rank"] = int(np.linalg.matrix_rank(P, tol=1e-9 * np.abs(P).max()))
                row["delay_margin_continuous_ms"] = 1e3 * dg.delay_margin(
                    tL2, s1, s2, P, D, omega=_OMEGA)
                row["delay_margin_discrete_ms"] = (1e3 * dg.delay_margin(
                    tL2, s1, s2, P, D, controller="discrete", omega=_OMEGA)
                    if rho < 1.0 + 1e-7 else 0.0)
                rows.append(row)
        bar.step()
    return pd.DataFrame(rows)


@register("full_matrix_stability", description="Diagonal and full P-PED and IM (and the "
          "stiff PD hold) on the design model, the continuous truth model and the discrete "
          "4000 Hz loop: stability, spectral radius, delay margins (45 deg grid)")
def full_matrix_stability() -> pd.DataFrame:
    """``laura2_deg, theta_s1_deg, theta_s2_deg, method`` (``pped``, ``im``, ``stiff``),
    ``matrices`` (``diagonal``, ``full``), ``design_stable``, ``truth_stable``,
    ``truth_kappa_per_s``, ``discrete_spectral_radius``, ``discrete_stable``, ``discrete_class`` (``stable``,
    ``marginal``: an eigenvalue on the unit circle, the drift of a joint direction
    without gains; ``unstable``), ``p_rank``
    (rank of P: 2 of 3 for full P-PED, whose P = J^T K J has a null direction),
    ``delay_margin_continuous_ms`` (extra delay on the SARA torques that destabilises the
    continuous truth loop), ``delay_margin_discrete_ms`` (the same beyond the FIR rate
    filter and ZOH; 0 where the discrete loop is already unstable)."""
    return _full_matrix_stability().copy()


def _budget_case(tp: TruthParameters, item: str, switched: str, discrete: bool) -> list[dict]:
    rows = []
    for tL2, s1, s2 in _cases():
        for meth in ("pped", "im"):
            try:
                g = dg.deployment_gains(meth, tL2, s1, s2)
            except ValueError:
                continue
            if discrete:
                k, _ = dg.discrete_kappa(tL2, s1, s2, g.P, g.D, params=tp)
            else:
                k, _ = dg.first_mode_kappa(tL2, s1, s2, g.P, g.D, params=tp)
            rows.append(dict(item=item, switched=switched, laura2_deg=tL2, theta_s1_deg=s1,
                             theta_s2_deg=s2, method=meth, kappa_per_s=k))
    return rows


@cached
def _budget_points() -> pd.DataFrame:
    rows = []
    items = ["none"] + list(dg.BUDGET_ITEMS) + ["discrete_loop"]
    bar = Progress("loss budget", 2 * len(items))
    for item in items:
        for sw in ("off", "on"):
            if item == "discrete_loop":
                # off alone: the calibrated truth in continuous time; on alone: the
                # design-equivalent plant in the discrete loop
                tp = dg.budget_params("none", "off" if sw == "off" else "on")
                rows += _budget_case(tp, item, sw, discrete=sw == "on")
            else:
                rows += _budget_case(dg.budget_params(item, sw), item, sw, discrete=False)
            bar.step()
    return pd.DataFrame(rows)


def budget_points() -> pd.DataFrame:
    """Per configuration κ of every loss-budget case (``testbed_loss_budget`` summarises)."""
    return _budget_points().copy()


@register("testbed_loss_budget", description="Loss budget of the test bed's kappa: each "
          "truth-model addition switched off alone and on alone over the design model, "
          "first-mode pole kappa, 45 deg grid")
def testbed_loss_budget() -> pd.DataFrame:
    """``item, switched, laura2_deg, method, peak_kappa_per_s, mean_kappa_per_s, r2_adm,
    r2_mim, source``.

    ``item`` ``none`` with ``off`` is the calibrated test bed (continuous poles), with
    ``on`` the design-equivalent plant (the design model with the LAURA gains as
    springs); ``discrete_loop`` ``off`` is the calibrated truth in continuous time
    and ``on`` the design plant in the discrete 4000 Hz loop (ZOH, FIR rate).
    ``source`` is ``poles`` (κ of the first-mode pole); the items of
    :data:`BUDGET_RECORD_ONLY` need simulated records and are listed with NaN
    (``source`` ``not computed``).
    """
    d = _budget_points()
    rows = []
    for (item, sw), g in d.groupby(["item", "switched"], sort=False):
        sc = ch6.surface_claims(g)
        for a in ch6.LAURA2_DEG:
            for meth in ("pped", "im"):
                rows.append(dict(item=item, switched=sw, laura2_deg=a, method=meth,
                                 peak_kappa_per_s=sc["peak"][(a, meth)],
                                 mean_kappa_per_s=sc["mean"][(a, meth)],
                                 r2_adm=sc["r2"][(a, "adm", meth)],
                                 r2_mim=sc["r2"][(a, "mim", meth)], source="poles"))
    for item in BUDGET_RECORD_ONLY:
        for sw in ("off", "on"):
            for a in ch6.LAURA2_DEG:
                for meth in ("pped", "im"):
                    rows.append(dict(item=item, switched=sw, laura2_deg=a, method=meth,
                                     peak_kappa_per_s=np.nan, mean_kappa_per_s=np.nan,
                                     r2_adm=np.nan, r2_mim=np.nan, source="not computed"))
    return pd.DataFrame(rows)


@cached
def _calibration_band() -> pd.DataFrame:
    fits = calibrate.fit_alternatives()
    rows = []
    bar = Progress("calibration band", len(fits))
    for label, fit in fits.items():
        tp = replace(TruthParameters(), **fit.values)
        tp = replace(tp, c_air_bearing=calibrate.fit_air_bearing_drag(tp))
        pts = pd.DataFrame(_budget_case(tp, label, "", discrete=False))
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
        rows.append(row)
        bar.step()
    return pd.DataFrame(rows)


@register("calibration_band", description="Calibrations that fit Table 2.5 comparably: their "
          "residuals and the Chapter 6 IM peak / mean kappa and r2 each implies")
def calibration_band() -> pd.DataFrame:
    """One row per calibration of :data:`mmlib.testbed.calibrate.ALTERNATIVES`, each with its
    air-bearing drag refitted to the 0.04 1/s of §6.2: Table 2.5 residuals (%), and from
    the continuous truth poles the IM peak / mean κ, r2 of ADM / MIM against IM and r2
    between the two IM surfaces."""
    return _calibration_band().copy()
