"""Gain recipes for the thesis's manipulators: LAURA-SARA, OLS and VS1-VS4.

Each recipe builds the model of one configuration once (and, for P-PED, the
base model and the virtual manipulator), designs the P-PED or Impedance
Matching gains on it with the registry's design function of the method
(``mmlib.gainmethods.get(method).design``: :func:`mmlib.gainmethods.design_pped`,
:func:`mmlib.gainmethods.design_im`, the same functions
:func:`mmlib.advise.design_gains` uses for a described manipulator), and
returns a :class:`mmlib.gains.GainSet` that carries that model
(micro-manipulator free), so that its closed loop needs no rebuilt model.

* :func:`laura_sara_gains` -- LAURA-SARA as the experimenters computed the
  gains (§6.2.1-6.2.2);
* :func:`ols_gains` -- the OLS manipulator of the Chapter 5 simulations
  (§5.2.2); :func:`ols_gain_sets` several methods on one model,
  :func:`ols_gain_stacks` the same for a stack of configurations at once
  (batched models and designs, for the sweeps of :mod:`mmlib.sweeps`);
* :func:`vs_gains` -- the VS manipulators, eq. 5.1-5.3 (§5.1.2);
* :func:`gains_for` -- one entry point for all three, checked against
  :data:`METHODS`;
* :func:`im_diagonal_gains` -- the experiments' diagonal IM on SARA1-SARA2
  (wrist locked), with the model it acts on;
* :func:`laura_sara_grid` -- the prediction maps of LAURA-SARA over
  ``(theta_S1, theta_S2)`` (Figures 6.7-6.9).

The constants :data:`IM_REDUCTION` (7 %, §3.4.2) and :data:`IM_ZETA` (0.5,
§5.1.2, §6.2.2) are the Impedance Matching set-up of the thesis; every use
of them in the library refers to these names.

References
----------
Van Vliet (1997), §3.3.4, §3.4.2, §5.1.2 (eq. 5.1-5.3), §5.2.2, §6.1-6.2.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from . import gainmethods
from .gains import GainSet, GainStack, virtual_jacobian, virtual_link_lengths
from .maps import evaluate_grid
from .modal import guyan_model
from .models import (SARA_BASE, SARA_JOINTS, VS_SYSTEMS, LauraSaraParameters, OLSParameters,
                     laura_sara, ols, ols_batch, vs_manipulator)
from .structures import LinearModel

__all__ = [
    "IM_REDUCTION",
    "IM_ZETA",
    "METHODS",
    "laura_sara_gains",
    "pped_stiff_share",
    "ols_gains",
    "ols_gain_sets",
    "ols_gain_stacks",
    "vs_gains",
    "gains_for",
    "im_diagonal_gains",
    "laura_sara_grid",
]

#: Fractional reduction of the model frequencies that Impedance Matching is
#: tuned to in the experiments: "the model frequencies were therefore reduced
#: by 7 %" (§3.4.2), because the model over-estimated the measured
#: frequencies (Chapter 2).  The Chapter 5 simulations use no reduction.
IM_REDUCTION = 0.07

#: Impedance Matching damping ratio ``zeta``: "a compromise value of
#: zeta = 0.5" (§5.1.2), used for the OLS simulations and the LAURA-SARA
#: experiments alike (§6.2.2); the default of the registry's IM option.
IM_ZETA = gainmethods.get("im").option("zeta").default

#: The gain methods of each manipulator, from the one registry (:mod:`mmlib.gainmethods`).
#: LAURA-SARA: P-PED with both base translations (``"pped"``, §3.3.4 last paragraph, the
#: experiments) and IM; OLS and VS (axially rigid link, §5.1.1): P-PED_A, P-PED_B (§3.3.4,
#: §5.1.2) and IM.
METHODS = {
    "laura_sara": gainmethods.names(axially_rigid=False),
    "ols": gainmethods.names(axially_rigid=True),
    "vs": gainmethods.names(axially_rigid=True),
}

_LABELS = {"laura_sara": "LAURA-SARA", "ols": "OLS", "vs": "VS"}


def _check_method(manipulator: str, method: str) -> None:
    """Raise ``ValueError`` naming the valid methods unless ``method`` is one of them."""
    valid = METHODS[manipulator]
    if method not in valid:
        names = ", ".join(repr(m) for m in valid)
        raise ValueError(f"method must be one of {names} for {_LABELS[manipulator]}, "
                         f"got {method!r}")


def _sara_virtual(bodies) -> tuple[np.ndarray, float]:
    """Virtual link lengths of SARA (eq. 3.8-3.10) and its total mass ``m_r``."""
    keys = ["SARA1", "SARA2", "SARA3"]
    m = [bodies[k].mass for k in keys]
    Lv = virtual_link_lengths(m, [bodies[k].r_cg for k in keys], [bodies[k].L for k in keys])
    return Lv, float(sum(m))


def _matrices(diagonal: bool) -> str:
    """The registry's ``matrices`` option from a recipe's ``diagonal`` flag."""
    return "diagonal" if diagonal else "full"


def _im_sara(method: str, full: LinearModel, *, diagonal: bool, zeta: float,
             reduction: float, batch: bool = False) -> GainSet | GainStack:
    """IM gains for SARA on ``full`` (SARA free): diagonal (eq. 3.33-3.39) or full (eq. 3.32).

    The registry's design (:func:`mmlib.gainmethods.design_im`); the tuning
    frequencies are those of ``full`` with SARA locked (§3.4.1), locking a
    joint being dropping its coordinate (:meth:`LinearModel.drop`).  With
    ``batch``, ``full`` is a :class:`mmlib.models.ModelStack` and the design the
    batched one (:func:`mmlib.gainmethods.design_im_batch`, a :class:`GainStack`).
    """
    meth = gainmethods.get(method)
    design = meth.design_batch if batch else meth.design
    return design(full, full.drop(SARA_JOINTS), SARA_JOINTS, matrices=_matrices(diagonal),
                  zeta=zeta, reduction=reduction)


def laura_sara_gains(method: str, theta_L2: float, theta_S1: float, theta_S2: float,
                     theta_S3: float = 0.0, *, diagonal: bool = True, zeta: float = IM_ZETA,
                     reduction: float = IM_REDUCTION, decouple: bool = True,
                     params: LauraSaraParameters | None = None) -> GainSet:
    """P-PED or IM gains for LAURA-SARA as the experimenters computed them (§6.2).

    Parameters
    ----------
    method : {"pped", "im"}
        ``"pped"``: both base translations used (§3.3.4 last paragraph),
        Guyan reduction of LAURA + SARA base onto the base, decoupling,
        Appendix B per direction (§6.2.1, eq. 6.1-6.4).  ``"im"``: Impedance
        Matching (§6.2.2).
    theta_L2, theta_S1, theta_S2, theta_S3 : float
        Nominal configuration (deg).
    diagonal : bool
        Diagonal gain matrices (default, as in all experiments, §6.2.1-6.2.2).
        For diagonal IM the wrist is locked and SARA1/SARA2 are tuned to the
        first two frequencies with SARA locked (eq. 3.33-3.39); full IM tunes
        all three joints to the first (eq. 3.32).
    zeta : float
        IM damping ratio (:data:`IM_ZETA`, §6.2.2).
    reduction : float
        Fractional reduction of the model frequencies for IM
        (:data:`IM_REDUCTION` for the experiments, §3.4.2; 0 for simulations).
    decouple : bool
        P-PED only.  ``True`` (the experiments, §6.2.1): diagonalise the
        translational block of the reduced ``K_b`` first (eq. 6.1-6.2 to
        6.3-6.4, §3.3.4).  ``False``: "gains calculated directly from
        K_b,-15 and K_b,60 (without first decoupling the base translation
        terms)" (§6.2.1) -- read as taking the base x and y as if they were
        principal, with ``m_hat``, ``k_hat`` the diagonals of the reduced
        ``M_b`` and ``K_b``, the coupling terms ignored.
    params : LauraSaraParameters, optional
        Model numbers; default the thesis values.

    Returns
    -------
    GainSet
        With ``model`` the complete LAURA-SARA model of the configuration;
        ``info["decoupled"]`` for P-PED.

    Raises
    ------
    ValueError
        For a method not in ``METHODS["laura_sara"]``, or where diagonal IM
        has no real solution (eq. 3.37).

    References
    ----------
    Van Vliet (1997), §3.3.4, §3.4.2, §6.2.1-6.2.2, eq. 6.1-6.4.
    """
    _check_method("laura_sara", method)
    meth = gainmethods.get(method)
    p = params or LauraSaraParameters()
    full = laura_sara(theta_L2, theta_S1, theta_S2, theta_S3, params=p)
    if meth.family == "im":
        return _im_sara(method, full, diagonal=diagonal, zeta=zeta, reduction=reduction)
    base = guyan_model(laura_sara(theta_L2, sara="base", params=p), SARA_BASE)
    Lv, m_r = _sara_virtual(p.bodies)
    J = virtual_jacobian(Lv, [theta_S1, theta_S2, theta_S3], degrees=True)
    g = meth.design(base.M, base.K, m_r, J, SARA_JOINTS, variant=meth.variant,
                    matrices=_matrices(diagonal), axially_rigid=False, decouple=decouple,
                    name=method, model=full)
    g.info["decoupled"] = decouple
    return g


def pped_stiff_share(g: GainSet) -> float:
    """Share of the stiff principal direction in a diagonal P-PED gain set (§6.2.1).

    §6.2.1 explains the poor P-PED grid by "the dominance of the stiff
    translational direction in calculating the P-PED gains" and finds good
    damping "in certain SARA configurations [where] the stiff translation
    direction has little effect on the gains calculation".  This measures
    that effect: the stiff direction's contribution to the diagonal joint
    stiffness, ``k_r,s (J_cm^T z_s)^2`` summed over the joints (eq. 3.20,
    3.24 with ``z_s`` the row of ``Z^-1`` of the stiffest direction), over
    ``trace(P)``.  Small values mark the configurations where SARA's base
    reaction lies along the soft direction.

    Parameters
    ----------
    g : GainSet
        From :func:`laura_sara_gains` with ``method="pped"`` (its
        ``info["design"]``).

    Returns
    -------
    float
        In [0, 1]; NaN when ``trace(P)`` is not positive.
    """
    des = g.info["design"]
    Zi = np.linalg.inv(des.Z)
    s = int(np.argmax(des.k_hat))
    stiff_diag = des.k_r_hat[s] * (des.J_cm.T @ Zi[s]) ** 2
    tr = float(np.trace(g.P))
    return float(stiff_diag.sum() / tr) if tr > 0 else float("nan")


def ols_gains(method: str, theta_S1: float, theta_S2: float, theta_S3: float = 0.0, *,
              diagonal: bool = True, zeta: float = IM_ZETA, reduction: float = 0.0,
              params: OLSParameters | None = None) -> GainSet:
    """P-PED_A, P-PED_B or IM gains for the OLS manipulator (§5.2).

    Parameters
    ----------
    method : {"pped_a", "pped_b", "im"}
    theta_S1, theta_S2, theta_S3 : float
        Nominal SARA joint angles (deg).
    diagonal : bool
        Diagonal matrices (default; the thesis presents diagonal IM for OLS,
        §5.2.2).  For P-PED this keeps the diagonal of ``J^T K_r J``.
    zeta : float
        IM damping ratio (:data:`IM_ZETA`).
    reduction : float
        IM frequency reduction; 0 for the simulations (the 7 % of
        :data:`IM_REDUCTION` belongs to the experiments, §3.4.2).
    params : OLSParameters, optional

    Returns
    -------
    GainSet
        With ``model`` the complete OLS model of the configuration.

    References
    ----------
    Van Vliet (1997), §5.2.1-5.2.2, §3.3.4, §3.4.2.
    """
    _check_method("ols", method)
    meth = gainmethods.get(method)
    p = params or OLSParameters()
    angles = (theta_S1, theta_S2, theta_S3)
    full = ols(*angles, params=p)
    if meth.family == "im":
        return _im_sara(method, full, diagonal=diagonal, zeta=zeta, reduction=reduction)
    base = ols(sara="base", params=p)
    Lv, m_r = _sara_virtual(p.bodies)
    J = virtual_jacobian(Lv, angles, degrees=True)
    return meth.design(base.M, base.K, m_r, J, SARA_JOINTS, variant=meth.variant,
                       matrices=_matrices(diagonal), axially_rigid=True,
                       y_index=base.index("y_b")[0], name=method, model=full)


def ols_gain_sets(theta_S1: float, theta_S2: float, theta_S3: float = 0.0, *,
                  methods: Sequence[str] = METHODS["ols"], diagonal: dict | None = None,
                  zeta: float = IM_ZETA, reduction: float = 0.0,
                  params: OLSParameters | None = None) -> dict:
    """:func:`ols_gains` for several methods at one configuration, on one model.

    The same gains as :func:`ols_gains` (method by method), with the OLS
    model of the configuration and the base model assembled once and shared:
    the set-up cost of a sweep over configurations (§5.2) is paid once per
    configuration, not once per method.

    Parameters
    ----------
    theta_S1, theta_S2, theta_S3 : float
        Nominal SARA joint angles (deg).
    methods : sequence of str
        Subset of ``METHODS["ols"]``.
    diagonal : dict, optional
        ``method -> bool`` (diagonal matrices); default diagonal for every
        method, as :func:`ols_gains`.
    zeta, reduction, params
        As :func:`ols_gains`.

    Returns
    -------
    dict
        ``method -> GainSet``.

    References
    ----------
    Van Vliet (1997), §5.2.1-5.2.2, §3.3.4, §3.4.2.
    """
    for meth in methods:
        _check_method("ols", meth)
    diagonal = {} if diagonal is None else diagonal
    p = params or OLSParameters()
    angles = (theta_S1, theta_S2, theta_S3)
    full = ols(*angles, params=p)
    out = {}
    base = Lv = m_r = None
    for name in methods:
        meth = gainmethods.get(name)
        diag = diagonal.get(name, True)
        if meth.family == "im":
            out[name] = _im_sara(name, full, diagonal=diag, zeta=zeta, reduction=reduction)
            continue
        if base is None:
            base = ols(sara="base", params=p)
            Lv, m_r = _sara_virtual(p.bodies)
        J = virtual_jacobian(Lv, angles, degrees=True)
        out[name] = meth.design(base.M, base.K, m_r, J, SARA_JOINTS, variant=meth.variant,
                                matrices=_matrices(diag), axially_rigid=True,
                                y_index=base.index("y_b")[0], name=name, model=full)
    return out


def ols_gain_stacks(theta_S1, theta_S2, theta_S3=0.0, *,
                    methods: Sequence[str] = METHODS["ols"], diagonal: dict | None = None,
                    zeta: float = IM_ZETA, reduction: float = 0.0,
                    params: OLSParameters | None = None) -> dict:
    """:func:`ols_gain_sets` for a stack of configurations at once (§5.2).

    The OLS models of all configurations in one batched assembly
    (:func:`mmlib.models.ols_batch`), the base model and the virtual
    manipulator once, the virtual Jacobians of all configurations at once
    (:func:`mmlib.gains.virtual_jacobian` of the stacked angles) and each
    method's batched design (``gainmethods.get(name).design_batch``:
    :func:`mmlib.gainmethods.design_pped_batch`,
    :func:`mmlib.gainmethods.design_im_batch`).  The same gains as
    :func:`ols_gain_sets` configuration by configuration
    (``tests/test_batched.py``).

    Parameters
    ----------
    theta_S1, theta_S2, theta_S3 : float or array_like
        Nominal SARA joint angles (deg), broadcast to one stack of ``N``.
    methods, diagonal, zeta, reduction, params
        As :func:`ols_gain_sets`.

    Returns
    -------
    dict
        ``method -> GainStack`` (each of ``N`` configurations, with ``model``
        the :class:`mmlib.models.ModelStack`).

    References
    ----------
    Van Vliet (1997), §5.2.1-5.2.2, §3.3.4, §3.4.2.
    """
    for meth in methods:
        _check_method("ols", meth)
    diagonal = {} if diagonal is None else diagonal
    p = params or OLSParameters()
    full = ols_batch(theta_S1, theta_S2, theta_S3, params=p)
    out: dict[str, GainStack] = {}
    base = J = m_r = None
    for name in methods:
        meth = gainmethods.get(name)
        diag = diagonal.get(name, True)
        if meth.family == "im":
            out[name] = _im_sara(name, full, diagonal=diag, zeta=zeta, reduction=reduction,
                                 batch=True)
            continue
        if base is None:
            base = ols(sara="base", params=p)
            Lv, m_r = _sara_virtual(p.bodies)
            J = virtual_jacobian(Lv, full.info["theta_S"], degrees=True)
        out[name] = meth.design_batch(base.M, base.K, m_r, J, SARA_JOINTS, variant=meth.variant,
                                      matrices=_matrices(diag), axially_rigid=True,
                                      y_index=base.index("y_b")[0], name=name, model=full)
    return out


def vs_gains(method: str, system, theta_r: float, *, zeta: float = IM_ZETA) -> GainSet:
    """P-PED_A, P-PED_B or IM gains for a VS manipulator (eq. 5.1-5.3).

    P-PED: the Appendix B optimum for the transverse base direction mapped
    through the one-link virtual manipulator (eq. 5.1-5.2,
    :func:`mmlib.gainmethods.design_pped`).  IM: ``p = J_r omega_e^2``,
    ``d = 2 zeta J_r omega_e`` with ``omega_e`` the first frequency with the
    link locked (eq. 5.3): full IM on the one joint with ``M_rr = [[J_r]]``
    (:func:`mmlib.gainmethods.design_im`, eq. 3.32).

    Parameters
    ----------
    method : {"pped_a", "pped_b", "im"}
    system : str or VSParameters
        ``"VS1"``-``"VS4"`` (Table 5.1) or custom parameters.
    theta_r : float
        Nominal link angle (deg).
    zeta : float
        IM damping ratio (:data:`IM_ZETA`, §5.1.2).

    Returns
    -------
    GainSet
        With ``model`` the VS model ``[y_b, theta_b, theta_r]`` at ``theta_r``.

    References
    ----------
    Van Vliet (1997), §5.1.1-5.1.2, eq. 5.1-5.3, Table 5.1.
    """
    _check_method("vs", method)
    meth = gainmethods.get(method)
    p = VS_SYSTEMS[system] if isinstance(system, str) else system
    full = vs_manipulator(p, theta_r)
    joints = ["theta_r"]
    if meth.family == "im":  # full IM on the one joint with M_rr = [[J_r]] (eq. 5.3)
        return meth.design(full, full.drop(joints), joints, matrices="full", zeta=zeta,
                           reduction=0.0, M_rr=np.array([[p.J_r]]))
    base = vs_manipulator(p, base_only=True)
    Lv = virtual_link_lengths([p.m_r], [p.L_r / 2.0], [p.L_r])
    J = virtual_jacobian(Lv, [theta_r], degrees=True)
    return meth.design(base.M, base.K, p.m_r, J, joints, variant=meth.variant, matrices="full",
                       axially_rigid=True, y_index=base.index("y_b")[0], name=method,
                       model=full)


_RECIPES = {"laura_sara": laura_sara_gains, "ols": ols_gains, "vs": vs_gains}


def gains_for(manipulator: str, method: str, *config, **options) -> GainSet:
    """Gains of ``method`` for ``manipulator`` at a configuration: one entry point.

    Parameters
    ----------
    manipulator : {"laura_sara", "ols", "vs"}
        A key of :data:`METHODS`.
    method : str
        One of ``METHODS[manipulator]``.
    *config
        The configuration, as the recipe takes it: ``theta_L2, theta_S1,
        theta_S2[, theta_S3]`` (:func:`laura_sara_gains`), ``theta_S1,
        theta_S2[, theta_S3]`` (:func:`ols_gains`) or ``system, theta_r``
        (:func:`vs_gains`).
    **options
        Keyword options of that recipe (``diagonal``, ``zeta``,
        ``reduction``, ``params``).

    Returns
    -------
    GainSet

    Raises
    ------
    ValueError
        For an unknown manipulator or a method it does not have, naming the
        valid ones.

    References
    ----------
    Van Vliet (1997), §5.1.2, §5.2.2, §6.2.
    """
    if manipulator not in METHODS:
        names = ", ".join(repr(m) for m in METHODS)
        raise ValueError(f"manipulator must be one of {names}, got {manipulator!r}")
    _check_method(manipulator, method)
    return _RECIPES[manipulator](method, *config, **options)


def im_diagonal_gains(theta_L2: float, s1: float, s2: float, *,
                      reduction: float = IM_REDUCTION, zeta: float = IM_ZETA):
    """Diagonal IM gains for SARA1-SARA2 of the experiments, with the model they act on.

    :func:`laura_sara_gains` ``("im", theta_L2, s1, s2, 0, diagonal=True)``:
    the wrist locked, SARA1 and SARA2 tuned to the first two frequencies with
    SARA locked, reduced by ``reduction`` (§3.4.2, §6.2.2).

    Parameters
    ----------
    theta_L2, s1, s2 : float
        LAURA elbow and SARA shoulder / elbow angles (deg); ``theta_S3 = 0``.
    reduction : float
        Frequency reduction (:data:`IM_REDUCTION`).
    zeta : float
        Damping ratio (:data:`IM_ZETA`).

    Returns
    -------
    model : LinearModel
        LAURA-SARA with the wrist locked (``theta_S3`` dropped).
    P, D : ndarray, shape (2, 2)
        Diagonal gains on ``theta_S1, theta_S2``.

    Raises
    ------
    ValueError
        Where eq. 3.37 has no real solution.

    References
    ----------
    Van Vliet (1997), §3.4.2 (eq. 3.33-3.39), §6.2.2.
    """
    g = laura_sara_gains("im", theta_L2, s1, s2, 0.0, diagonal=True, zeta=zeta,
                         reduction=reduction)
    return g.plant(), g.P, g.D


def laura_sara_grid(theta_L2: float, theta_S1: Sequence[float], theta_S2: Sequence[float], *,
                    wrist: str = "locked", joints: str = "compliant", shape_norm: str = "unit",
                    norm_coords: Sequence[str] | None = ("x_S0", "y_S0", "theta_S0"),
                    params: LauraSaraParameters | None = None,
                    progress: bool | None = None) -> pd.DataFrame:
    """CM, ADM and MIM of LAURA-SARA over ``(theta_S1, theta_S2)`` (Figures 6.7-6.9).

    Parameters
    ----------
    theta_L2 : float
        LAURA elbow angle (deg); LAURA joints held by the compliant gains
        (§6.1).
    theta_S1, theta_S2 : sequence of float
        Grid (deg); ``theta_S3 = 0``.
    wrist : {"locked", "active"}
        ``"locked"`` (default): SARA3 locked at 0 deg as in all experiments
        (§6.1, §3.4.2), so ``q_r = [theta_S1, theta_S2]``; ``"active"``:
        ``q_r`` holds all three SARA joints.
    joints : {"compliant", "rigid"}
        LAURA joint model, see :func:`mmlib.models.laura_sara`.
    shape_norm, norm_coords
        MIM mode scaling (default unit norm at the SARA base, the Table 6.2
        convention); see :func:`mmlib.modal.dominant_mode`.
    params : LauraSaraParameters, optional
    progress : bool, optional
        See :func:`mmlib.maps.evaluate_grid`.

    Returns
    -------
    pandas.DataFrame
        ``laura2_deg`` and the columns of :func:`mmlib.maps.evaluate_grid`.

    References
    ----------
    Van Vliet (1997), §6.1, §6.3.1, Figures 6.7-6.9.
    """
    if wrist == "locked":
        rigid = SARA_JOINTS[:2]
    elif wrist == "active":
        rigid = SARA_JOINTS
    else:
        raise ValueError(f"wrist must be 'locked' or 'active', got {wrist!r}")

    def build(s1, s2):
        m = laura_sara(theta_L2, s1, s2, 0.0, joints=joints, sara="full", params=params)
        return m.drop(["theta_S3"]) if wrist == "locked" else m

    df = evaluate_grid(build, theta_S1, theta_S2, rigid=rigid, base=SARA_BASE,
                       shape_norm=shape_norm, norm_coords=norm_coords, progress=progress)
    df.insert(0, "laura2_deg", float(theta_L2))
    return df
