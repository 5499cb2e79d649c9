"""The test bed's experiment campaign: every record it writes, in seed order.

§6.1 describes the grid experiments; §6.2.1 mentions three more kinds of
P-PED experiment that §6.4 uses as evidence, without their numbers.  The
campaign records all of them (issue 13, item 7):

``grid`` (:func:`mmlib.testbed.experiments.deployment_specs`)
    Diagonal P-PED and IM over the 45 degree grid at both LAURA angles.
``special`` (:func:`special_specs`)
    Diagonal P-PED "in certain SARA configurations [where] the stiff
    translation direction has little effect on the gains calculation ... the
    'soft' translational directions.  Additional experiments, marked by
    individual points above the surface plots" (§6.2.1).  The thesis does not
    say how the configurations were found.  Here: on the 15 degree grid of
    the prediction maps, the :data:`N_SPECIAL` configurations per LAURA angle
    with the smallest share of the stiff principal direction in the diagonal
    P-PED gains (:func:`mmlib.recipes.pped_stiff_share`), a property of the
    *design* (no κ is looked at).  A special configuration that lies on the
    45 degree grid is already recorded there and is not repeated.
``full`` (:func:`full_specs`)
    The full eq. 3.24 P-PED matrices "in a few configurations [where] SARA
    was stable using full gain matrices" (§6.2.1): the 45 degree grid
    configurations where the test bed's linear discrete loop under the full
    matrices has no eigenvalue outside the unit circle
    (:func:`mmlib.testbed.diagnostics.discrete_closed_loop`; the verdict of
    :func:`mmlib.closedloop.discrete_verdict`, not ``"unstable"``).  Full P-PED has rank 2 of 3 (one joint direction with
    neither stiffness nor damping), so "stable" here is at best marginal.
``undecoupled`` (:func:`undecoupled_specs`)
    "Some experiments were also conducted using gains calculated directly
    from K_b,-15 and K_b,60 (without first decoupling the base translation
    terms)" (§6.2.1): diagonal P-PED from the diagonals of the reduced
    ``M_b``, ``K_b`` (``decouple=False`` of :func:`mmlib.recipes.laura_sara_gains`)
    over the whole 45 degree grid at both LAURA angles.

The record index -- each record's seed component -- is its position in
:func:`all_specs`; the new series come after the grid, so the grid's seeds
are those of test bed 1.2.

References
----------
Van Vliet (1997), §6.1, §6.2.1, §6.4, eq. 3.24, 6.1-6.4.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .. import grids
from ..cache import cached
from ..closedloop import discrete_verdict
from ..recipes import laura_sara_gains, pped_stiff_share
from . import diagnostics
from .experiments import GRID_DEG, TABLE_6_1, Spec, deployment_specs, impact_specs, record_id

__all__ = ["N_SPECIAL", "SPECIAL_GRID_DEG", "SPECIAL_CONFIGURATIONS", "SHARE_TIE",
           "special_configurations", "rule_special_configurations",
           "special_specs", "full_specs", "undecoupled_specs", "all_specs"]

#: Special configurations per LAURA angle (§6.2.1 "some of these configurations").
N_SPECIAL = 6
#: The grid the special configurations are chosen on: the prediction maps' 15 degrees (§6.3.1).
SPECIAL_GRID_DEG = tuple(float(a) for a in grids.SPECIAL_DEG)


#: The special configurations ``(theta_L2, theta_S1, theta_S2)`` of the committed records
#: (test bed 1.3), in seed order.  The rule (:func:`rule_special_configurations`: the
#: :data:`N_SPECIAL` smallest stiff shares per LAURA angle) has exact ties -- mirror
#: configurations whose shares are equal in exact arithmetic -- that the machine which wrote
#: the records broke by the last bits of its BLAS; another machine breaks them otherwise,
#: which changed the records' ids and seeds (measured on an AMD EPYC).  The choice is
#: therefore pinned here; ``tests/test_testbed.py`` checks that it satisfies the rule up to
#: ties of 1e-9.
SPECIAL_CONFIGURATIONS = (
    (-15.0, 15.0, -15.0), (-15.0, -165.0, -15.0), (-15.0, -180.0, 15.0), (-15.0, 0.0, 15.0),
    (-15.0, 15.0, -180.0), (-15.0, 15.0, 0.0),
    (60.0, -30.0, 0.0), (60.0, 150.0, 0.0), (60.0, 150.0, -180.0), (60.0, -30.0, -180.0),
    (60.0, -30.0, -15.0), (60.0, 150.0, -15.0),
)
#: Two stiff shares closer than this are a tie of :func:`rule_special_configurations`.
SHARE_TIE = 1e-9


def _share(tL2: float, s1: float, s2: float) -> float:
    return float(pped_stiff_share(laura_sara_gains("pped", tL2, s1, s2, 0.0, diagonal=True)))


def special_configurations() -> list[tuple[float, float, float, float]]:
    """``(theta_L2, theta_S1, theta_S2, stiff_share)`` of the special configurations.

    :data:`SPECIAL_CONFIGURATIONS` (the pinned choice of the committed records) with
    their :func:`mmlib.recipes.pped_stiff_share`.
    """
    return list(_special())


@lru_cache(maxsize=1)
def _special() -> tuple:
    return tuple((tL2, s1, s2, _share(tL2, s1, s2)) for tL2, s1, s2 in SPECIAL_CONFIGURATIONS)


def rule_special_configurations() -> dict:
    """The rule behind :data:`SPECIAL_CONFIGURATIONS`, evaluated on this machine.

    Returns
    -------
    dict
        LAURA angle -> ``(threshold, candidates)``: the :data:`N_SPECIAL`-th smallest
        stiff share on :data:`SPECIAL_GRID_DEG` and every ``(theta_S1, theta_S2,
        share)`` whose share is below ``threshold + SHARE_TIE`` (the set the rule may
        choose from, ties included).
    """
    out = {}
    for tL2 in TABLE_6_1:
        rows = [(s1, s2, _share(float(tL2), s1, s2)) for s1 in SPECIAL_GRID_DEG
                for s2 in SPECIAL_GRID_DEG]
        thr = sorted(r[2] for r in rows)[N_SPECIAL - 1]
        out[float(tL2)] = (thr, [r for r in rows if r[2] <= thr + SHARE_TIE])
    return out


def special_specs() -> list[Spec]:
    """Diagonal P-PED at the special configurations not on the 45 degree grid."""
    out = []
    for tL2, s1, s2, _ in special_configurations():
        if s1 in GRID_DEG and s2 in GRID_DEG:
            continue  # recorded by the grid series
        out.append(Spec(record_id(tL2, "pped", s1, s2, "special"), "deployment", 0, tL2, s1,
                        s2, 0.0, method="pped", series="special"))
    return out


@cached  # 128 discrete loops (4-12 s): every `testbed` command lists the records first
def _full_stable() -> tuple:
    out = []
    for tL2 in TABLE_6_1:
        for s1 in GRID_DEG:
            for s2 in GRID_DEG:
                g = diagnostics.deployment_gains("pped", float(tL2), s1, s2, matrices="full")
                Ad, _ = diagnostics.discrete_closed_loop(float(tL2), s1, s2, g.P, g.D)
                if discrete_verdict(np.abs(np.linalg.eigvals(Ad)).max()) != "unstable":
                    out.append((float(tL2), s1, s2))
    return tuple(out)


def full_specs() -> list[Spec]:
    """Full P-PED at the grid configurations where its discrete loop is not unstable."""
    return [Spec(record_id(tL2, "pped", s1, s2, "full"), "deployment", 0, tL2, s1, s2, 0.0,
                 method="pped", series="full") for tL2, s1, s2 in _full_stable()]


def undecoupled_specs() -> list[Spec]:
    """Diagonal P-PED without decoupling over the 45 degree grid at both LAURA angles."""
    return [Spec(record_id(tL2, "pped", s1, s2, "undecoupled"), "deployment", 0, float(tL2), s1,
                 s2, 0.0, method="pped", series="undecoupled")
            for tL2 in TABLE_6_1 for s1 in GRID_DEG for s2 in GRID_DEG]


def all_specs() -> list[Spec]:
    """Every record, impact tests first, then the grid, then §6.2.1's other series.

    The seed index of each record is set to its position.
    """
    specs = (impact_specs() + deployment_specs() + special_specs() + full_specs()
             + undecoupled_specs())
    for i, s in enumerate(specs):
        s.index = i
    return specs
