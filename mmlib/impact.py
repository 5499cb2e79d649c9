"""Impact-test analysis of §2.4.2: eq. 2.5 fits of impact records.

The records are read through :mod:`mmlib.data` (schema and manifest checks)
and fitted with :func:`mmlib.fitting.fit_decaying_sinusoids`;
:mod:`mmlib.testbed` is never imported, so a laboratory record in the same
schema is analysed the same way.  The tables built on these fits (Table 2.5,
Table 2.6) are in :mod:`mmlib.results.ch2`; the Figure 2.9-style plot is
:func:`mmlib.plotting.figure_2_9`.

The fit window
--------------
eq. 2.5 describes the free decay, which starts when the pulse has ended and
the on-line gauge average (§2.5.2: 4000 Hz averaged to 100 Hz) no longer holds
samples from the pulse: :func:`free_decay_start` is the first sample at or
after ``impact.duration_s + gauge_average_samples / gauge_sample_rate_hz``
(0.005 s + 0.010 s for the test-bed records, so the fit starts at 0.02 s);
``t >= 0`` when a record lacks those fields.  Times are counted from the
impact, ``event_time_s`` of the sidecar (0 when absent).

Offset
------
By default each gauge's fit has a constant term as well (``offset=True``):
real gauges carry an offset, which the literal eq. 2.5 would absorb into the
slowest mode and so bias ζ₁.  The window ends with the
record (10 s, §2.4.1).

References
----------
Van Vliet (1997), §2.4.1-2.4.2, eq. 2.5, Figures 2.8-2.9, Table 2.5, §2.5.2.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from . import data
from .fitting import SinusoidFit, fit_decaying_sinusoids

__all__ = ["GAUGES", "GaugeFit", "free_decay_start", "fit_impact_record", "impact_records"]

#: Strain-gauge channels of the LAURA-SARA impact records (§2.4.1, Figure 2.7).
GAUGES = ("S1", "S2", "S3", "S4")


@dataclass
class GaugeFit:
    """One gauge of one record and its eq. 2.5 fit."""

    record: str
    config: str | None
    gauge: str
    t: np.ndarray
    y: np.ndarray
    fit: SinusoidFit


def free_decay_start(meta: dict) -> float:
    """Earliest time (s) whose gauge sample holds no part of the impact pulse.

    ``impact.duration_s + gauge_average_samples / gauge_sample_rate_hz`` from
    the sidecar (0 for any field that is missing).
    """
    imp = meta.get("impact") or {}
    t_end = float(imp.get("duration_s", 0.0) or 0.0)
    n_avg = meta.get("gauge_average_samples")
    fs_g = meta.get("gauge_sample_rate_hz")
    if n_avg and fs_g:
        t_end += float(n_avg) / float(fs_g)
    return t_end


def fit_impact_record(record: data.Record | str | os.PathLike, gauges=None, *,
                      n_modes: int = 2, manifest=None, offset: bool = True,
                      band: tuple[float, float] | None = None) -> list[GaugeFit]:
    """Fit eq. 2.5 to every strain gauge of an impact record.

    Parameters
    ----------
    record : Record or path
        A :class:`mmlib.data.Record` or anything :func:`mmlib.data.read_record`
        accepts.
    gauges : list of str, optional
        Default all ``S*_microstrain`` channels of the record.
    n_modes : int, default 2
        Decaying sinusoids per gauge (2 as eq. 2.5; 1 or 3+ for other rigs).
    manifest : path, optional
        Passed to :func:`mmlib.data.read_record`.
    offset : bool, default True
        Fit a constant per gauge as well (eq. 2.5 plus ``c``): a strain gauge
        always carries an offset (bridge balance, temperature), which eq. 2.5
        without it would fold into the slowest mode's decay.  False is the
        literal eq. 2.5.
    band : (float, float), optional
        DFT search band (Hz) for the initial estimates (default: 1/T to 95 %
        of Nyquist).

    Returns
    -------
    list of GaugeFit
        Times ``t`` from the impact (``time_s - event_time_s``).

    Raises
    ------
    mmlib.data.DataError
        For a record that fails the schema or checksum checks, is not an
        impact record (field ``kind``), or whose ``event_time_s`` lies outside
        its time stamps.
    ValueError
        From the fit, with the record and gauge prefixed to the message.
    """
    rec = record if isinstance(record, data.Record) else data.read_record(record,
                                                                          manifest=manifest)
    data.require_kind(rec, "impact", "fit-impact")
    gauges = list(gauges) if gauges is not None else rec.gauges
    if not gauges:
        raise data.DataError(rec.json_path, "channels",
                             "no strain-gauge channels (S*_microstrain)")
    t0 = free_decay_start(rec.meta)
    te = data.event_time(rec, t0)
    t_all = rec.t - te
    sel = t_all >= t0 - 1e-9
    cfg = (rec.meta.get("configuration") or {}).get("config")
    fmin, fmax = (None, None) if band is None else (float(band[0]), float(band[1]))
    out = []
    for g in gauges:
        try:
            y = rec.channel(g)
        except KeyError as exc:
            raise data.DataError(rec.json_path, "channels", exc.args[0]) from None
        try:
            f = fit_decaying_sinusoids(t_all[sel], y[sel], n_modes, offset=offset, fmin=fmin,
                                       fmax=fmax)
        except ValueError as exc:
            raise ValueError(f"record {rec.name}, gauge {g}: {exc}") from exc
        out.append(GaugeFit(rec.name, cfg, g, t_all, y, f))
    return out


def impact_records() -> dict[str, object]:
    """Sidecars of the impact records under ``data/raw``, by configuration (I-IV)."""
    out = {}
    for p in data.list_records("impact"):
        rec_meta = data.read_record(p).meta  # validated (and checksummed) before any fit
        cfg = rec_meta["configuration"].get("config")
        if cfg is not None:
            out[cfg] = p
    return out


