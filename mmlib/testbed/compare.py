"""Regenerated records compared with the committed ones by what they mean.

Why not bytes
-------------
The records of ``data/raw`` are bit-for-bit reproducible on the machine that
wrote them, and only there.  Another processor's BLAS kernel (measured: an AMD
EPYC with AVX2 against the committed build) computes the design-model gains
and the discretised truth plant to within about 1e-12 relative (the sidecar
gains of ``deploy_L2+060_im_S1-045_S2-090`` differ by 9e-13 to 8e-12), and the
discrete loop of the test bed -- encoder quantisation, torque limits -- turns
that into visible differences of the channels: one encoder count that flips at
one step changes the torque by ``P`` times a count, and the record goes on from
there (that record: strain up to 3.2 µε of a 355 µε peak, ``tau_L1`` up to
0.47 Nm).  The physics of the record, its κ and its fitted modes, does not
change beyond a few parts in 1e4.

How the check judges
--------------------
A regenerated record is

``identical``
    when its two files have the manifest's checksums (same machine);
``within tolerance``
    when every channel agrees with the committed record within
    :data:`TOLERANCES` of the record's :func:`regime` (the largest difference
    over the samples, in the channel's unit), the analysis results agree within the same table -- κ of
    a deployment record (:func:`mmlib.experiment.experiment_kappa`, the
    compendium's window, and the same flag) and the eq. 2.5 fit of each gauge
    of an impact record (:func:`mmlib.impact.fit_impact_record`: both
    frequencies and damping ratios) -- and every number of the sidecar agrees
    within :data:`META_RTOL` relative (its text exactly);
``differs``
    otherwise; the check fails and names the record, the quantity, the
    difference and the tolerance.

Where the tolerances come from
------------------------------
:func:`mmlib.testbed.sensitivity.sensitivity_ensemble` emulates another
machine: each record of a sample of every series
(:func:`~mmlib.testbed.sensitivity.ensemble_specs`) is simulated again with its
inputs jittered by 1e-12 relative (:class:`~mmlib.testbed.experiments.Perturbation`:
discretised plant, gains, initial state), in several members, and a deliberate
1 % error of the damping gains is simulated beside them.
:func:`~mmlib.testbed.sensitivity.tolerance_table` takes the largest difference of each quantity over the
jittered members and multiplies it by :data:`MARGIN`; the values of
:data:`TOLERANCES` are those, rounded up to one significant digit and never
below the last printed digit of the channel (tested:
``tests/test_regeneration.py``).  The table ``regeneration_sensitivity`` and
notebook T show the spread, the tolerance and the gain error side by side.

References
----------
Van Vliet (1997), §2.4.1, §2.5.2, §6.1-6.2 (the records and their analysis).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import data as data_mod
from ..experiment import SATURATED_SHARE, experiment_kappa, saturation_share
from ..impact import fit_impact_record

__all__ = ["TOLERANCES", "META_RTOL", "MARGIN", "REGIMES", "FLAG_MAY_CHANGE", "regime",
           "Comparison",
           "analysis_results", "record_differences", "compare_records"]

#: Factor between the largest difference an ensemble member showed and the tolerance
#: (:mod:`mmlib.testbed.sensitivity`).
MARGIN = 3.0
#: Relative tolerance of every number in a sidecar (gains: measured 8e-12 across machines).
META_RTOL = 1e-9

#: The regimes of :func:`regime`: how strongly a record's loop amplifies rounding.
REGIMES = ("impact", "linear", "saturated", "marginal")
#: Regimes in which the κ flag itself may change with rounding: in 2 of the 52 saturated
#: records the jitter ensemble's version was refused ("0.00 oscillations of V in the fit
#: window": the limit cycle's energy does not decay), where the unperturbed one was
#: fitted.  There a flag change is reported as a note, and κ is compared only when both
#: versions were fitted.
FLAG_MAY_CHANGE = ("saturated",)


def regime(rec: data_mod.Record) -> str:
    """How a record's loop treats a rounding difference (the committed record decides).

    ``impact``
        An impact test: LAURA on proportional gains through the encoders, SARA locked.
    ``linear``
        A deployment whose SARA torques stay within their limits after the switch: a
        flipped encoder count leaves a difference of a few counts and µε.
    ``saturated``
        A deployment with a SARA torque at its limit for more than
        :data:`mmlib.experiment.SATURATED_SHARE` of the samples after the switch (the
        P-PED records whose discrete loop is linearly unstable, notebook 06): a limit
        cycle, whose phase a rounding difference moves, so the channels differ by tens
        of µε while κ of the envelope does not.
    ``marginal``
        The ``full`` series (eq. 3.24 P-PED, ``P`` and ``D`` of rank 2): one direction
        of SARA has neither stiffness nor damping, and the joint angles random-walk
        with the quantisation by degrees.
    """
    if rec.kind == "impact":
        return "impact"
    if (rec.meta.get("configuration") or {}).get("series") == "full":
        return "marginal"
    share = saturation_share(rec)["sat_after_share"]
    return "saturated" if share > SATURATED_SHARE else "linear"


#: Largest difference a regenerated record may show, per :func:`regime` and quantity, in
#: the quantity's unit (channels: the name's unit; ``kappa_se``: ``|Δκ|`` of the
#: compendium's κ in units of the committed fit's standard error; the impact fit's ``mode1_hz``, ``mode2_hz`` in Hz and ``zeta1``,
#: ``zeta2``, each the largest over the four gauges).  :data:`MARGIN` x the ensemble's
#: largest spread, rounded up to one significant digit, never below the channel's last
#: printed digit: :func:`mmlib.testbed.sensitivity.derived_tolerances` of the committed
#: ``regeneration_sensitivity`` (a test checks they are equal; notebook T).
#: In a saturated record a SARA torque swings between its limits in a limit cycle whose
#: phase rounding moves: its tolerance exceeds the channel's range (``tau_S1``: 9 Nm
#: against +-1.36 Nm), so it is not checked there; κ and the sidecar still are.
TOLERANCES: dict[str, dict[str, float]] = {
    "impact": {
        "S1_microstrain": 2, "S2_microstrain": 0.8, "S3_microstrain": 1, "S4_microstrain": 2,
        "theta_L1_deg": 0.006, "theta_L2_deg": 0.006, "tau_L1_Nm": 0.8, "tau_L2_Nm": 0.4,
        "mode1_hz": 0.0002, "zeta1": 8e-05, "mode2_hz": 0.0002, "zeta2": 3e-05,
    },
    "linear": {
        "S1_microstrain": 30, "S2_microstrain": 50, "S3_microstrain": 50, "S4_microstrain": 50,
        "theta_S1_deg": 0.7, "theta_S2_deg": 1, "theta_S3_deg": 2, "theta_L1_deg": 0.02,
        "theta_L2_deg": 0.02, "tau_S1_Nm": 3, "tau_S2_Nm": 4, "tau_S3_Nm": 0.03,
        "tau_L1_Nm": 3, "tau_L2_Nm": 2, "kappa_se": 8,
    },
    "saturated": {
        "S1_microstrain": 200, "S2_microstrain": 500, "S3_microstrain": 500,
        "S4_microstrain": 500, "theta_S1_deg": 3, "theta_S2_deg": 4, "theta_S3_deg": 5,
        "theta_L1_deg": 0.2, "theta_L2_deg": 0.2, "tau_S1_Nm": 9, "tau_S2_Nm": 6,
        "tau_S3_Nm": 0.03, "tau_L1_Nm": 20, "tau_L2_Nm": 9, "kappa_se": 8,
    },
    "marginal": {
        "S1_microstrain": 7, "S2_microstrain": 30, "S3_microstrain": 30, "S4_microstrain": 30,
        "theta_S1_deg": 20, "theta_S2_deg": 20, "theta_S3_deg": 2, "theta_L1_deg": 0.02,
        "theta_L2_deg": 0.02, "tau_S1_Nm": 3, "tau_S2_Nm": 4, "tau_S3_Nm": 0.2, "tau_L1_Nm": 2,
        "tau_L2_Nm": 0.8, "kappa_se": 4,
    },
}


def analysis_results(rec: data_mod.Record) -> dict:
    """The analysis results the check compares: κ of a deployment, the fit of an impact.

    Returns
    -------
    dict
        Deployment: ``kappa_per_s``, its standard error ``kappa_stderr_per_s`` and
        ``kappa_flag`` (:func:`experiment_kappa` with the compendium's window).  Impact: ``mode1_hz``, ``mode2_hz``,
        ``zeta1``, ``zeta2`` per gauge, keyed ``S1_mode1_hz`` ... (eq. 2.5 fit,
        :func:`fit_impact_record`).
    """
    if rec.kind == "deployment":
        k = experiment_kappa(rec)
        return {"kappa_per_s": float(k.kappa), "kappa_stderr_per_s": float(k.stderr),
                "kappa_flag": k.flag.split(":")[0]}
    out = {}
    for gf in fit_impact_record(rec, start="pulse"):  # Table 2.5 reading (§2.4.2)
        f = gf.fit
        for m in range(2):
            out[f"{gf.gauge}_mode{m + 1}_hz"] = float(f.freq_hz[m])
            out[f"{gf.gauge}_zeta{m + 1}"] = float(f.zeta[m])
    return out


def _result_quantity(key: str) -> str:
    """``S3_mode1_hz`` -> ``mode1_hz`` (the tolerance is one over the gauges)."""
    head, _, rest = key.partition("_")
    return rest if head.startswith("S") and head[1:].isdigit() and rest else key


def record_differences(a: data_mod.Record, b: data_mod.Record, *,
                       results_a: dict | None = None) -> dict:
    """Largest absolute difference of every channel and analysis result of two records.

    Parameters
    ----------
    a, b : mmlib.data.Record
        Two versions of one record (same channels and rows).
    results_a : dict, optional
        :func:`analysis_results` of ``a``, when the caller has it already.

    Returns
    -------
    dict
        Quantity -> largest absolute difference (channel names, and the quantities of
        :func:`analysis_results`, the impact fits' taken as the largest over the gauges;
        κ as ``kappa_se``, in units of ``a``'s standard error); ``kappa_flag`` ->
        ``(flag_a, flag_b)`` for deployments.

    Raises
    ------
    ValueError
        When the channels or the number of rows differ.
    """
    if list(a.frame.columns) != list(b.frame.columns):
        raise ValueError(f"channels differ: {list(a.frame.columns)} vs {list(b.frame.columns)}")
    if len(a.frame) != len(b.frame):
        raise ValueError(f"rows differ: {len(a.frame)} vs {len(b.frame)}")
    out: dict = {}
    for c in a.frame.columns:
        out[c] = float(np.max(np.abs(a.frame[c].to_numpy(float) - b.frame[c].to_numpy(float))))
    ra = analysis_results(a) if results_a is None else results_a
    rb = analysis_results(b)
    for k, va in ra.items():
        vb = rb[k]
        if isinstance(va, str):
            out[k] = (va, vb)
            continue
        if k == "kappa_stderr_per_s":
            continue
        if k == "kappa_per_s":
            # in units of the committed fit's standard error: a difference the fit itself
            # cannot resolve is no difference (the records' κ span 0.04-0.7 1/s, their
            # standard errors 1e-4-3e-3 1/s)
            se = ra["kappa_stderr_per_s"]
            fin = math.isfinite(va) and math.isfinite(vb) and math.isfinite(se) and se > 0
            out["kappa_se"] = (abs(va - vb) / se if fin else
                               0.0 if (math.isnan(va) and math.isnan(vb)) else math.inf)
            continue
        q = _result_quantity(k)
        d = abs(va - vb) if (math.isfinite(va) and math.isfinite(vb)) else (
            0.0 if (math.isnan(va) and math.isnan(vb)) else math.inf)
        out[q] = max(out.get(q, 0.0), d)
    return out


def _meta_problems(ma, mb, path: str = "") -> list[str]:
    """Differences of two sidecars: numbers beyond :data:`META_RTOL`, any other change."""
    if isinstance(ma, dict) and isinstance(mb, dict):
        out = []
        for k in sorted(set(ma) | set(mb)):
            if k not in ma or k not in mb:
                out.append(f"sidecar field {path + k!r} only in one record")
            else:
                out += _meta_problems(ma[k], mb[k], f"{path}{k}.")
        return out
    if isinstance(ma, list) and isinstance(mb, list):
        if len(ma) != len(mb):
            return [f"sidecar field {path.rstrip('.')!r}: lengths {len(ma)} and {len(mb)}"]
        out = []
        for i, (u, v) in enumerate(zip(ma, mb)):
            out += _meta_problems(u, v, f"{path.rstrip('.')}[{i}].")
        return out
    num = (int, float)
    if isinstance(ma, num) and isinstance(mb, num) and not isinstance(ma, bool) \
            and not isinstance(mb, bool):
        a, b = float(ma), float(mb)
        scale = max(abs(a), abs(b))
        if a == b or abs(a - b) <= META_RTOL * scale:
            return []
        return [f"sidecar field {path.rstrip('.')!r}: {a!r} vs {b!r} "
                f"(relative {abs(a - b) / scale:.1e} > {META_RTOL:g})"]
    if ma != mb:
        return [f"sidecar field {path.rstrip('.')!r}: {ma!r} vs {mb!r}"]
    return []


@dataclass
class Comparison:
    """A regenerated record against the committed one.

    Attributes
    ----------
    record : str
        Record id.
    status : {"identical", "within tolerance", "differs"}
    largest : tuple or None
        ``(quantity, difference, tolerance)`` of the quantity closest to (or furthest
        beyond) its tolerance; None when identical.
    problems : list of str
        Why the record differs (empty otherwise).
    notes : list of str
        Differences the regime allows that are worth saying (a κ flag change in a
        saturated record).
    differences : dict
        Quantity -> largest absolute difference (empty when identical).
    """

    record: str
    status: str
    largest: tuple | None = None
    problems: list = field(default_factory=list)
    differences: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status != "differs"

    def line(self) -> str:
        """One line of text: ``<record>: identical`` or with the largest difference."""
        if self.status == "identical":
            return f"{self.record}: identical"
        if self.status == "within tolerance":
            q, d, tol = self.largest
            extra = "".join(f"; {n}" for n in self.notes)
            return (f"{self.record}: equal within tolerance (largest difference {q} "
                    f"{d:.3g}, {d / tol:.0%} of its tolerance {tol:g}){extra}")
        return f"{self.record}: DIFFERS: " + "; ".join(self.problems)

    def as_dict(self) -> dict:
        """The same facts as :meth:`line`, for ``--json``."""
        def num(x):  # JSON has no inf / nan: a missing result on one side is null
            return float(x) if math.isfinite(x) else None

        d = dict(record=self.record, status=self.status, problems=list(self.problems),
                 notes=list(self.notes))
        if self.largest is not None:
            q, diff, tol = self.largest
            d["largest"] = dict(quantity=q, difference=num(diff), tolerance=tol)
        d["differences"] = {k: (list(v) if isinstance(v, tuple) else num(v))
                            for k, v in self.differences.items()}
        return d


def compare_records(committed, regenerated, *, identical: bool = False,
                    tolerances: dict | None = None) -> Comparison:
    """Compare a regenerated record with the committed one.

    Parameters
    ----------
    committed, regenerated : path or mmlib.data.Record
        The two versions (anything :func:`mmlib.data.read_record` accepts).
    identical : bool
        The caller found the files byte-equal (their checksums): nothing is read.
    tolerances : dict, optional
        Quantity -> tolerance for this record (default: :data:`TOLERANCES` of the
        committed record's :func:`regime`).

    Returns
    -------
    Comparison
    """
    a = committed if isinstance(committed, data_mod.Record) else data_mod.read_record(
        committed, verify=False)
    if identical:
        return Comparison(a.name, "identical")
    b = regenerated if isinstance(regenerated, data_mod.Record) else data_mod.read_record(
        regenerated, verify=False)
    reg = regime(a)
    tol = tolerances if tolerances is not None else TOLERANCES[reg]
    problems = _meta_problems(a.meta, b.meta)
    notes: list = []
    try:
        diffs = record_differences(a, b)
    except ValueError as exc:
        return Comparison(a.name, "differs", None, problems + [str(exc)])
    worst = None
    flag = diffs.get("kappa_flag")
    if flag is not None and flag[0] != flag[1] and reg in FLAG_MAY_CHANGE:
        notes.append(f"kappa flag {flag[0]} -> {flag[1]} (allowed in the {reg} regime)")
        diffs = {k: v for k, v in diffs.items() if k not in ("kappa_flag", "kappa_se")}
    for q, d in diffs.items():
        if isinstance(d, tuple):
            if d[0] != d[1]:
                problems.append(f"{q}: {d[0]!r} vs {d[1]!r}")
            continue
        if q not in tol:
            if d > 0:
                problems.append(f"{q}: differs by {d:.3g} and has no tolerance")
            continue
        if not d <= tol[q]:
            problems.append(f"{q}: differs by {d:.3g} > tolerance {tol[q]:g}")
        r = d / tol[q]
        if worst is None or r > worst[0]:
            worst = (r, q, d, tol[q])
    largest = None if worst is None else worst[1:]
    return Comparison(a.name, "differs" if problems else "within tolerance", largest,
                      problems, diffs, notes)
