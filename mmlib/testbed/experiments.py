"""The experiments the test bed records: impact tests (§2.4.1) and deployments (§6.1).

Impact tests
    Configurations I-IV of Figure 2.7 (:data:`mmlib.thesis.IMPACT_CONFIGS`),
    SARA mechanically locked (the truth model's compliant locks), LAURA held
    by proportional gains 8000 / 4000 Nm/rad through the quantised encoders
    (no derivative gain), a half-sine force pulse on the LAURA elbow joint
    (:class:`ImpactPulse`), the four gauges recorded at 100 Hz for 10 s after
    the impact.
Deployment experiments
    For ``theta_L2 = -15`` and 60 degrees, LAURA follows the Table 6.1
    constant-rate trajectories from ``t = -5`` to ``-2`` s with SARA under
    stiff PD (:class:`StiffPD`), two more seconds of stiff PD, then at
    ``t = 0`` a switch to the P-PED or IM gains that :func:`mmlib.recipes.laura_sara_gains`
    computes from the *design* model (diagonal, ``zeta = 0.5``, IM with the
    wrist locked by the stiff gains and the 7 % reduction, §3.4.2, §6.2), over
    the 45 degree grid of ``(theta_S1, theta_S2)`` with ``theta_S3 = 0``.
    Recorded from ``t = -5`` s to :data:`DEPLOYMENT_END_S`.  §6.2.1's other
    P-PED experiments (special configurations, full matrices, gains without
    decoupling) run the same loop with other gains (:attr:`Spec.series`,
    :func:`damping_gains`); :mod:`mmlib.testbed.campaign` lists them all.

**Limitation.**  The truth plant is linearised about the *final*
configuration: the 20-30 degree LAURA motion of the deployment is applied as
a deviation of a linear model, so the changing inertia of the arm during
deployment and the velocity-dependent (Coriolis, centrifugal) forces are
absent; the elastic response after deployment, the part that is analysed
(§6.2), is that of the final configuration.

Every record is simulated with the same discrete loop (:func:`simulate`),
batched over records: the per-record arithmetic does not depend on the batch
(checked by the tests), and the noise of each record comes from its own
generator ``numpy.random.default_rng([SEED, index])``.

References
----------
Van Vliet (1997), §2.4.1, §2.5, §3.4.2, §6.1, Table 6.1, Figure 6.2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import grids
from ..experiment import KAPPA_WINDOW
from ..closedloop import state_matrix
from ..kappa import fit_decay
from ..models import SARA_JOINTS, FlexibleLink
from ..strain import gauge_strain_energy
from ..recipes import IM_REDUCTION, IM_ZETA, laura_sara_gains
from ..simulate import free_response
from ..thesis import IMPACT_CONFIGS
from ._loop import record_loop  # numba: compiled on first use, cached on disk
from .instruments import Instruments, discretise, quantise, rate_filter
from .truth import GAUGES, TruthParameters, truth_model

__all__ = [
    "SEED", "DEPLOYMENT_END_S", "IMPACT_DURATION_S", "TABLE_6_1", "GRID_DEG",
    "ImpactPulse", "StiffPD", "HOLD_GAIN_MARGIN", "SERIES", "Spec", "Perturbation", "impact_specs",
    "deployment_specs", "record_id", "gains_exist", "damping_gains",
    "simulate", "gauge_noise", "Record", "StrainEnergyCheck", "strain_energy_check",
]

#: Base seed of every record's noise generator.
SEED = 1997
#: End of the deployment records (s); the records start at -5 s.
DEPLOYMENT_END_S = 20.0
#: Length of the impact records after the impact (s), §2.4.1.
IMPACT_DURATION_S = 10.0
#: Table 6.1: theta_L2 -> (L1 start, L1 finish, L2 start, L2 finish) in degrees; 3 s.
TABLE_6_1 = {-15: (-30.0, 0.0, -45.0, -15.0), 60: (-20.0, 0.0, 40.0, 60.0)}
#: Deployment trajectory timing: start, end of LAURA motion, switch to damping gains (s).
DEPLOY_TIMES = (-5.0, -2.0, 0.0)
#: The 45 degree grid of theta_S1 and theta_S2 (§6.1).
GRID_DEG = tuple(float(a) for a in grids.EXPERIMENT_DEG)
#: LAURA proportional gains (Nm/rad), §2.4.1 and §6.1.
LAURA_GAINS = (8000.0, 4000.0)
#: The series of deployment experiments (:attr:`Spec.series`), §6.1-6.2.1.
SERIES = ("grid", "special", "full", "undecoupled")
#: Gain margin the stiff-PD hold keeps in the discrete loop at every grid configuration
#: (:class:`StiffPD`): the loop stays stable with both hold gains multiplied by it.
HOLD_GAIN_MARGIN = 2.0
#: LAURA harmonic-drive peak torques (Nm), §2.1 (saturation with ``torque_limits``).
LAURA_TORQUE_LIMITS = (215.0, 100.0)


@dataclass(frozen=True)
class ImpactPulse:
    """The "sharp impact" of §2.4.1 (not described further in the thesis).

    Attributes
    ----------
    peak_N : float
        Peak force (N); 150 N gives link strains of some tens of microstrain.
    duration_s : float
        Half-sine duration (s); 5 ms, a soft-tipped hammer.
    direction_deg : float
        Direction of the force in the global frame (degrees from global X,
        which lies along link 2); 90: perpendicular to link 2, in the plane.
    """

    peak_N: float = 150.0
    duration_s: float = 0.005
    direction_deg: float = 90.0

    def force(self, t: np.ndarray) -> np.ndarray:
        """Force magnitude (N) at times ``t`` (s; the pulse starts at 0)."""
        t = np.asarray(t, float)
        on = (t >= 0) & (t < self.duration_s)
        return np.where(on, self.peak_N * np.sin(np.pi * t / self.duration_s), 0.0)


@dataclass(frozen=True)
class StiffPD:
    """The "stiff PD gains" of SARA during deployment (§6.1; values not printed).

    Each joint ``i`` gets ``P_i = J_i w^2`` and ``D_i = 2 zeta J_i w`` with
    ``J_i`` the diagonal of the design model's SARA mass matrix at the
    configuration and ``w = 2 pi freq_hz``.  The same gains lock the wrist in
    the IM experiments (§3.4.2, "locked with a stiff proportional gain").

    **How the values were chosen (stability only).**  The thesis prints no
    stiff gains.  The stiffness is 5 Hz, above the 0.5 and 2-3 Hz modes that
    are damped after the switch (Table 2.5).  The derivative gain is bounded
    by the loop, not by a Chapter 6 number: the joint rate is a backward
    difference through the 50th-order FIR of §2.5.2 (25 samples, 6.25 ms of
    group delay), and that delay turns derivative feedback into energy
    *input* near the plant's 40-60 Hz modes (the lost loop oscillates at
    about 51 Hz; the modes stay with one element per link and rigid
    couplers, so they are joint modes, not link modes).
    ``zeta`` is the largest value (0.01 steps) at which the test bed's
    discrete loop (:func:`mmlib.testbed.diagnostics.discrete_closed_loop`)
    stays stable at every configuration of the 45 degree grid at both LAURA
    angles with **both hold gains doubled** (a 6 dB gain margin):
    :data:`HOLD_GAIN_MARGIN`.  That is 0.06 on the truth model of test bed 1.4
    (0.07 loses it at 3 configurations); the loop with the gains as they are
    loses stability only at ``zeta`` = 0.18.  With the distal couplers of test
    bed 1.3 the rule gave 0.05 (and 0.16 without the margin).

    Test-bed version 1.2 used ``zeta = 0.7`` (textbook, no margin check); the
    discrete loop was then unstable near 51 Hz at 80 of the 128
    configurations, and ``tau_S1`` sat at its 1.36 Nm limit for about half of
    the hold (issue 13, item 8).  ``StiffPD(5.0, 0.7)`` reproduces that hold.

    Attributes
    ----------
    freq_hz : float
        5 Hz.
    zeta : float
        0.06 (the 6 dB rule above).
    """

    freq_hz: float = 5.0
    zeta: float = 0.06

    def gains(self, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Diagonal ``P`` (Nm/rad) and ``D`` (Nm s/rad) for joint inertias ``J``."""
        w = 2 * np.pi * self.freq_hz
        J = np.asarray(J, float)
        return np.diag(J * w * w), np.diag(2 * self.zeta * J * w)


@dataclass
class Spec:
    """One experiment to simulate.

    Attributes
    ----------
    record_id : str
    kind : {"impact", "deployment"}
    index : int
        Position in :func:`mmlib.testbed.campaign.all_specs` (the record's
        seed component).
    theta_L2, theta_S1, theta_S2, theta_S3 : float
        Nominal (final) configuration, degrees.
    config : str
        "I"-"IV" for the impact tests; "" otherwise.
    method : str
        "pped" or "im" (deployments); "" for impact tests.
    series : str
        Which experiments of §6.1-6.2 the record belongs to (:data:`SERIES`):
        ``"grid"`` the 45 degree grid of diagonal gains; the other experiments
        of §6.2.1 (P-PED only): ``"special"`` diagonal gains at the special
        configurations, ``"full"`` the full eq. 3.24 matrices, and
        ``"undecoupled"`` diagonal gains computed from ``K_b`` without
        decoupling the base translations.
    """

    record_id: str
    kind: str
    index: int
    theta_L2: float
    theta_S1: float
    theta_S2: float = 0.0
    theta_S3: float = 0.0
    config: str = ""
    method: str = ""
    series: str = "grid"


@dataclass(frozen=True)
class Perturbation:
    """A relative jitter of one record's inputs: another machine's rounding, emulated.

    Two machines whose BLAS kernels differ compute the design-model gains, the
    discretised truth plant and the initial deflection to within a few 1e-12
    relative (measured: the sidecar gains of one IM record differ by 1e-12 to
    8e-12 between an Intel and an AMD EPYC build of the same OpenBLAS), and the
    discrete loop (encoder quantisation, torque limits, friction) turns that into
    visible differences of the channels.  A perturbed simulation multiplies every
    entry of those inputs by ``1 + rel * u`` with ``u`` standard normal, drawn from
    ``numpy.random.default_rng([PERTURB_SEED, member, spec.index])``, so that the
    spread of an ensemble of members measures the regeneration tolerance
    (:mod:`mmlib.testbed.compare`).  The gauge noise keeps its own generator, as
    on another machine.

    Attributes
    ----------
    rel : float
        Relative size of the jitter (default 1e-12).
    member : int
        Ensemble member (the generator's second seed component).
    gain_scale : float
        Multiplies the damping gains ``P`` and ``D`` after the switch (default 1):
        ``gain_scale = 1.01`` is a deliberate 1 % gain error, the change the
        regeneration check must not let through.
    """

    rel: float = 1e-12
    member: int = 1
    gain_scale: float = 1.0

    def __post_init__(self):
        if not (np.isfinite(self.rel) and self.rel >= 0):
            raise ValueError(f"Perturbation: rel must be finite and >= 0, got {self.rel}")
        if not (np.isfinite(self.gain_scale) and self.gain_scale > 0):
            raise ValueError(f"Perturbation: gain_scale must be > 0, got {self.gain_scale}")

    def generator(self, spec: "Spec") -> np.random.Generator:
        """The jitter's generator for one record."""
        return np.random.default_rng([PERTURB_SEED, self.member, spec.index])


#: First seed component of the jitter generators of :class:`Perturbation`.
PERTURB_SEED = 20261217


def _jitter(a, rng: np.random.Generator, rel: float) -> np.ndarray:
    a = np.asarray(a, float)
    return a * (1.0 + rel * rng.standard_normal(a.shape)) if rel > 0 else a.copy()


def _fmt(a: float) -> str:
    return f"{int(round(a)):+04d}"


def impact_specs() -> list[Spec]:
    """The four impact tests of §2.4.1 (configurations I-IV)."""
    return [Spec(f"impact_{c}", "impact", 0, tL2, tS1, config=c)
            for c, (tL2, tS1) in IMPACT_CONFIGS.items()]


def record_id(theta_L2: float, method: str, theta_S1: float, theta_S2: float,
              series: str = "grid") -> str:
    """Record id of a deployment, e.g. ``deploy_L2-015_pped_S1+045_S2-090``.

    The grid series keeps the plain method; the others append it
    (``deploy_L2-015_pped-full_S1+045_S2-090``).
    """
    if series not in SERIES:
        raise ValueError(f"series must be one of {SERIES}, got {series!r}")
    tag = method if series == "grid" else f"{method}-{series}"
    return f"deploy_L2{_fmt(theta_L2)}_{tag}_S1{_fmt(theta_S1)}_S2{_fmt(theta_S2)}"


def damping_gains(method: str, theta_L2: float, theta_S1: float, theta_S2: float,
                  theta_S3: float = 0.0, series: str = "grid"):
    """The damping gains of a deployment record (:func:`mmlib.recipes.laura_sara_gains`).

    Diagonal, ``zeta = 0.5``, IM with the 7 % reduction (§3.4.2, §6.2) for
    the grid and special series; the full eq. 3.24 matrices for ``"full"``;
    diagonal gains without decoupling the base translations for
    ``"undecoupled"`` (§6.2.1).
    """
    if series not in SERIES:
        raise ValueError(f"series must be one of {SERIES}, got {series!r}")
    if series != "grid" and method != "pped":
        raise ValueError(f"the {series!r} series is a P-PED experiment (§6.2.1), got {method!r}")
    return laura_sara_gains(method, theta_L2, theta_S1, theta_S2, theta_S3,
                            diagonal=series != "full", zeta=IM_ZETA,
                            reduction=IM_REDUCTION if method == "im" else 0.0,
                            decouple=series != "undecoupled")


def gains_exist(method: str, theta_L2: float, theta_S1: float, theta_S2: float) -> bool:
    """Whether :func:`mmlib.recipes.laura_sara_gains` has gains at this configuration.

    Diagonal IM (eq. 3.37) has no real solution when its discriminant is
    negative; at those configurations no experiment is recorded (the thesis
    does not say what the experimenters did there).
    """
    try:
        laura_sara_gains(method, theta_L2, theta_S1, theta_S2, 0.0, diagonal=True,
                         zeta=IM_ZETA, reduction=IM_REDUCTION if method == "im" else 0.0)
    except ValueError:
        return False
    return True


def deployment_specs(*, skip_missing_gains: bool = True) -> list[Spec]:
    """The deployment experiments of §6.1 (2 LAURA angles x 2 methods x 64 grid points).

    Parameters
    ----------
    skip_missing_gains : bool
        Leave out the configurations where the gains do not exist
        (:func:`gains_exist`; two IM configurations at ``theta_L2 = 60``).
    """
    out = []
    for tL2 in TABLE_6_1:
        for method in ("pped", "im"):
            for s1 in GRID_DEG:
                for s2 in GRID_DEG:
                    rid = record_id(tL2, method, s1, s2)
                    if skip_missing_gains and not gains_exist(method, tL2, s1, s2):
                        continue
                    out.append(Spec(rid, "deployment", 0, float(tL2), s1, s2, 0.0,
                                    method=method))
    return out


@dataclass
class Record:
    """One simulated record: its table and its sidecar metadata."""

    spec: Spec
    data: pd.DataFrame
    meta: dict = field(default_factory=dict)


# --------------------------------------------------------------------------
# controller gains of one deployment record
# --------------------------------------------------------------------------
def _deployment_gains(spec: Spec, stiff: StiffPD) -> dict:
    g = damping_gains(spec.method, spec.theta_L2, spec.theta_S1, spec.theta_S2,
                      spec.theta_S3, spec.series)
    design = g.model  # the design model of the configuration, SARA free
    idx = design.index(SARA_JOINTS)
    J = np.diag(design.M[np.ix_(idx, idx)])
    P0, D0 = stiff.gains(J)
    P1, D1 = P0.copy(), D0.copy()
    for i, nm in enumerate(SARA_JOINTS):
        if nm in g.joints:
            P1[i, :] = 0.0
            D1[i, :] = 0.0
    act = [SARA_JOINTS.index(nm) for nm in g.joints]
    P1[np.ix_(act, act)] = g.P
    D1[np.ix_(act, act)] = g.D
    info = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
            for k, v in g.info.items() if k == "omega_tuned"}
    return dict(stiff_P=P0, stiff_D=D0, P=P1, D=D1, joints=list(g.joints),
                locked=list(g.locked), info=info)


# --------------------------------------------------------------------------
# the discrete closed loop: set up together, each record compiled (mmlib.testbed._loop)
# --------------------------------------------------------------------------
def gauge_noise(spec: Spec, inst: Instruments, n_samples: int) -> np.ndarray:
    """The noise :func:`simulate` adds to a record's four gauge channels (µε), ``(n_samples, 4)``.

    White noise of ``inst.gauge_noise_microstrain`` per 4000 Hz sample, averaged over the
    ``inst.decimation`` samples of each recorded one (standard deviation divided by its
    square root), drawn from ``numpy.random.default_rng([SEED, spec.index])``.  It is added
    after the loop and never fed back (the controller reads the encoders), so a record
    without it is the record minus this array.
    """
    rng = np.random.default_rng([SEED, spec.index])
    sig = inst.gauge_noise_microstrain / np.sqrt(inst.decimation)
    return rng.normal(0.0, sig, size=(n_samples, len(GAUGES)))


def simulate(specs: list[Spec], *, params: TruthParameters | None = None,
             inst: Instruments | None = None, pulse: ImpactPulse | None = None,
             stiff: StiffPD | None = None, progress=None,
             perturb: "list[Perturbation | None] | None" = None) -> list[Record]:
    """Simulate records of one kind: plants and gains set up together, then each record's loop
    (compiled, :mod:`mmlib.testbed._loop`).

    Parameters
    ----------
    specs : list of Spec
        All of the same kind.
    params : TruthParameters, optional
        Default :meth:`TruthParameters.calibrated`.
    inst : Instruments, optional
    pulse : ImpactPulse, optional
    stiff : StiffPD, optional
    progress : callable, optional
        Called with a message string after about every quarter of the records.
    perturb : list of Perturbation or None, optional
        One per spec (None: that record unperturbed, as written to ``data/raw``):
        jitters the record's discretised plant, gains and initial state
        (:class:`Perturbation`), to measure how far another machine's rounding
        moves the record.

    Returns
    -------
    list of Record
        Tables with ``time_s`` and the channels; ``meta`` holds the
        configuration, gains and settings (completed by
        :mod:`mmlib.testbed.records`).
    """
    if not specs:
        return []
    tp = params if params is not None else TruthParameters.calibrated()
    inst = inst or Instruments()
    pulse = pulse or ImpactPulse()
    stiff = stiff or StiffPD()
    kinds = {s.kind for s in specs}
    if len(kinds) != 1:
        raise ValueError(f"simulate needs records of one kind, got {sorted(kinds)}")
    kind = kinds.pop()
    impact = kind == "impact"
    nb = len(specs)
    perturb = list(perturb) if perturb is not None else [None] * nb
    if len(perturb) != nb:
        raise ValueError(f"simulate: {len(perturb)} perturbations for {nb} specs")
    jit_rng = [p.generator(s) if p is not None else None for p, s in zip(perturb, specs)]
    dt = inst.dt
    dec = inst.decimation
    sara = "locked" if impact else "full"

    # plants, discretisation, gains
    Phis, outs, nominal, meta_gains = [], [], [], []
    for s in specs:
        plant = truth_model(s.theta_L2, s.theta_S1, s.theta_S2, s.theta_S3, sara=sara,
                            params=tp)
        Bin = np.hstack([plant.B, plant.F_elbow @ np.array(
            [np.cos(np.radians(pulse.direction_deg)), np.sin(np.radians(pulse.direction_deg))]
        )[:, None]])
        Phi, Gam = discretise(plant.M, plant.C, plant.K, Bin, dt)
        n = plant.n
        Cout = np.zeros((len(plant.encoders) + 4, 2 * n))
        Cout[:len(plant.encoders), :n] = plant.E
        Cout[len(plant.encoders):, :n] = plant.G
        top = np.hstack([Phi, Gam])
        bottom = Cout @ top
        big = np.vstack([top, bottom])
        pb = perturb[len(Phis)]
        if pb is not None:
            big = _jitter(big, jit_rng[len(Phis)], pb.rel)
        Phis.append(big)
        outs.append((plant, Cout))
        if impact:
            nominal.append([0.0, np.radians(s.theta_L2)])
            meta_gains.append(dict(laura_P=list(LAURA_GAINS)))
        else:
            L1s, L1f, L2s, L2f = TABLE_6_1[int(s.theta_L2)]
            nominal.append(np.radians([L1f, L2f, s.theta_S1, s.theta_S2, s.theta_S3]))
            g = _deployment_gains(s, stiff)
            pb = perturb[len(meta_gains)]
            if pb is not None:
                r = jit_rng[len(meta_gains)]
                for key in ("stiff_P", "stiff_D", "P", "D"):
                    g[key] = _jitter(g[key], r, pb.rel)
                g["P"] = g["P"] * pb.gain_scale
                g["D"] = g["D"] * pb.gain_scale
            meta_gains.append(g)
    plant0 = outs[0][0]
    n = plant0.n
    n_enc = len(plant0.encoders)
    n_act = plant0.B.shape[1]
    Phi_big = np.stack(Phis)  # (nb, 2n + n_out, 2n + n_act + 1)
    nominal = np.array(nominal)
    quantum = np.array([inst.resolution(e) for e in plant0.encoders])

    # timeline
    if impact:
        t_first, t_last = 0.0, IMPACT_DURATION_S - 1.0 / inst.record_rate_hz
    else:
        t_first, t_last = DEPLOY_TIMES[0], DEPLOYMENT_END_S
    k_first = int(round(t_first / dt))
    k_last = int(round(t_last / dt))
    k0 = k_first - dec + 1  # the first sample averages a full window (at rest)
    n_steps = k_last - k0 + 1
    n_rec = (k_last - k_first) // dec + 1

    # initial state (at rest)
    x0 = np.zeros((nb, 2 * n))
    if not impact:
        dev0 = []
        for s in specs:
            L1s, L1f, L2s, L2f = TABLE_6_1[int(s.theta_L2)]
            dev0.append(np.radians([L1s - L1f, L2s - L2f]))
        dev0 = np.array(dev0)
        P_all = []
        for b, s in enumerate(specs):
            plant = outs[b][0]
            g = meta_gains[b]
            gains = {"L1": LAURA_GAINS[0], "L2": LAURA_GAINS[1]}
            Kc = plant.stiffness_with_gains(gains)
            for i, nm in enumerate(("S1", "S2", "S3")):
                e = plant.E[2 + i]
                Kc = Kc + g["stiff_P"][i, i] * np.outer(plant.B[:, 2 + i], e)
            rhs = plant.B[:, :2] @ (np.array(LAURA_GAINS) * dev0[b])
            x0[b, :n] = np.linalg.solve(Kc, rhs)
            if perturb[b] is not None:
                x0[b, :n] = _jitter(x0[b, :n], jit_rng[b], perturb[b].rel)
            P_all.append(g)
        stiffP = np.stack([g["stiff_P"] for g in P_all])
        stiffD = np.stack([g["stiff_D"] for g in P_all])
        dampP = np.stack([g["P"] for g in P_all])
        dampD = np.stack([g["D"] for g in P_all])
        taps, den = rate_filter(inst)  # on the backward difference (Instruments.rate_estimate)
        if den.size > 2:  # pragma: no cover - every option of Instruments is at most first order
            raise ValueError(f"simulate: rate filter of order {den.size - 1} (at most 1)")
        recursive = den.size == 2
        pole = -den[1] if recursive else 0.0
    y0 = np.einsum("bij,bj->bi", np.stack([o[1] for o in outs]), x0)  # outputs at rest
    n_x = 2 * n
    PL = np.array(LAURA_GAINS)
    limL = np.array(LAURA_TORQUE_LIMITS)
    limS = np.array(tp.sara_torque_limits)

    # storage
    rec_gauge = np.zeros((nb, n_rec, 4))
    rec_enc = np.zeros((nb, n_rec, n_enc))
    rec_tau = np.zeros((nb, n_rec, n_act))

    # The loop itself is compiled (mmlib.testbed._loop): one call per record runs its
    # 100 040 periods with the record's matrix in the processor's cache (issue 24 item 4).
    if n_act != n_enc:  # pragma: no cover - every plant of the test bed has both
        raise ValueError(f"simulate: {n_act} actuators for {n_enc} encoders")

    # LAURA's gains; 1 in SARA's columns, which the PD law overwrites
    gain_L = np.concatenate([PL, np.ones(n_enc - 2)])
    if impact:
        ref_dev = np.zeros((nb, 2))
        lim = limL
        # the pulse over the timeline, t = k dt (the values pulse.force gives per step)
        force = pulse.force(np.arange(k0, k0 + n_steps) * dt)
        none = np.zeros((nb, 3, 3))
        stiffP = stiffD = dampP = dampD = none
        taps, pole, recursive = np.zeros(1), 0.0, False
    else:
        ref_dev = dev0
        lim = np.concatenate([limL, limS])  # the actuators are L1, L2, S1, S2, S3
        force = np.zeros(1)
    lim = np.ascontiguousarray(lim, dtype=float)
    taps = np.ascontiguousarray(taps, dtype=float)
    n_in = Phi_big.shape[2]
    every = max(1, nb // 4)
    for b in range(nb):
        xw = np.zeros(n_in)  # the plant's input [x, w] of one period
        xw[:n_x] = x0[b]
        yb = y0[b].copy()
        enc_prev = np.zeros(n_enc)  # the reading before the first period: at rest
        if not impact:
            enc_prev[2:5] = quantise(nominal[b, 2:] + y0[b, 2:5], quantum[2:])
        record_loop(np.ascontiguousarray(Phi_big[b].T), xw, yb, np.ascontiguousarray(nominal[b]),
                    np.ascontiguousarray(ref_dev[b]), quantum, gain_L,
                    np.ascontiguousarray(stiffP[b]), np.ascontiguousarray(stiffD[b]),
                    np.ascontiguousarray(dampP[b]), np.ascontiguousarray(dampD[b]),
                    taps, float(pole), bool(recursive), lim, bool(tp.torque_limits),
                    force, impact, k0, n_steps, k_first, dec, float(dt),
                    float(DEPLOY_TIMES[0]), float(DEPLOY_TIMES[1]), float(DEPLOY_TIMES[2]),
                    enc_prev, rec_gauge[b], rec_enc[b], rec_tau[b])
        if progress is not None and ((b + 1) % every == 0 or b + 1 == nb):
            progress(f"  {kind}: {b + 1} of {nb} records simulated")

    # assemble records
    times = (k_first + dec * np.arange(n_rec)) * dt
    records = []
    for b, s in enumerate(specs):
        strain = rec_gauge[b] + gauge_noise(s, inst, n_rec)
        cols = {"time_s": times}
        for i, g in enumerate(GAUGES):
            cols[f"{g}_microstrain"] = strain[:, i]
        if impact:
            names = ["L1", "L2"]
        else:
            names = ["S1", "S2", "S3", "L1", "L2"]
        enc_names = plant0.encoders
        for nm in names:
            cols[f"theta_{nm}_deg"] = np.degrees(rec_enc[b][:, enc_names.index(nm)])
        for nm in names:
            cols[f"tau_{nm}_Nm"] = rec_tau[b][:, plant0.actuators.index(nm)]
        meta = dict(gains=meta_gains[b], seed=dict(base=SEED, record=s.index,
                    generator="numpy.random.default_rng([base, record])"))
        records.append(Record(s, pd.DataFrame(cols), meta))
    return records


# --------------------------------------------------------------------------
# the two-gauge strain-energy reconstruction against the truth
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class StrainEnergyCheck:
    """The gauge reconstruction of the link strain energy on one truth-model response.

    Attributes
    ----------
    t : ndarray
        Time after the switch (s).
    V_truth : ndarray
        Strain energy of the truth model's link elements, ``0.5 q^T K_links q`` (J).
    V_gauges : ndarray
        The same from the four noiseless gauge strains by
        :func:`mmlib.strain.gauge_strain_energy` (one element per link), as
        notebook 06 reconstructs it from a record (J).
    kappa_truth, kappa_gauges : float
        κ (1/s) fitted to each with the compendium's window (``KAPPA_WINDOW``).
    """

    t: np.ndarray
    V_truth: np.ndarray
    V_gauges: np.ndarray
    kappa_truth: float
    kappa_gauges: float

    @property
    def ratio(self) -> np.ndarray:
        """``V_gauges / V_truth`` at every sample."""
        return self.V_gauges / self.V_truth


def strain_energy_check(theta_L2: float, theta_S1: float, theta_S2: float, method: str = "im",
                        *, params: TruthParameters | None = None,
                        stiff: StiffPD | None = None, duration: float = DEPLOYMENT_END_S,
                        rate_hz: float = 100.0) -> StrainEnergyCheck:
    """Measure the two-gauge strain-energy reconstruction against the truth model (§6.2).

    The truth plant at the deployment configuration, released at the switch
    from the static deflection the LAURA deployment leaves under the stiff
    SARA gains (Table 6.1), with the record's damping gains as continuous PD
    (no quantisation, noise, rate filter or torque limit: the check isolates
    the reconstruction).  Both strain energies are sampled at ``rate_hz``
    and κ is fitted to each as :func:`mmlib.experiment.experiment_kappa` does.

    Parameters
    ----------
    theta_L2, theta_S1, theta_S2 : float
        Configuration (deg), a point of the experiment grid.
    method : {"pped", "im"}
    params : TruthParameters, optional
    stiff : StiffPD, optional
    duration : float
        Length after the switch (s).
    rate_hz : float

    Returns
    -------
    StrainEnergyCheck
    """
    tp = params if params is not None else TruthParameters.calibrated()
    stiff = stiff or StiffPD()
    spec = Spec("check", "deployment", 0, theta_L2, theta_S1, theta_S2, 0.0, method=method)
    g = _deployment_gains(spec, stiff)
    plant = truth_model(theta_L2, theta_S1, theta_S2, 0.0, sara="full", params=tp)
    n = plant.n
    B, E = plant.B, plant.E
    K_stiff = plant.stiffness_with_gains({"L1": LAURA_GAINS[0], "L2": LAURA_GAINS[1]})
    K_stiff = K_stiff + B[:, 2:5] @ g["stiff_P"] @ E[2:5]
    L1s, L1f, L2s, L2f = TABLE_6_1[int(theta_L2)]
    dev0 = np.radians([L1s - L1f, L2s - L2f])
    q0 = np.linalg.solve(K_stiff, B[:, :2] @ (np.array(LAURA_GAINS) * dev0))
    # after the switch: LAURA at its final reference, SARA with the damping gains
    Kl = plant.stiffness_with_gains({"L1": LAURA_GAINS[0], "L2": LAURA_GAINS[1]})
    A = state_matrix(plant.M, Kl, plant.C, P=g["P"], D=g["D"], B=B[:, 2:5], E=E[2:5])
    dt = 1.0 / rate_hz
    steps = int(round(duration * rate_hz)) + 1
    t = np.arange(steps) * dt
    X = free_response(A, np.concatenate([q0, np.zeros(n)]), t)  # the one response routine
    q = X[:, :n]
    Kl = plant.info["K_links"]
    V_truth = 0.5 * np.einsum("ti,ij,tj->t", q, Kl, q)
    eps = q @ plant.G.T  # microstrain, S1-S4
    fl = FlexibleLink("link", 0.0, 0.0)
    gauges = {gname: dict(link=1 if i < 2 else 2, position_m=tp.gauge_positions[i],
                          half_thickness_m=fl.thickness / 2)
              for i, gname in enumerate(GAUGES)}
    V_g = gauge_strain_energy({gname: eps[:, i] for i, gname in enumerate(GAUGES)}, gauges,
                              fl.E * fl.I, fl.length)

    def kappa_of(V):
        w = KAPPA_WINDOW
        t0 = w.t_start
        if w.peak_search > 0:
            sel = (t >= t0) & (t <= t0 + w.peak_search)
            t0 = float(t[sel][np.argmax(V[sel])])
        return fit_decay(t, V, t_start=t0, method=w.method, offset=w.offset).kappa

    return StrainEnergyCheck(t, V_truth, V_g, kappa_of(V_truth), kappa_of(V_g))
