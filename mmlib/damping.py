"""Structural damping of the design model, and where a closed-loop mode keeps its energy.

The design model of Chapter 2 (eq. 2.4, 3.1) has no damping: ``M q'' + K q = tau``.  The
impact tests of §2.4 measured some (§2.4.2: "The observed damping ratios, zeta, were less
than 0.06 for the first mode and 0.01 for the second mode"; the compendium's Table 2.5
fits give ``zeta`` of each of the two modes it fits, per gauge and configuration).  The
tests were run with the SARA joints mechanically locked and the LAURA joints held by their
proportional gains alone (§2.4.1: "No derivative gain was applied since joint friction
alone provides sufficient damping"), so a measured ``zeta_i`` is the passive damping of
mode ``i`` of the *SARA-locked* structure, joint friction included.  This module makes
that damping a named option of the design model:

* :func:`structural_damping` -- a passive damping matrix ``C`` on the model's coordinates
  from the ``zeta`` of the reference structure's first modes, ``kind="modal"`` or
  ``"rayleigh"`` (:data:`KINDS`), with a stated treatment of the modes beyond the
  measured ones (:data:`BEYOND`);
* :func:`passive_damping_ratios` -- the damping ratio each mode of the reference
  structure gets from a ``C`` (the check of the option);
* :func:`laura_sara_energy_parts` -- LAURA-SARA's stiffness and mass split by element
  (links, harmonic-drive joints, bodies), and :func:`mode_energy_shares`,
  :func:`classify_mode` -- which element holds a closed-loop mode's strain and kinetic
  energy, and what kind of mode it is (:data:`MODE_CLASSES`).

The reference structure
-----------------------
``zeta_i`` belongs to mode ``i`` of the structure with the micro-manipulator locked:
the model with its joint coordinates without stiffness dropped (eq. 3.2: the
micro-manipulator joints have zero rows of ``K``; dropping SARA's joints of LAURA-SARA
gives the 10-coordinate model of §2.4.3, whose first two modes are those of Table 2.6).
``C`` acts on the reference coordinates and is zero on the dropped joints: a locked
joint has no passive damping of its own here (SARA's direct-drive joints were chosen for
"low static and viscous friction", §2.2.1, and the damping gains act there).

``kind="modal"``
    ``C_ee = M_ee Phi diag(2 zeta_i omega_i) Phi^T M_ee``, ``Phi`` the mass-normalised
    modes of ``(M_ee, K_ee)`` and ``omega_i`` the model's own frequencies: every mode of
    the passive reference structure has exactly its ``zeta_i`` (classical damping).  The
    measured ratios go to the first ``len(zeta)`` modes; ``beyond`` says what the others
    get: ``"last"`` (default) the last measured ratio (§2.4.2's second-mode ratio for every
    higher mode), ``"zero"`` none.
``kind="rayleigh"``
    ``C_ee = alpha M_ee + beta K_ee`` with ``alpha``, ``beta`` such that the two anchor
    modes (default the first two, the measured ones) have their ``zeta``:
    ``zeta(omega) = alpha / (2 omega) + beta omega / 2``.  The other modes get what that
    curve gives (more damping at high frequency, ``beta omega / 2``); ``beyond`` does not
    apply.

Neither is what the thesis modelled (it modelled none: the harmonic drives' "linear
viscous friction, and static friction" were "dropped as their effect on the system is
masked by the closed-loop control", §2.3.1).  How the modes beyond the first two are
damped is not measured (Figure 2.8's spectrum shows a third peak at 10.9 Hz that the fits
leave out); the readings that differ there are what :mod:`mmlib.studies.structural`
compares.

References
----------
Van Vliet (1997), §2.2.1, §2.3.1, §2.4.1-2.4.3 (Tables 2.5-2.6), eq. 2.4, eq. 3.1-3.2,
§4.4.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

import numpy as np

from . import kappa as _kappa
from .gains import GainSet, closed_loop
from .models import LauraSaraParameters, laura_sara
from .performance import DEFAULT_WINDOW, KAPPA_COLUMNS, FitWindow, modal_strain
from .simulate import base_deflection_state
from .structures import LinearModel

__all__ = ["KINDS", "BEYOND", "reference_coordinates", "structural_damping",
           "passive_damping_ratios", "STRAIN_PARTS", "KINETIC_PARTS", "laura_sara_energy_parts",
           "mode_energy_shares", "MODE_CLASSES", "CLASS_SHARE", "classify_mode",
           "release_kappa"]

#: The two forms of :func:`structural_damping` (module notes).
KINDS = ("modal", "rayleigh")

#: What the modes beyond the measured ones get under ``kind="modal"`` (module notes).
BEYOND = ("last", "zero")


def reference_coordinates(model: LinearModel, locked: Sequence[str] | None = None) -> list[int]:
    """Indices of the coordinates of the reference structure (module notes).

    Parameters
    ----------
    model : LinearModel
    locked : sequence of str, optional
        Coordinates locked when the damping was measured; default those whose row of ``K``
        is zero (the micro-manipulator joints, eq. 3.2).

    Returns
    -------
    list of int
        The other coordinates, in model order.

    Raises
    ------
    ValueError
        If no coordinate is left.
    """
    if locked is None:
        K = np.asarray(model.K, float)
        scale = max(np.abs(K).max(), 1e-300)
        keep = [i for i in range(model.n) if np.abs(K[i]).max() > 1e-12 * scale]
    else:
        drop = set(model.index(list(locked)))
        keep = [i for i in range(model.n) if i not in drop]
    if not keep:
        raise ValueError("the reference structure has no coordinates")
    return keep


def _modes(M: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (rad/s) and mass-normalised modes (columns) of ``K v = w^2 M v``."""
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    w2, U = np.linalg.eigh(Li @ K @ Li.T)
    if w2.min() <= 1e-12 * max(w2.max(), 1e-300):
        raise ValueError("the reference structure has a rigid-body (zero-frequency) mode: "
                         "lock the coordinates that carry no stiffness")
    return np.sqrt(w2), Li.T @ U


def structural_damping(model: LinearModel, zeta: Sequence[float], *, kind: str = "modal",
                       beyond: str = "last", anchors: Sequence[int] = (0, 1),
                       locked: Sequence[str] | None = None) -> np.ndarray:
    """Passive damping matrix ``C`` of ``model`` from measured modal damping ratios.

    Parameters
    ----------
    model : LinearModel
        The design model (micro-manipulator free or locked: ``C`` is built on its
        reference coordinates, :func:`reference_coordinates`).
    zeta : sequence of float
        Damping ratios of the first modes of the reference structure, in mode order
        (non-negative; LAURA-SARA: Table 2.5's two, §2.4.2).
    kind : {"modal", "rayleigh"}
        See the module notes.
    beyond : {"last", "zero"}
        ``kind="modal"``: the ratio of the modes beyond ``len(zeta)`` (module notes).
    anchors : sequence of two int
        ``kind="rayleigh"``: the modes (0-based, indices into ``zeta``) whose ratios the
        two coefficients match.
    locked : sequence of str, optional
        As :func:`reference_coordinates`.

    Returns
    -------
    ndarray, shape (n, n)
        Symmetric, positive semi-definite; zero rows and columns on the locked coordinates.

    Raises
    ------
    ValueError
        For an unknown ``kind`` or ``beyond``, a negative or non-finite ratio, more ratios
        than modes, anchors that are not two distinct measured modes, Rayleigh
        coefficients that come out negative (the two ratios cannot lie on one
        ``alpha / (2 omega) + beta omega / 2`` curve with both terms dissipative), or a
        reference structure with a rigid-body mode.

    References
    ----------
    Van Vliet (1997), §2.4.1-2.4.2 (the impact tests, SARA locked; Table 2.5), §2.4.3.
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if beyond not in BEYOND:
        raise ValueError(f"beyond must be one of {BEYOND}, got {beyond!r}")
    z = np.asarray(zeta, float).ravel()
    if z.size == 0 or not np.all(np.isfinite(z)) or np.any(z < 0):
        raise ValueError(f"zeta must be non-negative and finite, got {list(z)}")
    keep = reference_coordinates(model, locked)
    ix = np.ix_(keep, keep)
    M = np.asarray(model.M, float)[ix]
    K = np.asarray(model.K, float)[ix]
    w, Phi = _modes(M, K)
    if z.size > w.size:
        raise ValueError(f"{z.size} damping ratios for a reference structure of {w.size} modes")
    if kind == "modal":
        zz = np.full(w.size, z[-1] if beyond == "last" else 0.0)
        zz[:z.size] = z
        MP = M @ Phi
        Cee = (MP * (2.0 * zz * w)) @ MP.T
    else:
        a = [int(i) for i in anchors]
        if len(a) != 2 or a[0] == a[1] or min(a) < 0 or max(a) >= z.size:
            raise ValueError(f"anchors must be two distinct modes of the {z.size} measured, "
                             f"got {list(anchors)}")
        w1, w2 = w[a[0]], w[a[1]]
        z1, z2 = z[a[0]], z[a[1]]
        den = w2 ** 2 - w1 ** 2
        alpha = 2.0 * w1 * w2 * (z1 * w2 - z2 * w1) / den
        beta = 2.0 * (z2 * w2 - z1 * w1) / den
        if alpha < 0 or beta < 0:
            raise ValueError(f"Rayleigh damping through zeta = {z1:g} at {w1:.4g} rad/s and "
                             f"{z2:g} at {w2:.4g} rad/s needs alpha = {alpha:.3g}, beta = "
                             f"{beta:.3g}: a negative coefficient")
        Cee = alpha * M + beta * K
    C = np.zeros((model.n, model.n))
    C[ix] = 0.5 * (Cee + Cee.T)
    return C


def passive_damping_ratios(model: LinearModel, C: np.ndarray, *,
                           locked: Sequence[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Frequency and damping ratio of each mode of the reference structure under ``C``.

    The modal projection ``zeta_i = phi_i^T C phi_i / (2 omega_i)`` (``phi_i``
    mass-normalised, ``omega_i`` undamped): exact for classical damping (both kinds of
    :func:`structural_damping`), the first-order value otherwise.

    Parameters
    ----------
    model : LinearModel
    C : ndarray, shape (n, n)
    locked : sequence of str, optional
        As :func:`reference_coordinates`.

    Returns
    -------
    freq_hz, zeta : ndarray
        One per mode of the reference structure, in frequency order.
    """
    keep = reference_coordinates(model, locked)
    ix = np.ix_(keep, keep)
    w, Phi = _modes(np.asarray(model.M, float)[ix], np.asarray(model.K, float)[ix])
    Cee = np.asarray(C, float)[ix]
    return w / (2 * np.pi), np.einsum("ik,ij,jk->k", Phi, Cee, Phi) / (2.0 * w)


# --------------------------------------------------------------------------
# which element holds a mode's energy (LAURA-SARA)
# --------------------------------------------------------------------------
#: The elements LAURA-SARA's stiffness is split into: the two links (Table 2.2, one
#: element each) and the two harmonic-drive joints (gearbox and proportional gain, eq. 2.3).
STRAIN_PARTS = ("link1", "link2", "shoulder", "elbow")

#: The parts LAURA-SARA's mass is split into: the SARA bodies (Table 2.4), the links'
#: distributed mass, and the LAURA joints (their rotors, the LAURA2 mass and the
#: remaining inertias of Table 2.4).
KINETIC_PARTS = ("SARA0", "SARA1", "SARA2", "SARA3", "link1", "link2", "LAURA joints")


def laura_sara_energy_parts(theta_L2: float, theta_S1: float, theta_S2: float,
                            theta_S3: float = 0.0, *, drop: Sequence[str] = (),
                            params: LauraSaraParameters | None = None) -> tuple[dict, dict]:
    """LAURA-SARA's ``K`` and ``M`` split by element, on :func:`mmlib.models.laura_sara`'s model.

    ``K`` is linear in each link's modulus ``E`` and in each joint's ``k_g`` and
    ``P``, ``M`` in each body's mass and inertia and each link's density; a part is the
    difference of two models, one with that element's numbers doubled (stiffness) or
    zeroed (mass).  The LAURA joints' mass is what the other parts leave.

    Parameters
    ----------
    theta_L2, theta_S1, theta_S2, theta_S3 : float
        Configuration (deg), compliant LAURA joints (§2.3.1).
    drop : sequence of str
        Coordinates dropped from every model (``["theta_S3"]``: the wrist locked, as
        diagonal IM's plant).
    params : LauraSaraParameters, optional

    Returns
    -------
    strain, kinetic : dict of str to ndarray
        Keys :data:`STRAIN_PARTS` and :data:`KINETIC_PARTS`; each sums to the model's
        ``K`` and ``M``.

    Raises
    ------
    ValueError
        If the stiffness parts do not sum to ``K`` (to 1e-9 of its largest entry).
    """
    p = params or LauraSaraParameters()

    def build(q):
        m = laura_sara(theta_L2, theta_S1, theta_S2, theta_S3, params=q)
        return m.drop(list(drop)) if drop else m

    m = build(p)
    strain = {
        "link1": build(replace(p, link1=replace(p.link1, E=2 * p.link1.E))).K - m.K,
        "link2": build(replace(p, link2=replace(p.link2, E=2 * p.link2.E))).K - m.K,
    }
    for j in ("shoulder", "elbow"):
        hd = getattr(p, j)
        q = replace(p, **{j: replace(hd, k_g=2 * hd.k_g, P_compliant=2 * hd.P_compliant)})
        strain[j] = build(q).K - m.K
    err = np.abs(sum(strain.values()) - m.K).max()
    if err > 1e-9 * np.abs(m.K).max():
        raise ValueError(f"the stiffness parts miss K by {err:.3g}: K is not linear in them")
    kinetic = {}
    for b in ("SARA0", "SARA1", "SARA2", "SARA3"):
        bodies = dict(p.bodies)
        bodies[b] = replace(bodies[b], mass=0.0, I_cg=0.0)
        kinetic[b] = m.M - build(replace(p, bodies=bodies)).M
    for link in ("link1", "link2"):
        kinetic[link] = m.M - build(replace(p, **{link: replace(getattr(p, link),
                                                                density=0.0)})).M
    kinetic["LAURA joints"] = m.M - sum(kinetic.values())
    return strain, kinetic


def mode_energy_shares(v: np.ndarray, strain: dict, kinetic: dict) -> tuple[dict, dict]:
    """Shares of a mode's strain and kinetic energy held by each part.

    Parameters
    ----------
    v : ndarray, shape (n,)
        The displacement part of a mode (complex for a damped mode): its energies are
        ``v^H K_p v / 2`` and ``|s|^2 v^H M_p v / 2`` averaged over a cycle, so the shares
        do not depend on ``s``.
    strain, kinetic : dict of str to ndarray
        Parts of ``K`` and ``M`` (:func:`laura_sara_energy_parts`).

    Returns
    -------
    strain_share, kinetic_share : dict of str to float
        Each sums to 1 (NaN where the mode has no energy of that kind).
    """
    v = np.asarray(v, complex)

    def shares(parts):
        e = {k: float(np.real(v.conj() @ X @ v)) for k, X in parts.items()}
        tot = sum(e.values())
        return {k: (x / tot if tot > 0 else np.nan) for k, x in e.items()}

    return shares(strain), shares(kinetic)


#: The kinds of mode :func:`classify_mode` tells apart.
MODE_CLASSES = ("LAURA joint", "LAURA link", "SARA-internal", "coupled")

#: The share that makes a part dominant in :func:`classify_mode` (a majority).
CLASS_SHARE = 0.5


def classify_mode(strain_share: dict, kinetic_share: dict, pole_strain_share: float) -> str:
    """The kind of a closed-loop mode of LAURA-SARA, from where its energy is.

    In order (the first that applies; ``CLASS_SHARE`` = 0.5):

    ``"LAURA joint"``
        the harmonic-drive joints (shoulder and elbow, gearbox and gain) hold more than
        half its strain energy: a rotor mode of LAURA's joints;
    ``"LAURA link"``
        otherwise, when the SARA bodies (SARA0-SARA3) hold less than half its kinetic
        energy: the links vibrate, SARA moves little;
    ``"SARA-internal"``
        otherwise, when the pole's strain share is less than half of an undamped
        structural mode's 0.5 (``pole_strain_share < 0.25``): SARA swings on its joints
        and the structure is barely strained;
    ``"coupled"``
        the rest: the links' vibration carries SARA (the first mode is one).

    Parameters
    ----------
    strain_share, kinetic_share : dict
        From :func:`mode_energy_shares`.
    pole_strain_share : float
        ``v^H K v / (v^H K v + |s|^2 v^H M v)`` of the pole (0.5 for an undamped
        structural mode; :attr:`mmlib.kappa.PoleKappa.strain_share`).

    Returns
    -------
    str
        One of :data:`MODE_CLASSES`.
    """
    if strain_share["shoulder"] + strain_share["elbow"] > CLASS_SHARE:
        return "LAURA joint"
    sara = sum(kinetic_share[b] for b in ("SARA0", "SARA1", "SARA2", "SARA3"))
    if sara < CLASS_SHARE:
        return "LAURA link"
    if pole_strain_share < CLASS_SHARE / 2:
        return "SARA-internal"
    return "coupled"


# --------------------------------------------------------------------------
# the time-history κ of a release, with passive damping
# --------------------------------------------------------------------------
def release_kappa(gs: GainSet, base: Sequence[str], q_b0: Sequence[float], *,
                  C: np.ndarray | None = None, window: FitWindow = DEFAULT_WINDOW) -> dict:
    """κ of a closed loop with passive damping ``C``: the poles and a simulated release.

    :func:`mmlib.performance.case_kappa`'s readings (the first-mode and slowest
    strain-carrying poles, the fitted strain-energy decay of the release from ``q_b0``
    over the window of ``window``) of ``M q'' + (C + D') q' + (K + P') q = 0``; with
    ``C=None`` the same numbers as ``case_kappa``.  Beside them, the share of the strain
    energy the first-mode pole holds at the start and the end of the fit window
    (:func:`mmlib.tuning.first_mode_strain_share`'s split over the poles, on this loop).

    Parameters
    ----------
    gs : GainSet
        Gains with their model (the plant is :meth:`mmlib.gains.GainSet.plant`).
    base, q_b0 : sequence
        The release (:func:`mmlib.simulate.base_deflection_state`, Guyan shape).
    C : ndarray, shape (n, n), optional
        Passive damping on the plant's coordinates (:func:`structural_damping`).
    window : FitWindow

    Returns
    -------
    dict
        ``kappa_per_s``, ``freq_hz`` (first-mode pole), ``kappa_slowest_per_s``,
        ``slowest_freq_hz``, ``stable``, ``kappa_fit_per_s``, ``kappa_fit_stderr_per_s``,
        ``fit_r2`` (NaN where the fit refuses the record), ``fit_t_start_s``,
        ``fit_t_end_s``, ``first_mode_share_fit_start``, ``first_mode_share_fit_end``.

    References
    ----------
    Van Vliet (1997), §4.4 (eq. 4.17-4.18), §5.1.2, §6.2.
    """
    m = gs.plant()
    cl = closed_loop(m.M, m.K, gs.P, gs.D, m.index(gs.joints), m.C if C is None else C)
    pk = _kappa.reading(cl, m.M, m.K, KAPPA_COLUMNS["kappa_per_s"])
    sk = _kappa.reading(cl, m.M, m.K, KAPPA_COLUMNS["kappa_slowest_per_s"])
    out = dict(kappa_per_s=pk.kappa, freq_hz=pk.freq_hz, kappa_slowest_per_s=sk.kappa,
               slowest_freq_hz=sk.freq_hz, stable=cl.stable)
    x0 = base_deflection_state(m, base, q_b0, rigid=gs.joints)
    comps = modal_strain(cl.A, x0, m.K, m.n)
    k = int(np.argmin([abs(s - pk.pole) for s, _ in comps]))
    others = [c for i, c in enumerate(comps) if i != k]
    t, t_start = window.times(pk.pole, others, comps[k][1])
    s = np.array([c[0] for c in comps])
    a = np.clip(np.array([c[1] for c in comps]), 0.0, None)
    ends = np.array([t_start, t[-1]])
    e = a[None, :] * np.exp(2.0 * s.real[None, :] * ends[:, None])
    tot = e.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(tot > 0, e[:, k] / tot, np.nan)
    out.update(fit_t_start_s=float(t_start), fit_t_end_s=float(t[-1]),
               first_mode_share_fit_start=float(share[0]),
               first_mode_share_fit_end=float(share[1]))
    try:
        f = _kappa.reading(cl, m.M, m.K, KAPPA_COLUMNS["kappa_fit_per_s"], x0=x0, t=t,
                           t_start=t_start, method=window.method)
        out.update(kappa_fit_per_s=f.kappa, kappa_fit_stderr_per_s=f.stderr, fit_r2=f.r2)
    except ValueError:
        out.update(kappa_fit_per_s=np.nan, kappa_fit_stderr_per_s=np.nan, fit_r2=np.nan)
    return out
