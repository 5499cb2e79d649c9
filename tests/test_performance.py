"""The Chapter 5 study pieces: fit window rule, kappa of one case, correlations."""

import numpy as np
import pandas as pd
import pytest

from mmlib import performance as pf, recipes
from mmlib.models import vs_manipulator
from mmlib.testing import assert_rel_close


def test_fit_window_waits_for_faster_modes():
    w = pf.FitWindow(residual_share=0.01)
    dom = complex(-0.5, 3.0)                      # sigma 0.5
    fast = (complex(-2.5, 20.0), 50.0)           # 50x the dominant strain energy, sigma 2.5
    t, t_start = w.times(dom, [fast], 1.0)
    # 50 exp(-5 t) = 0.01 exp(-t)  ->  t = ln(5000) / 4
    assert_rel_close(t_start, np.log(5000) / 4, 1e-12, "t_start")
    assert t[-1] >= t_start + w.decay_span / (2 * 0.5) - 1 / w.fs_min


@pytest.mark.parametrize("system, theta", [("VS3", 0.0), ("VS1", 30.0), ("VS3", -120.0)])
def test_time_history_kappa_matches_the_pole_on_a_single_dominant_mode(system, theta):
    gs = recipes.vs_gains("im", system, theta)
    out = pf.case_kappa(gs, ["y_b", "theta_b"])
    assert out["stable"]
    assert_rel_close(out["kappa_fit_per_s"], out["kappa_per_s"], 0.01, f"{system} {theta}")
    # the model the recipe carries is the one case_kappa would otherwise be given
    again = pf.case_kappa(gs, ["y_b", "theta_b"], model=vs_manipulator(system, theta),
                          time_history=False)
    assert again["kappa_per_s"] == out["kappa_per_s"]


def test_correlations_of_a_linear_relation():
    th = np.arange(0, 360, 30.0)
    perf = pd.DataFrame(dict(theta_r_deg=th, method="im", kappa_per_s=2 + 3 * np.cos(np.radians(th))))
    pred = pd.DataFrame(dict(theta_r_deg=th, map="adm", value=np.cos(np.radians(th))))
    r = pf.correlations(perf, pred, ["theta_r_deg"])
    assert_rel_close(r.r2.iloc[0], 1.0, 1e-12, "r2")


def test_ols_study_rejects_unknown_matrix_structure():
    with pytest.raises(ValueError, match="matrices"):
        pf.ols_study([0.0], [0.0], ("im",), matrices={"im": "banded"}, progress=None)
