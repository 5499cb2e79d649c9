"""The virtual LAURA-SARA test bed: a stand-in for the laboratory.

The thesis's measurements are not public.  This package simulates the
experiments the thesis ran -- the impact tests of §2.4.1 and the deployment
experiments of §6.1 -- on a *truth model* deliberately richer than the design
model of :mod:`mmlib.models`, through the instruments of §2.5.2, and writes
the records to ``data/raw/``.  The analysis code must never import this
package: it reads the records as if they came from the laboratory.

Modules
-------
:mod:`~mmlib.testbed.truth`
    :class:`TruthParameters`, :func:`truth_model` (multi-element links,
    coupler compliance, compliant SARA locks, damping, torque limits).
:mod:`~mmlib.testbed.calibrate`
    The least-squares fit of the couplers to Table 2.5 and of the air-bearing
    drag to the structural damping of §6.2 (``python -m mmlib.testbed.calibrate``).
:mod:`~mmlib.testbed.instruments`
    Encoders, FIR rate filter, strain gauges, exact ZOH discretisation.
:mod:`~mmlib.testbed.experiments`
    The experiments, the stiff-PD hold and the batched discrete closed-loop
    simulation.
:mod:`~mmlib.testbed.campaign`
    Every record in seed order: the §6.1 grid and §6.2.1's other P-PED
    experiments (special configurations, full matrices, undecoupled gains).
:mod:`~mmlib.testbed.diagnostics`
    The loop taken apart: closed loops, delay margins, the loss budget.
:mod:`~mmlib.testbed.records`
    Record files, sidecars, manifest, regeneration
    (``python -m mmlib testbed [--check | --write]``).

References
----------
Van Vliet (1997), §2.3-2.5, §6.1-6.2.
"""

from .records import TESTBED_VERSION, read_record, regenerate, check_manifest  # noqa: F401
from .truth import TruthParameters, truth_model  # noqa: F401

__all__ = ["TESTBED_VERSION", "read_record", "regenerate", "check_manifest",
           "TruthParameters", "truth_model"]
