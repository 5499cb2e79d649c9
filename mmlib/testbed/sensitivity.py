"""How far another machine's rounding moves a record: the ensemble behind the tolerances.

:func:`sensitivity_ensemble` simulates a sample of the records of every series
(:func:`ensemble_specs`) once as committed and again in several *members*
whose inputs are jittered by :data:`ENSEMBLE_REL` relative
(:class:`~mmlib.testbed.experiments.Perturbation`: the discretised truth
plant, the hold and damping gains, the initial deflection), plus one member
with the damping gains 1 % off; every version is written and read back as a
record file (the CSV's printed digits are part of a record) and compared with
:func:`mmlib.testbed.compare.record_differences`.  :func:`tolerance_table`
reduces it to one row per regime (:func:`mmlib.testbed.compare.regime`) and quantity: the largest spread over
the jittered members, the tolerance that :mod:`mmlib.testbed.compare` uses, and
what the 1 % gain error does to the same quantity.

Why 1e-12: the gains that two machines computed for the same record differ by
9e-13 to 8e-12 relative (``deploy_L2+060_im_S1-045_S2-090``, AMD EPYC against
the committed build), so the jitter is of the size of the difference itself;
notebook T shows how the spread depends on the size (it hardly does: once an
encoder count flips, the record's differences are those of the loop, not of
the jitter).

References
----------
Van Vliet (1997), §2.5.2 (the instruments whose quantisation amplifies rounding), §6.1.
"""

from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from .. import data as data_mod
from .campaign import all_specs
from ..paths import DATA_RAW
from .compare import (MARGIN, REGIMES, TOLERANCES, analysis_results, record_differences,
                      regime)
from .experiments import Perturbation, Spec, simulate
from .records import FLOAT_FORMATS, default_settings, write_record
from ..parallel import pmap
from ..progress import Progress
from ..testing import round_up

__all__ = ["ENSEMBLE_REL", "ENSEMBLE_MEMBERS", "PER_GROUP", "SATURATED", "GAIN_ERROR",
           "GAIN_ERROR_EVERY", "ENSEMBLE_JOBS", "ensemble_specs",
           "sensitivity_ensemble", "tolerance_table", "derived_tolerances", "round_up",
           "gain_error_detection", "resolution"]

#: Relative jitter of the ensemble (the size of the cross-machine differences measured).
ENSEMBLE_REL = 1e-12
#: Jittered members per sampled record.  One: a record's jittered difference agrees with
#: the difference another machine makes within a factor of about 3 either way (measured
#: record by record on an AMD EPYC), so the tolerance is limited by how many *records*
#: are sampled (the tail across records), not by members per record.
ENSEMBLE_MEMBERS = 1
#: Records sampled per (LAURA angle, method, series) group, and saturated grid P-PED
#: records per LAURA angle (:func:`ensemble_specs`): the saturated records and the
#: special series, whose differences have the longest tails, are sampled whole
#: (:func:`_spread` returns every member when asked for at least as many).
PER_GROUP, SATURATED = 8, 52
#: The deliberate damping-gain error simulated beside the ensemble (relative), on every
#: :data:`GAIN_ERROR_EVERY`-th sampled deployment.
GAIN_ERROR = 0.01
GAIN_ERROR_EVERY = 3
#: Worker processes of :func:`sensitivity_ensemble`.
ENSEMBLE_JOBS = 2


def ensemble_specs(per_group: int = PER_GROUP, saturated: int = SATURATED,
                   root=DATA_RAW) -> list[Spec]:
    """A sample of every series of :func:`mmlib.testbed.campaign.all_specs`.

    ``per_group`` records of each (LAURA angle, method, series) group of deployments,
    spread evenly through the group in seed order, each step one further (so that on
    the grid, which runs through ``theta_S2`` fastest, the picks differ in both
    angles); ``saturated`` more of each LAURA angle's grid P-PED records whose
    committed version (under ``root``) is saturated after the switch (regime
    ``saturated`` of :func:`mmlib.testbed.compare.regime`), spread the same way; and
    every impact record.
    """
    groups: dict = {}
    for s in all_specs():
        key = (s.kind, s.theta_L2 if s.kind == "deployment" else 0.0, s.method, s.series)
        groups.setdefault(key, []).append(s)
    out = []
    for key, g in groups.items():
        if key[0] == "impact":
            out += g
            continue
        out += _spread(g, per_group)
        if key[2] == "pped" and key[3] == "grid" and saturated:
            sat = []
            for s in g:
                c = Path(root) / "deployment" / f"{s.record_id}.csv.gz"
                if s in out or not c.exists():
                    continue
                if regime(data_mod.read_record(c, verify=False)) == "saturated":
                    sat.append(s)
            out += _spread(sat, saturated)
    return out


def _spread(g: list, n: int) -> list:
    """``min(n, len(g))`` distinct members of ``g`` spread through it, in ``g``'s order.

    Pick ``i`` is ``i * (step + 1)`` (``step = len(g) // n``), each step one further;
    where that wraps onto a pick already made, the first unpicked member after it is
    taken, so that ``n >= len(g)`` returns all of ``g`` (before test bed 1.4 the wrap
    collapsed picks: 3 of the 6 special records of a LAURA angle, half of the
    saturated ones).
    """
    if not g or n <= 0:
        return []
    if n >= len(g):
        return list(g)
    step = len(g) // n
    picked: set = set()
    for i in range(n):
        j = (i * step + i) % len(g)
        while j in picked:
            j = (j + 1) % len(g)
        picked.add(j)
    return [g[i] for i in sorted(picked)]


#: The record channels' units (the other quantities are analysis results).
_CHANNEL_UNITS = ("s", "microstrain", "deg", "Nm")


def resolution(quantity: str) -> float:
    """The last printed digit of a channel in a record file (0 for analysis results)."""
    unit = quantity.rsplit("_", 1)[-1]
    if quantity != "kappa_se" and "_" in quantity and unit in _CHANNEL_UNITS:
        return 10.0 ** -FLOAT_FORMATS[unit]
    return 0.0


def _unit(quantity: str) -> str:
    if quantity == "kappa_se":
        return "stderr"
    if quantity.endswith("_hz"):
        return "Hz"
    if quantity.startswith("zeta"):
        return "1"
    return quantity.rsplit("_", 1)[-1]


def _as_records(recs, settings, tmp) -> list[data_mod.Record]:
    out = []
    for r in recs:
        c, _ = write_record(tmp, r, **settings)
        out.append(data_mod.read_record(c, verify=False))
    return out


def _simulate_chunk(args) -> list:
    specs, perturb = args
    return simulate(specs, perturb=perturb, **default_settings())


def sensitivity_ensemble(specs: list[Spec] | None = None, *, members: int = ENSEMBLE_MEMBERS,
                         rel: float = ENSEMBLE_REL, gain_error: float = GAIN_ERROR,
                         gain_error_every: int = GAIN_ERROR_EVERY, jobs: int = ENSEMBLE_JOBS,
                         progress=False) -> pd.DataFrame:
    """Differences of jittered regenerations from the unperturbed record.

    Parameters
    ----------
    specs : list of Spec, optional
        Default :func:`ensemble_specs`.
    members : int
        Jittered members per record (seeds 1 .. members).
    rel : float
        Relative jitter (:class:`~mmlib.testbed.experiments.Perturbation`).
    gain_error : float
        One more member with the damping gains scaled by ``1 + gain_error`` and no
        jitter (0 leaves it out), on every ``gain_error_every``-th deployment.
    gain_error_every : int
    jobs : int
        Worker processes (the deployments are split between them by
        :func:`mmlib.parallel.pmap`; each record's arithmetic does not depend on its
        batch).
    progress : file-like, None or False
        Where :class:`mmlib.progress.Progress` prints a line per tenth of the
        simulated batches (None: the terminal); default False, silent.

    Returns
    -------
    pandas.DataFrame
        One row per record, member and quantity: ``record, kind, regime, series, method,
        laura2_deg, member, perturbation`` (``jitter`` or ``gain error``), ``rel``,
        ``quantity, unit, value`` (the unperturbed record's peak ``|x|`` of a channel,
        or its analysis result), ``difference`` (largest absolute difference, in
        ``unit``), and ``flag_changed`` (deployments' κ flag).
    """
    specs = ensemble_specs() if specs is None else list(specs)
    st = default_settings()
    rows = []
    for kind in ("impact", "deployment"):
        ks = [s for s in specs if s.kind == kind]
        if not ks:
            continue
        runs = []
        for i, s in enumerate(ks):
            runs.append((s, None))
            runs += [(s, Perturbation(rel, m)) for m in range(1, members + 1)]
            if kind == "deployment" and gain_error and i % gain_error_every == 0:
                runs.append((s, Perturbation(0.0, 0, 1.0 + gain_error)))
        n = max(1, min(jobs, len(runs) // 8))
        # batches of about 8 runs, several per worker, so that progress can be told; each
        # record's arithmetic does not depend on its batch
        k = max(n, len(runs) // 8)
        cut = np.linspace(0, len(runs), k + 1).round().astype(int)
        chunks = [([s for s, _ in runs[a:b]], [p for _, p in runs[a:b]])
                  for a, b in zip(cut[:-1], cut[1:])]
        bar = Progress(f"sensitivity ensemble: {kind} batches", len(chunks), stream=progress)
        recs = []
        with contextlib.closing(pmap(_simulate_chunk, chunks, jobs=n, progress=bar)) as parts:
            for part in parts:  # in chunk order: deterministic
                recs += part
        with tempfile.TemporaryDirectory(prefix="mmlib-ensemble-") as tmp:
            # one folder per run: the same record id is written several times
            read = []
            for i, r in enumerate(recs):
                read += _as_records([r], st, f"{tmp}/{i}")
        base = {}
        for (s, p), rec in zip(runs, read):
            if p is None:
                res = analysis_results(rec)
                base[s.record_id] = (rec, res, _base_values(rec, res), regime(rec))
                continue
            b, res, vals, reg = base[s.record_id]
            diffs = record_differences(b, rec, results_a=res)
            for q, d in diffs.items():
                if q == "kappa_flag":
                    continue
                row = dict(record=s.record_id, kind=kind, regime=reg, series=s.series if kind ==
                           "deployment" else "impact", method=s.method or None,
                           laura2_deg=s.theta_L2, member=p.member,
                           perturbation="jitter" if p.gain_scale == 1.0 else "gain error",
                           rel=p.rel if p.gain_scale == 1.0 else p.gain_scale - 1.0,
                           quantity=q, unit=_unit(q), value=vals.get(q, np.nan),
                           difference=float(d), flag_changed=None)
                if q == "kappa_se":
                    fa, fb = diffs["kappa_flag"]
                    row["flag_changed"] = bool(fa != fb)
                rows.append(row)
    return pd.DataFrame(rows)


def _base_values(rec: data_mod.Record, res: dict) -> dict:
    vals = {c: float(np.max(np.abs(rec.frame[c].to_numpy(float)))) for c in rec.frame.columns}
    for k, v in res.items():
        if isinstance(v, str):
            continue
        if k == "kappa_per_s":
            vals["kappa_se"] = v  # the value beside it is κ itself (1/s)
            continue
        if k == "kappa_stderr_per_s":
            continue
        q = k.split("_", 1)[1] if k[:1] == "S" and k[1:2].isdigit() else k
        vals[q] = max(vals.get(q, -np.inf), v) if q != k else v
    return vals


def derived_tolerances(table: pd.DataFrame) -> dict:
    """The tolerances a :func:`tolerance_table` implies: regime -> quantity ->
    :func:`round_up` of its ``derived_tolerance`` (time stamps left out: not computed).
    :data:`mmlib.testbed.compare.TOLERANCES` holds these values for the committed table."""
    out: dict = {}
    for r in table.itertuples():
        if r.quantity != "time_s":
            out.setdefault(r.regime, {})[r.quantity] = round_up(r.derived_tolerance)
    return out


def tolerance_table(ensemble: pd.DataFrame, tolerances: dict | None = None) -> pd.DataFrame:
    """One row per regime and quantity: spread, tolerance, and the gain error's effect.

    Parameters
    ----------
    ensemble : pandas.DataFrame
        :func:`sensitivity_ensemble`'s table.
    tolerances : dict, optional
        Default :data:`mmlib.testbed.compare.TOLERANCES`.

    Returns
    -------
    pandas.DataFrame
        ``regime, quantity, unit, records, members, spread`` (largest difference over the
        jittered members), ``spread_median`` (median over records of each record's
        largest), ``resolution`` (last printed digit), ``derived_tolerance``
        (:data:`~mmlib.testbed.compare.MARGIN` x spread, at least the resolution),
        ``tolerance`` (the one the check uses), ``gain_error_min``, ``gain_error_max``
        (difference the 1 % gain error makes, smallest and largest over the records),
        ``gain_error_detected_share`` (records on which it exceeds the tolerance),
        ``flag_changes`` (jittered versions whose κ flag changed: their κ difference is
        left out of the spread).
    """
    tol = TOLERANCES if tolerances is None else tolerances
    rows = []
    order = {r: i for i, r in enumerate(REGIMES)}
    ens = ensemble.sort_values("regime", key=lambda c: c.map(order), kind="stable")
    for (reg, q), g in ens.groupby(["regime", "quantity"], sort=False):
        jit = g[g.perturbation == "jitter"]
        ge = g[g.perturbation == "gain error"]
        fin = jit[np.isfinite(jit.difference)]  # a refused κ on one side: a flag change
        per_rec = fin.groupby("record").difference.max()
        spread = float(fin.difference.max())
        res = resolution(q)
        t = tol.get(reg, {}).get(q, np.nan)
        rows.append(dict(
            regime=reg, quantity=q, unit=g.unit.iloc[0], records=int(jit.record.nunique()),
            members=int(jit.member.nunique()), spread=spread,
            spread_median=float(per_rec.median()), resolution=res,
            derived_tolerance=max(MARGIN * spread, res), tolerance=t,
            gain_error_min=float(ge.difference.min()) if len(ge) else np.nan,
            gain_error_max=float(ge.difference.max()) if len(ge) else np.nan,
            gain_error_detected_share=(float((ge.difference > t).mean()) if len(ge)
                                       else np.nan),
            flag_changes=int(jit.flag_changed.fillna(False).astype(bool).sum())))
    return pd.DataFrame(rows)


def gain_error_detection(ensemble: pd.DataFrame, tolerances: dict | None = None) -> pd.DataFrame:
    """Per regime: on how many sampled records the 1 % gain error shows in the data.

    The sidecar's gains always show it (1e-2 against :data:`~mmlib.testbed.compare.
    META_RTOL`); this asks whether the record's data alone would, were the sidecar
    silent.

    Returns
    -------
    pandas.DataFrame
        ``regime, records, by_kappa`` (records whose ``kappa_se`` exceeds its
        tolerance), ``by_any_channel`` (records with any channel beyond its tolerance),
        ``by_data`` (either).
    """
    tol = TOLERANCES if tolerances is None else tolerances
    ge = ensemble[ensemble.perturbation == "gain error"]
    rows = []
    for reg in REGIMES:
        g = ge[ge.regime == reg]
        if g.empty:
            continue
        lim = g.quantity.map(lambda q: tol.get(reg, {}).get(q, np.inf))
        over = g.assign(over=g.difference > lim)
        per = over.groupby("record")
        k = per.apply(lambda d: bool(d[d.quantity == "kappa_se"].over.any()), include_groups=False)
        ch = per.apply(lambda d: bool(d[d.quantity != "kappa_se"].over.any()), include_groups=False)
        rows.append(dict(regime=reg, records=int(len(k)), by_kappa=int(k.sum()),
                         by_any_channel=int(ch.sum()), by_data=int((k | ch).sum())))
    return pd.DataFrame(rows)
