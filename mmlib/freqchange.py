"""Readings of "the change in the dominant frequency when IM compliance is introduced".

§5.1.2, §5.2.2 and §6.2.2 (Figures 5.3, 5.11, 6.6) plot the change of the
dominant frequency ``omega_e`` when the micro-manipulator is given its
Impedance Matching gains instead of being locked.  The text leaves several
choices open; :func:`frequency_readings` evaluates all of them for one gain
set at once:

reference (what "locked" is)
    ``locked``: the joints removed (``(M_ee, K_ee)``, §3.4.1 "with the rigid
    micro-manipulator DOF's locked"); ``stiff``: the joints held by the stiff
    PD gains of the deployment phase (§6.1), given as ``reference_P``,
    ``reference_D``.
frequency (what "frequency" is)
    ``springs``: undamped modes of ``(M, K + P)``, P as joint springs
    ("compliance"); ``abs_pole``: ``|s|`` of the closed-loop pole with P and
    D; ``damped``: its imaginary part ``Im s`` (the frequency a record shows).
tracking (which mode is "the dominant mode" with gains)
    ``shape``: the mode or pole closest to the locked first mode;
    ``order``: the lowest one (undamped: the lowest mode that strains the
    structure; poles: the strain-carrying pole of smallest ``|s|``).

:func:`mmlib.modal.absorber_mass_fraction` gives the physical scale of the
change: a micro-manipulator tuned to a mode is a tuned vibration absorber on
it, and splits the mode into ``omega_e / sqrt(1 +- sqrt(m_a))``, about
``omega_e (1 -+ sqrt(m_a)/2)``, with ``m_a`` the share of the mode's modal mass
that the joints carry.

References
----------
Van Vliet (1997), §3.4.1-3.4.2, §5.1.2 (Figure 5.3), §5.2.2 (Figure 5.11),
§6.2.2 (Figure 6.6).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.linalg as sla

from .gains import closed_loop
from .kappa import kappa_from_poles
from .maps import mode_shape_error
from .modal import dominant_mode, split
from .structures import LinearModel

__all__ = ["FREQUENCIES", "TRACKING", "REFERENCES", "frequency_readings"]

#: Frequency definitions of :func:`frequency_readings`.
FREQUENCIES = ("springs", "abs_pole", "damped")
#: Mode-tracking rules.
TRACKING = ("shape", "order")
#: Reference systems.
REFERENCES = ("locked", "stiff")


def _springs(model: LinearModel, r_idx, P, q0, e_idx):
    Kc = np.array(model.K, float)
    Kc[np.ix_(r_idx, r_idx)] += P
    w2, V = sla.eigh(Kc, model.M)
    Ve = V[e_idx]
    errs = [mode_shape_error(q0, Ve[:, j]) if np.linalg.norm(Ve[:, j]) > 0 else 1.0
            for j in range(V.shape[1])]
    j = int(np.argmin(errs))
    # by order: the lowest mode that moves the structure (strain share, as for poles)
    share = np.einsum("ij,ij->j", V, model.K @ V) / np.maximum(w2, 1e-300)
    cand = [k for k in range(len(w2)) if w2[k] > 1e-12 * w2.max() and share[k] >= 0.05]
    return np.sqrt(max(w2[j], 0.0)), np.sqrt(max(w2[cand[0]], 0.0)), float(errs[j])


def _poles(model: LinearModel, r_idx, P, D):
    cl = closed_loop(model.M, model.K, P, D, r_idx, model.C)
    pk = kappa_from_poles(cl, model.M, model.K)
    # by order: the strain-carrying pole of smallest |s| (the literal "closest to the real
    # axis" of §3.4.1 can pick a heavily damped joint pole of large |s|)
    cand = np.nonzero(pk.strain_share >= 0.05)[0]
    order = pk.poles[cand[np.argmin(np.abs(pk.poles[cand]))]]
    return pk.pole, order


def frequency_readings(model: LinearModel, rigid: Sequence[str], P: np.ndarray, D: np.ndarray,
                       *, reference_P: np.ndarray | None = None,
                       reference_D: np.ndarray | None = None) -> dict:
    """Every reading of the dominant frequency, locked and with gains (rad/s).

    Parameters
    ----------
    model : LinearModel
        The manipulator, joint coordinates ``rigid`` free (no stiffness).
    rigid : sequence of str
        The joints the gains act on.
    P, D : ndarray
        The IM gains.
    reference_P, reference_D : ndarray, optional
        Stiff PD gains of the ``stiff`` reference (§6.1); without them the
        ``stiff`` readings are NaN.

    Returns
    -------
    dict
        ``ref_locked`` (the locked first mode, the same for every frequency
        definition), ``ref_stiff_<freq>`` and ``gains_<freq>_<tracking>`` for
        ``freq`` in :data:`FREQUENCIES` and ``tracking`` in :data:`TRACKING`;
        ``shape_error`` (springs, tracked by shape).
    """
    p = split(model, rigid)
    r_idx = list(p.r_idx)
    e_idx = list(p.e_idx)
    w0, q0 = dominant_mode(p.M_ee, p.K_ee, mode=0)
    out = dict(ref_locked=float(w0))
    ws, wo, err = _springs(model, r_idx, np.asarray(P, float), q0, e_idx)
    out.update(gains_springs_shape=ws, gains_springs_order=wo, shape_error=err)
    s_shape, s_order = _poles(model, r_idx, P, D)
    out.update(gains_abs_pole_shape=abs(s_shape), gains_abs_pole_order=abs(s_order),
               gains_damped_shape=abs(s_shape.imag), gains_damped_order=abs(s_order.imag))
    if reference_P is not None:
        rs, _, _ = _springs(model, r_idx, np.asarray(reference_P, float), q0, e_idx)
        rp, _ = _poles(model, r_idx, reference_P, reference_D)
        out.update(ref_stiff_springs=rs, ref_stiff_abs_pole=abs(rp), ref_stiff_damped=abs(rp.imag))
    else:
        out.update(ref_stiff_springs=np.nan, ref_stiff_abs_pole=np.nan, ref_stiff_damped=np.nan)
    return out
