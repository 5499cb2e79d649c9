"""Where to put the micro-manipulator, and which gains to use: the thesis's second objective.

For a manipulator read from a description file (:mod:`mmlib.manipulator`),
:func:`advise` answers the question of thesis Chapter 1 ("where should the
micro-manipulator be configured for the best active damping, with which
gains") with the thesis's own tools, over a grid of the micro joint angles:

* the locked modes (micro-manipulator locked, §2.4.3) at the nominal
  configuration and the first two locked frequencies at every grid point;
* the gains of each method at every configuration: Impedance Matching
  (eq. 3.32 or eq. 3.33-3.39, tuned to the locked frequencies, §3.4.2) and
  P-PED (§3.3.2-3.3.4: Guyan reduction of the macro-manipulator and the micro
  base onto the base, principal directions, Appendix B optimum, the virtual
  manipulator of eq. 3.8-3.11), designed by the registry's functions
  (:mod:`mmlib.gainmethods`), the same the recipes of :mod:`mmlib.recipes` use;
* the eigenvalue κ of each method (the closed-loop pole carrying the locked
  first mode, eq. 4.17-4.18, :func:`mmlib.kappa.kappa_from_poles`);
* the three prediction maps (CM, ADM, MIM, §4.1-4.3);
* each map's pick (its maximum) with the κ it would give and its *regret*
  (best κ on the grid minus κ at the pick), and the κ-best configurations;
* the attainable bound: the ``bound`` hook, by default none (the report
  prints ``bound: not available``); :func:`decentralised_pd_bound` is the
  built-in one (the largest κ decentralised joint PD reaches,
  :func:`mmlib.bounds.damping_bound`, at each method's κ-best configuration
  and at the MIM's pick, with each method's κ as a fraction of it), used by
  ``python -m mmlib advise`` unless ``--no-bound``.

Configurations the method cannot trust are flagged, never silently used:
``im_no_real_gains`` (eq. 3.37 has no real solution), ``unstable`` (a
closed-loop pole in the right half plane), ``no_dominant_pole`` (no
oscillatory pole carries the locked first mode).  A micro-manipulator heavier
than the macro-manipulator is reported as a warning (Impedance Matching
assumes "a micro-manipulator which is much smaller than the
macro-manipulator", §3.4.1).

References
----------
Van Vliet (1997), §3.3.2-3.3.4, §3.4.1-3.4.2, §4.1-4.4, Chapter 5 (the maps
judged against κ), §6.2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from . import bounds, gainmethods, grids, kappa, maps
from .gains import GainSet, closed_loop, virtual_jacobian, virtual_link_lengths
from .manipulator import Description
from .modal import guyan_model, modes
from .progress import Progress

__all__ = [
    "METHODS",
    "VARIANTS",
    "METHOD_NAMES",
    "check_methods",
    "fixed_quantities",
    "configuration_maps",
    "rank_picks",
    "grid_configurations",
    "json_number",
    "description_warnings",
    "FLAGS",
    "BoundHook",
    "BOUND_AT",
    "decentralised_pd_bound",
    "Advice",
    "grid_axes",
    "design_gains",
    "configuration_kappa",
    "advise",
    "report",
    "summary",
    "write",
]

#: Gain methods a description's ``[design] methods`` lists: Impedance Matching and P-PED
#: (Chapter 3; :data:`mmlib.gainmethods.DESIGN_METHODS`).
METHODS = gainmethods.DESIGN_METHODS
#: P-PED with its variant named, as the thesis's Chapter 5 tables name the methods behind an
#: axially rigid link (§3.3.4, §5.2.2: P-PED_A, P-PED_B): ``pped_a`` is ``pped`` with
#: ``[design.pped] variant = "A"`` whatever the file says, ``pped_b`` with ``"B"``.
VARIANTS = {n: m.variant for n, m in gainmethods.METHODS.items() if m.base == "axially_rigid"}
#: Every method name :func:`design_gains` accepts: the registry's (:mod:`mmlib.gainmethods`).
METHOD_NAMES = gainmethods.names()
#: Per-configuration flags (``flag`` column; ``ok`` where none applies).
FLAGS = ("ok", "im_no_real_gains", "unstable", "no_dominant_pole")
#: ``bound(description, kappa_table, picks) -> dict | None``: the attainable-κ hook
#: (``picks`` is :attr:`Advice.picks`).  The dict carries ``kappa_per_s`` (1/s) and
#: ``label`` (what the bound is), and may carry ``note`` and ``configurations`` (the
#: per-configuration rows :func:`decentralised_pd_bound` returns); ``None`` means not
#: available.  :func:`advise` uses none unless given one; :func:`decentralised_pd_bound`
#: is the built-in hook.
BoundHook = Callable[[Description, pd.DataFrame, pd.DataFrame], "dict | None"]


# --------------------------------------------------------------------------
# grid and gains
# --------------------------------------------------------------------------
def grid_axes(desc: Description, step_deg: float = 15.0) -> dict[str, np.ndarray]:
    """Grid angles (deg) of each micro joint whose range has non-zero width.

    ``low, low + step, ...`` up to ``high``; a full-circle range drops ``high``
    (it is ``low`` again), as the thesis's 15 deg OLS grid (-180..165, §5.2.1):
    :func:`mmlib.grids.span`, the compendium's one ±180° convention.

    Raises
    ------
    ValueError
        For a non-positive step, or more than two joints to grid (the maps
        and the κ surface are at most two-dimensional; give the others a
        zero-width ``range_deg``).
    """
    if not (math.isfinite(step_deg) and step_deg > 0):
        raise ValueError(f"grid step must be a positive number of degrees, got {step_deg!r}")
    joints = desc.grid_joints
    if len(joints) > 2:
        names = ", ".join(j.name for j in joints)
        raise ValueError(f"{desc.file}: [micro.joint] key 'range_deg': {len(joints)} joints "
                         f"({names}) have a range; advise grids at most two (give the others "
                         f"range_deg = [a, a])")
    return {j.name: grids.span(*j.range_deg, step_deg) for j in joints}


def grid_configurations(desc: Description, step_deg: float = 15.0,
                        axes: Mapping[str, Sequence[float]] | None = None
                        ) -> tuple[list[str], list[dict]]:
    """The gridded joints' names and every configuration of the grid (``{name: deg}``).

    ``axes`` gives the angles per gridded joint explicitly; otherwise
    :func:`grid_axes` with ``step_deg``.  Every configuration is range-checked.

    Raises
    ------
    ValueError
        For axes that are not exactly the gridded joints, or an angle outside a
        joint's range (naming the joint).
    """
    names = [j.name for j in desc.grid_joints]
    if axes is None:
        ax = grid_axes(desc, step_deg)
    else:
        ax = {k: np.asarray(v, float) for k, v in axes.items()}
        if sorted(ax) != sorted(names):
            raise ValueError(f"axes must give exactly the gridded joints {names}, got {list(ax)}")
    configs = [dict()]
    for n in names:
        configs = [dict(c, **{n: float(a)}) for c in configs for a in ax[n]]
    for c in configs:
        desc.micro_angles(c)  # range check (raises naming the joint)
    return names, configs


@dataclass
class _Fixed:
    """Quantities that do not depend on the micro configuration (computed once)."""

    base_M: np.ndarray | None = None
    base_K: np.ndarray | None = None
    y_index: int = 0
    Lv: np.ndarray | None = None
    m_r: float = 0.0
    base_angle_deg: float = 0.0


def check_methods(desc: Description, methods: Sequence[str]) -> tuple:
    """The method names, checked: known (:data:`METHOD_NAMES`) and designable on ``desc``.

    Raises
    ------
    ValueError
        Naming the method: unknown, or a P-PED variant (``pped_a``, ``pped_b``)
        on a description without an axially rigid link (the variants are the
        two ways of handling the infinitely stiff axial direction, §3.3.4).
    """
    out = tuple(methods)
    for m in out:
        gainmethods.get(m)  # raises naming the registry's methods
        if gainmethods.get(m).base == "axially_rigid" and not desc.axially_rigid:
            raise ValueError(f"{desc.file}: method {m!r}: P-PED variants A and B are for an "
                             "axially rigid link (§3.3.4); use 'pped' (variant 'both')")
    return out


def fixed_quantities(desc: Description, pped: bool = True) -> _Fixed:
    """What :func:`design_gains` needs that does not depend on the micro configuration.

    Build it once and pass it as ``fixed=`` for a grid (speed only); ``pped``
    also builds P-PED's reduced base model (§3.3.4).
    """
    f = _Fixed()
    jt = desc.joints
    f.Lv = virtual_link_lengths([j.mass_kg for j in jt], [j.r_cg_m for j in jt],
                                [j.length_m for j in jt])
    f.m_r = desc.micro_mass_kg
    if pped:
        base = desc.model(micro="base")
        qb = desc.base_coordinates
        if base.names != qb:  # macro coordinates beyond the base: Guyan (§3.3.4)
            base = guyan_model(base, qb)
        f.base_M, f.base_K = base.M, base.K
        f.y_index = base.index(f"y_{desc.base.name}")[0]
        if not desc.axially_rigid:
            f.base_angle_deg = math.degrees(desc.model(micro="base").frames[desc.base.name].angle)
    return f


def design_gains(desc: Description, method: str, micro_deg: Mapping[str, float] | None = None, *,
                 full=None, locked=None, fixed: _Fixed | None = None) -> GainSet:
    """Gains of ``method`` at a micro configuration, with the model they act on.

    Builds the models (and, for P-PED, the reduced base and the virtual
    manipulator's Jacobian) and designs with the registry's function of the
    method, ``mmlib.gainmethods.get(method).design``
    (:func:`mmlib.gainmethods.design_im`, :func:`mmlib.gainmethods.design_pped`),
    the same functions the recipes of :mod:`mmlib.recipes` use.

    Parameters
    ----------
    desc : Description
    method : {"im", "pped", "pped_a", "pped_b"}
        ``"im"``: :attr:`Design.im_matrices` ``"diagonal"`` tunes the first
        two micro joints to the first two locked frequencies (eq. 3.33-3.39)
        and locks the others; ``"full"`` tunes all joints to the first
        (eq. 3.32); both reduce the frequencies by ``im_reduction`` (§3.4.2).
        ``"pped"``: base model (macro plus micro base body) Guyan-reduced onto
        the base, decoupled, Appendix B per direction (variant ``"both"``, or
        the description's ``"A"`` / ``"B"`` behind an axially rigid link),
        eq. 3.24 and 3.20 through the virtual manipulator (eq. 3.8-3.11).
        ``"pped_a"`` / ``"pped_b"``: P-PED with the registry's variant of that
        name (:data:`VARIANTS`).
    micro_deg : mapping, optional
        Micro joint angles by name (deg).
    full, locked, fixed
        Models and fixed quantities already built (speed only).

    Returns
    -------
    GainSet
        ``model`` the complete model, micro-manipulator free.

    Raises
    ------
    ValueError
        For an unknown method, or where diagonal IM has no real solution
        (eq. 3.37).

    References
    ----------
    Van Vliet (1997), §3.3.2-3.3.4, §3.4.1-3.4.2, eq. 3.20-3.39.
    """
    d = desc.design
    check_methods(desc, [method])
    meth = gainmethods.get(method)
    full = desc.model(micro_deg) if full is None else full
    q = desc.micro_coordinates
    if meth.family == "im":
        locked = desc.model(micro_deg, micro="locked") if locked is None else locked
        return meth.design(full, locked, q, matrices=d.im_matrices, zeta=d.im_zeta,
                           reduction=d.im_reduction)
    f = fixed_quantities(desc) if fixed is None or fixed.base_M is None else fixed
    J = virtual_jacobian(f.Lv, desc.micro_angles(micro_deg), base_angle=f.base_angle_deg,
                         degrees=True)
    # the method's own variant (pped_a: A, pped_b: B; pped: both); behind an axially rigid
    # link plain "pped" takes the description's [design.pped] variant
    variant = (d.pped_variant if desc.axially_rigid and meth.base != "axially_rigid"
               else meth.variant)
    return meth.design(f.base_M, f.base_K, f.m_r, J, q, variant=variant,
                       matrices=d.pped_matrices, axially_rigid=desc.axially_rigid,
                       y_index=f.y_index, name=method, model=full)


def configuration_kappa(gs: GainSet) -> dict:
    """Eigenvalue κ of one gain set (eq. 4.17-4.18), with its flag.

    The reading ``"first_mode"`` of :data:`mmlib.kappa.READINGS`.

    Returns
    -------
    dict
        ``kappa_per_s`` (the pole carrying the locked first mode), ``freq_hz``
        and ``zeta`` of that pole, ``stable``, ``flag`` (``"ok"``,
        ``"unstable"`` or ``"no_dominant_pole"``).
    """
    m = gs.plant()
    cl = closed_loop(m.M, m.K, gs.P, gs.D, m.index(gs.joints), m.C)
    stable = cl.stable  # not unstable under the one tolerance of mmlib.closedloop
    try:
        pk = kappa.reading(cl, m.M, m.K, "first_mode")
    except ValueError:
        return dict(kappa_per_s=np.nan, freq_hz=np.nan, zeta=np.nan, stable=stable,
                    flag="no_dominant_pole")
    return dict(kappa_per_s=pk.kappa, freq_hz=pk.freq_hz, zeta=pk.zeta, stable=stable,
                flag="ok" if stable else "unstable")


# --------------------------------------------------------------------------
# the advice
# --------------------------------------------------------------------------
@dataclass
class Advice:
    """What :func:`advise` found (tidy tables; angles in degrees).

    Attributes
    ----------
    description : Description
    methods : tuple of str
    grid_joints : list of str
        Names of the gridded micro joints (column ``<name>_deg`` in the tables).
    locked_modes : DataFrame
        ``mode, freq_hz`` and the mode shape at the base coordinates, micro
        locked at the nominal configuration.
    kappa : DataFrame
        Per configuration and method: joint angles, ``method, kappa_per_s,
        freq_hz, zeta, stable, flag``, the locked ``mode1_hz, mode2_hz``.
    gains : DataFrame
        Per configuration and method: ``joint_row, joint_col, P_Nm_per_rad,
        D_Nms_per_rad`` (non-zero entries; empty where flagged).
    maps : DataFrame
        Per configuration: ``cm, adm, mim`` and normalised ``*_norm``.
    picks : DataFrame
        Per map and method: the map's pick, κ there, the best κ, ``regret_per_s``.
    best : DataFrame
        Per method the three κ-best configurations.
    bound : dict or None
        From the ``bound`` hook; ``None``: not available.
    warnings : list of str
    """

    description: Description
    methods: tuple
    grid_joints: list
    locked_modes: pd.DataFrame
    kappa: pd.DataFrame
    gains: pd.DataFrame
    maps: pd.DataFrame
    picks: pd.DataFrame
    best: pd.DataFrame
    bound: dict | None = None
    warnings: list = field(default_factory=list)

    @property
    def angle_columns(self) -> list[str]:
        return [f"{n}_deg" for n in self.grid_joints]


def description_warnings(desc: Description) -> list[str]:
    """Warnings about a description as a whole (a micro-manipulator heavier than the macro, §3.4.1)."""
    out = []
    macro = desc.macro_mass_kg + desc.base.mass_kg
    if desc.micro_mass_kg > macro:
        out.append(f"micro-manipulator links ({desc.micro_mass_kg:.3g} kg) are heavier than the "
                   f"macro-manipulator and micro base ({macro:.3g} kg): Impedance Matching "
                   "assumes a micro-manipulator much smaller than the macro-manipulator "
                   "(§3.4.1); treat its gains and κ with care")
    return out


def advise(desc: Description, *, methods: Sequence[str] | None = None, step_deg: float = 15.0,
           axes: Mapping[str, Sequence[float]] | None = None, bound: BoundHook | None = None,
           n_modes: int = 4, top: int = 3, progress=None) -> Advice:
    """Locked modes, gains, κ, maps, picks and regret over the micro joint grid.

    Parameters
    ----------
    desc : Description
        From :func:`mmlib.manipulator.load`; the macro configuration is the
        file's (see :meth:`Description.with_macro`).
    methods : sequence of {"im", "pped"}, optional
        Default the file's ``[design] methods``.
    step_deg : float
        Grid step (:func:`grid_axes`).
    axes : mapping, optional
        Explicit grid angles (deg) per gridded joint name, instead of ``step_deg``.
    bound : callable, optional
        The attainable-bound hook (:data:`BoundHook`, e.g.
        :func:`decentralised_pd_bound`); called once with the description,
        the κ table and the picks.  Not given (the default): ``bound`` is
        ``None`` and the report says ``bound: not available``.
    n_modes : int
        Locked modes reported.
    top : int
        κ-best configurations kept per method.
    progress : file-like or False, optional
        Progress lines (:class:`mmlib.progress.Progress`; default the terminal).

    Returns
    -------
    Advice

    References
    ----------
    Van Vliet (1997), §3.3-3.4 (gains), §4.1-4.4 (maps, κ), Chapters 5-6.
    """
    methods = check_methods(desc, desc.design.methods if methods is None else methods)
    gnames, configs = grid_configurations(desc, step_deg, axes)

    # nominal locked modes
    nominal = desc.model(micro="locked")
    mr = modes(nominal)
    qb = desc.base_coordinates
    lm = []
    for k in range(min(n_modes, len(mr.freq_hz))):
        shape = mr.shape(k, qb, sign=f"y_{desc.base.name}")
        lm.append(dict(mode=k + 1, freq_hz=float(mr.freq_hz[k]),
                       **{f"shape_{c}": float(v) for c, v in zip(qb, shape)}))

    fixed = fixed_quantities(desc, pped=any(gainmethods.get(m).family == "pped" for m in methods))
    krows, grows, mrows = [], [], []
    bar = Progress(f"advise {desc.name}", len(configs), stream=progress)
    for c in configs:
        ang = {f"{n}_deg": c[n] for n in gnames}
        full = desc.model(c)
        locked = desc.model(c, micro="locked")
        f_locked = modes(locked).freq_hz
        lock_cols = dict(mode1_hz=float(f_locked[0]),
                         mode2_hz=float(f_locked[1]) if len(f_locked) > 1 else np.nan)
        for meth in methods:
            try:
                gs = design_gains(desc, meth, c, full=full, locked=locked, fixed=fixed)
            except ValueError:
                krows.append(dict(ang, method=meth, kappa_per_s=np.nan, freq_hz=np.nan,
                                  zeta=np.nan, stable=False, flag="im_no_real_gains",
                                  **lock_cols))
                continue
            krows.append(dict(ang, method=meth, **configuration_kappa(gs), **lock_cols))
            for i, a in enumerate(gs.joints):
                for j, b in enumerate(gs.joints):
                    if gs.P[i, j] != 0 or gs.D[i, j] != 0:
                        grows.append(dict(ang, method=meth, joint_row=a, joint_col=b,
                                          P_Nm_per_rad=float(gs.P[i, j]),
                                          D_Nms_per_rad=float(gs.D[i, j])))
        mrows.append(dict(ang, **configuration_maps(desc, full)))
        bar.step()
    kt = pd.DataFrame(krows)
    mt = pd.DataFrame(mrows)
    for c in ("cm", "adm", "mim"):
        mt[c + "_norm"] = maps.normalise(mt[c].to_numpy())
    gt = pd.DataFrame(grows, columns=[f"{n}_deg" for n in gnames]
                      + ["method", "joint_row", "joint_col", "P_Nm_per_rad", "D_Nms_per_rad"])
    cols = [f"{n}_deg" for n in gnames]
    picks, best = rank_picks(kt, mt, cols, methods, top)
    out = Advice(desc, methods, gnames, pd.DataFrame(lm), kt, gt, mt, picks, best,
                 warnings=description_warnings(desc))
    if bound is not None:
        out.bound = bound(desc, kt, picks)
    return out


def configuration_maps(desc: Description, full) -> dict:
    """CM, ADM and MIM of one configuration (§4.1-4.3, :func:`mmlib.maps.prediction_maps`).

    ``full`` is ``desc.model(config)``; ``q_r`` the description's map
    coordinates (``[design] map_joints``, default every micro joint), the
    others dropped; the base its base coordinates, which also normalise.
    """
    map_q = desc.map_coordinates
    drop = [q for q in desc.micro_coordinates if q not in map_q]
    mm = full.drop(drop) if drop else full
    qb = desc.base_coordinates
    return maps.prediction_maps(mm, map_q, qb, norm_coords=qb)


def rank_picks(kt: pd.DataFrame, mt: pd.DataFrame, cols: list[str], methods, top: int):
    """Each map's pick with κ there and its regret, and each method's ``top`` κ-best.

    Parameters
    ----------
    kt : DataFrame
        Per configuration and method: ``cols``, ``method``, ``kappa_per_s``,
        ``flag`` (only ``"ok"`` rows compete for best).
    mt : DataFrame
        Per configuration: ``cols`` and ``cm, adm, mim``.
    cols : list of str
        Configuration columns.
    methods : sequence of str
    top : int

    Returns
    -------
    picks, best : DataFrame
        ``picks``: per method and map, the map's maximum (first of ties in
        grid order), ``kappa_per_s`` there, ``flag``, ``kappa_best_per_s``
        and ``regret_per_s`` (best minus κ at the pick).  ``best``: per
        method the ``top`` κ-best configurations with ``rank``.
    """
    picks, best = [], []
    for meth in methods:
        km = kt[(kt.method == meth) & (kt.flag == "ok")]
        if km.empty:
            continue
        kbest = float(km.kappa_per_s.max())
        for r, (_, row) in enumerate(km.nlargest(top, "kappa_per_s").iterrows()):
            best.append(dict({c: row[c] for c in cols}, method=meth, rank=r + 1,
                             kappa_per_s=float(row.kappa_per_s)))
        for mp in ("cm", "adm", "mim"):
            ranked = mt.sort_values(mp, ascending=False, kind="stable")
            pick = ranked.iloc[0]
            sel = np.ones(len(kt), bool)
            for c in cols:
                sel &= np.isclose(kt[c].to_numpy(float), float(pick[c]))
            at = kt[sel & (kt.method == meth).to_numpy()]
            k_at = float(at.kappa_per_s.iloc[0]) if len(at) else np.nan
            flag = str(at.flag.iloc[0]) if len(at) else "missing"
            picks.append(dict({c: float(pick[c]) for c in cols}, map=mp, method=meth,
                              kappa_per_s=k_at, flag=flag, kappa_best_per_s=kbest,
                              regret_per_s=kbest - k_at))
    return pd.DataFrame(picks), pd.DataFrame(best)


# --------------------------------------------------------------------------
# the attainable bound (decentralised joint PD, mmlib.bounds)
# --------------------------------------------------------------------------
#: Where :func:`decentralised_pd_bound` evaluates the bound by default: ``"best"``
#: each method's κ-best configuration, ``"mim"`` the MIM's pick (the map the thesis
#: recommends, §4.3, Chapter 5); ``"cm"``, ``"adm"`` are also accepted.
BOUND_AT = ("best", "mim")


def _is_diagonal(A) -> bool:
    A = np.asarray(A, float)
    return bool(np.all(A == np.diag(np.diag(A))))


def _bound_joints(desc: Description) -> tuple[list[str], list[str]]:
    """The bound's joints and locked joints: IM's (eq. 3.33-3.39 diagonal: the first two
    micro joints, the others locked; eq. 3.32 full: all micro joints)."""
    q = desc.micro_coordinates
    if desc.design.im_matrices == "diagonal":
        return list(q[:2]), list(q[2:])
    return list(q), []


def decentralised_pd_bound(desc: Description, kappa_table: pd.DataFrame, picks: pd.DataFrame,
                           *, at: Sequence[str] = BOUND_AT, **options) -> dict | None:
    """The built-in bound hook: the largest κ decentralised joint PD reaches.

    At each configuration of ``at`` (:data:`BOUND_AT`: every method's
    κ-best configuration and the MIM's pick), :func:`mmlib.bounds.damping_bound`
    maximises the eigenvalue κ (eq. 4.17-4.18, the same first-mode rule as the
    κ table) over diagonal ``P >= 0``, ``D >= 0`` on Impedance Matching's
    joints (diagonal IM: the first two micro joints, the others locked as IM
    locks them; full IM: all micro joints), on the model with those joints
    free.  The gains of every method that are decentralised on the same
    joints (IM's diagonal gains; P-PED's where diagonal on the same joints)
    are starts, so at that configuration the bound is never below their κ;
    a method with coupled gains or other joints (full P-PED, P-PED on a
    locked wrist joint) is not a start and can exceed it.  The search is a
    compass search from those starts and the reference multiples of
    :data:`mmlib.bounds.DEFAULT_STARTS`: the best found, not a proof of
    optimality (κ is not concave in the gains).

    Parameters
    ----------
    desc : Description
    kappa_table : DataFrame
        :attr:`Advice.kappa`.
    picks : DataFrame
        :attr:`Advice.picks`.
    at : sequence of {"best", "cm", "adm", "mim"}
        Where to evaluate.
    **options
        Search options of :func:`mmlib.bounds.damping_bound` (``objective``,
        ``max_iter``, ``min_step``, ...); default its defaults, except ``objective``:
        ``"first_mode"``, the κ table's rule, unless given.  With an
        ``objective`` other than ``"first_mode"`` the methods' κ are taken by
        the same rule (not from the κ table), so the fractions compare like
        with like.

    Returns
    -------
    dict or None
        ``kappa_per_s`` (the largest bound over the evaluated
        configurations), ``label``, ``note``, ``joints``, ``locked``,
        ``objective`` and ``configurations``: per configuration ``where``
        (e.g. ``["im best", "mim pick"]``), the joint angles ``<name>_deg``,
        ``kappa_bound_per_s``, ``P_Nm_per_rad``, ``D_Nms_per_rad`` (the
        diagonals reaching it), ``from_start``, and per method ``methods``:
        ``kappa_per_s``, ``flag`` (the κ table's), ``fraction`` (κ / bound),
        ``start`` (its gains were a start).  ``None`` where no configuration is usable.

    References
    ----------
    Van Vliet (1997), §3.3-3.4 (joint PD), §4.1-4.4 (maps, κ), Chapter 7.
    """
    for w in at:
        if w not in ("best", "cm", "adm", "mim"):
            raise ValueError(f"at must name 'best', 'cm', 'adm' or 'mim', got {w!r}")
    gnames = [j.name for j in desc.grid_joints]
    methods = list(dict.fromkeys(kappa_table.method)) if len(kappa_table) else []
    places: list[tuple[str, dict]] = []
    for w in at:
        if w == "best":
            for m in methods:
                km = kappa_table[(kappa_table.method == m) & (kappa_table.flag == "ok")]
                if len(km):
                    r = km.loc[km.kappa_per_s.idxmax()]
                    places.append((f"{m} best", {n: float(r[f"{n}_deg"]) for n in gnames}))
        elif len(picks):
            r = picks[picks["map"] == w]
            if len(r):
                places.append((f"{w} pick", {n: float(r.iloc[0][f"{n}_deg"]) for n in gnames}))
    merged: dict[tuple, list] = {}
    for label, c in places:
        key = tuple(c[n] for n in gnames)
        merged.setdefault(key, [c, []])[1].append(label)
    if not merged:
        return None
    joints, locked = _bound_joints(desc)
    options = dict(options)
    objective = options.setdefault("objective", "first_mode")  # the κ table's rule
    rows = []
    for c, where in merged.values():
        full = desc.model(c)
        plant = full.drop(locked) if locked else full
        sel = np.ones(len(kappa_table), bool)
        for n in gnames:
            sel &= np.isclose(kappa_table[f"{n}_deg"].to_numpy(float), c[n])
        starts, meth = [], {}
        for m in methods:
            at_m = kappa_table[sel & (kappa_table.method == m).to_numpy()]
            k_m = float(at_m.kappa_per_s.iloc[0]) if len(at_m) else np.nan
            start = False
            if len(at_m) and at_m.flag.iloc[0] == "ok":
                gs = design_gains(desc, m, c, full=full)
                if objective != "first_mode":  # the method's κ by the bound's rule
                    gp = gs.plant()
                    try:
                        k_m = kappa.kappa_from_poles(gs.closed_loop(), gp.M, gp.K,
                                                     dominant=objective).kappa
                    except ValueError:
                        k_m = np.nan
                if (list(gs.joints) == joints and list(gs.locked) == locked
                        and _is_diagonal(gs.P) and _is_diagonal(gs.D)):
                    starts.append((gs.P, gs.D))
                    start = True
            meth[m] = dict(kappa_per_s=k_m, flag=str(at_m.flag.iloc[0]) if len(at_m)
                           else "missing", start=start)
        b = bounds.damping_bound(plant, joints, starts=starts, **options)
        kb = float(b.kappa) if math.isfinite(b.kappa) else np.nan
        for v in meth.values():
            v["fraction"] = v["kappa_per_s"] / kb if math.isfinite(kb) and kb > 0 else np.nan
        rows.append(dict(where=where, **{f"{n}_deg": c[n] for n in gnames},
                         kappa_bound_per_s=kb, P_Nm_per_rad=np.diag(b.P).tolist(),
                         D_Nms_per_rad=np.diag(b.D).tolist(), from_start=bool(b.from_start),
                         methods=meth))
    finite = [r["kappa_bound_per_s"] for r in rows if math.isfinite(r["kappa_bound_per_s"])]
    if not finite:
        return None
    jn = ", ".join(q.removeprefix("theta_") for q in joints)
    places = list(dict.fromkeys(w for r in rows for w in r["where"]))
    places_txt = ", ".join(places[:-1]) + (" and " if len(places) > 1 else "") + places[-1]
    note = (f"largest eigenvalue kappa ({objective} pole) found by mmlib.bounds.damping_bound over "
            f"diagonal P >= 0, D >= 0 on {jn}"
            + (f" ({', '.join(q.removeprefix('theta_') for q in locked)} locked, as in IM)"
               if locked else "")
            + f", at the {places_txt} configurations; a search from the decentralised gains of the methods "
            "(starts: never below their kappa) and reference multiples, not a proof of "
            "optimality; methods with coupled gains or other joints are not starts and can "
            "exceed it")
    return _plain(dict(kappa_per_s=max(finite),
                       label=f"decentralised joint PD on {jn} (best of {len(rows)} "
                             f"configuration{'s' if len(rows) > 1 else ''})",
                       note=note, joints=joints, locked=locked, objective=objective,
                       configurations=rows))


def _plain(x):
    """JSON-safe copy: numpy scalars to Python, non-finite floats to ``None``."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    return x


# --------------------------------------------------------------------------
# output
# --------------------------------------------------------------------------
def _where(row, cols) -> str:
    if not cols:
        return "nominal"
    return ", ".join(f"{c[:-4]} {row[c]:g}" for c in cols) + " deg"


def json_number(v) -> float | None:
    """A float for JSON: ``None`` where it is not finite (the reports' missing value)."""
    v = float(v)
    return None if not math.isfinite(v) else v


_num = json_number


def summary(adv: Advice) -> dict:
    """The report's facts as plain data (``--json``)."""
    d = adv.description
    cols = adv.angle_columns
    kt = adv.kappa
    counts = {m: {f: int(((kt.method == m) & (kt.flag == f)).sum()) for f in FLAGS}
              for m in adv.methods}
    nominal = {}
    for m in adv.methods:
        try:
            g = design_gains(d, m)
            nominal[m] = dict(joints=list(g.joints), P_Nm_per_rad=g.P.tolist(),
                              D_Nms_per_rad=g.D.tolist())
        except ValueError as exc:
            nominal[m] = dict(error=str(exc))
    return dict(
        manipulator=d.name, file=d.file, methods=list(adv.methods),
        coordinates=d.coordinates(), base=d.base_coordinates, micro=d.micro_coordinates,
        grid={n: sorted(set(kt[f"{n}_deg"].tolist())) for n in adv.grid_joints},
        configurations=int(len(adv.maps)),
        locked_modes=[{k: _num(v) if k != "mode" else int(v) for k, v in r.items()}
                      for r in adv.locked_modes.to_dict("records")],
        nominal_gains=nominal,
        flags=counts,
        kappa_stats={m: _stats(kt[(kt.method == m) & (kt.flag == "ok")].kappa_per_s)
                     for m in adv.methods},
        best=[{k: (_num(v) if k not in ("method",) else v) for k, v in r.items()}
              for r in adv.best.to_dict("records")],
        picks=[{k: (_num(v) if k not in ("map", "method", "flag") else v) for k, v in r.items()}
               for r in adv.picks.to_dict("records")],
        recommendation=_recommendation(adv, cols),
        bound=adv.bound,
        warnings=list(adv.warnings),
    )


def _stats(k: pd.Series) -> dict | None:
    """``min, mean, max`` (1/s) of the usable configurations' κ; ``None`` if there are none."""
    if k.empty:
        return None
    return dict(min_per_s=float(k.min()), mean_per_s=float(k.mean()), max_per_s=float(k.max()))


def _recommendation(adv: Advice, cols) -> dict | None:
    b = adv.best
    if b.empty:
        return None
    r = b.sort_values("kappa_per_s", ascending=False).iloc[0]
    return dict({c: float(r[c]) for c in cols}, method=str(r.method),
                kappa_per_s=float(r.kappa_per_s))


def _k(x) -> str:
    """Three decimals (κ, Hz), without a ``-0.000`` for a rounding-level negative value."""
    t = f"{float(x):.3f}"
    return "0.000" if t == "-0.000" else t


def report(adv: Advice) -> str:
    """A short printed report: modes, nominal gains, κ, maps' picks, recommendation, bound."""
    s = summary(adv)
    d = adv.description
    cols = adv.angle_columns
    lines = [f"{d.name} ({d.file}): {len(s['coordinates'])} coordinates, micro joints "
             f"{', '.join(j.name for j in d.joints)}"]
    for w in adv.warnings:
        lines.append(f"warning: {w}")
    lines.append("locked modes (micro locked, nominal): " + ", ".join(
        f"{r['mode']}: {_k(r['freq_hz'])} Hz" for r in s["locked_modes"]))
    for m, g in s["nominal_gains"].items():
        if "error" in g:
            lines.append(f"gains {m} at nominal: none ({g['error']})")
            continue
        P = np.diag(g["P_Nm_per_rad"])
        D = np.diag(g["D_Nms_per_rad"])
        lines.append(f"gains {m} at nominal: diag P = "
                     + " ".join(f"{x:.4g}" for x in P) + " Nm/rad, diag D = "
                     + " ".join(f"{x:.4g}" for x in D) + " Nms/rad")
    grid = ", ".join(f"{n} {len(v)} angles" for n, v in s["grid"].items()) or "nominal only"
    lines.append(f"grid: {grid} ({s['configurations']} configurations)")
    for m in adv.methods:
        st = s["kappa_stats"][m]
        flagged = {f: n for f, n in s["flags"][m].items() if f != "ok" and n}
        fl = ("; flagged " + ", ".join(f"{n} {f}" for f, n in flagged.items())) if flagged else ""
        if st is None:
            lines.append(f"kappa {m}: no configuration usable{fl}")
        else:
            lines.append(f"kappa {m}: min {_k(st['min_per_s'])}, mean {_k(st['mean_per_s'])}, "
                         f"max {_k(st['max_per_s'])} 1/s{fl}")
    for m in adv.methods:
        bm = adv.best[adv.best.method == m] if not adv.best.empty else adv.best
        if len(bm):
            lines.append(f"best {m}: " + "; ".join(
                f"{_where(r, cols)} kappa {_k(r.kappa_per_s)}" for _, r in bm.iterrows()))
    if not adv.picks.empty:
        for mp in ("cm", "adm", "mim"):
            pm = adv.picks[adv.picks["map"] == mp]
            r0 = pm.iloc[0]
            lines.append(f"{mp} pick {_where(r0, cols)}: " + ", ".join(
                f"{r.method} kappa {_k(r.kappa_per_s)} (regret {_k(r.regret_per_s)})"
                for _, r in pm.iterrows()))
    rec = s["recommendation"]
    if rec is None:
        lines.append("recommendation: none (every configuration flagged)")
    else:
        lines.append(f"recommendation: {_where(rec, cols)} with {rec['method']} "
                     f"(kappa {_k(rec['kappa_per_s'])} 1/s)")
    if adv.bound is None:
        lines.append("bound: not available")
    else:
        b = adv.bound
        lines.append(f"bound: {b.get('label', 'attainable')} kappa {_k(b['kappa_per_s'])} 1/s")
        for r in b.get("configurations", ()):
            kb = r["kappa_bound_per_s"]
            txt = ", ".join(
                f"{m} " + (f"none ({v['flag']})" if v['kappa_per_s'] is None
                           else _k(v['kappa_per_s']))
                + ("" if v["fraction"] is None else f" ({v['fraction']:.3f} of it")
                + ("" if v["fraction"] is None else (")" if v["start"] else ", not a start)"))
                for m, v in r["methods"].items())
            lines.append(f"bound at {' = '.join(r['where'])} {_where(r, cols)}: kappa "
                         + ("none" if kb is None else f"{_k(kb)} 1/s")
                         + (f"; {txt}" if txt else ""))
        if b.get("note"):
            lines.append(f"bound note: {b['note']}")
    return "\n".join(lines)


def write(adv: Advice, out: Path | str) -> list[Path]:
    """Tidy CSVs and PNGs (κ surface or curve per method, the three maps) into ``out``.

    Returns the files written: ``kappa.csv``, ``gains.csv``, ``maps.csv``,
    ``picks.csv``, ``best.csv``, ``locked_modes.csv``, ``kappa.png``, ``maps.png``.
    """
    import matplotlib
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for nm in ("kappa", "gains", "maps", "picks", "best", "locked_modes"):
        p = out / f"{nm}.csv"
        getattr(adv, nm).to_csv(p, index=False)
        files.append(p)
    cols = adv.angle_columns
    if cols:
        with matplotlib.rc_context({"figure.dpi": 100}):
            for name, panels in (("kappa", [(gainmethods.label(m), adv.kappa[adv.kappa.method == m],
                                             "kappa_per_s")
                                            for m in adv.methods]),
                                 ("maps", [(mp.upper(), adv.maps, mp + "_norm")
                                           for mp in ("cm", "adm", "mim")])):
                fig, axs = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6),
                                        squeeze=False)
                for ax, (title, df, col) in zip(axs[0], panels):
                    _panel(ax, df, cols, col, title)
                fig.suptitle(f"{adv.description.name}: "
                             + ("eigenvalue kappa (1/s)" if name == "kappa"
                                else "normalised prediction maps"))
                fig.tight_layout()
                p = out / f"{name}.png"
                fig.savefig(p)
                plt.close(fig)
                files.append(p)
    return files




def _panel(ax, df, cols, col, title):
    if len(cols) == 1:
        s = df.sort_values(cols[0])
        ax.plot(s[cols[0]], s[col], "o-", ms=3)
        ax.set_xlabel(cols[0].replace("_deg", " (deg)"))
    else:
        piv = df.pivot_table(index=cols[1], columns=cols[0], values=col)
        im = ax.pcolormesh(piv.columns, piv.index, piv.to_numpy(), shading="nearest")
        ax.figure.colorbar(im, ax=ax)
        ax.set_xlabel(cols[0].replace("_deg", " (deg)"))
        ax.set_ylabel(cols[1].replace("_deg", " (deg)"))
    ax.set_title(title)
