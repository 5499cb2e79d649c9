"""The thesis's tables, figures' data and claims, regenerated: ``python -m mmlib tables``.

One module per chapter of the thesis (the axis of this package), each holding
the tables of that chapter and the scorecard rows that compare them with the
printed values:

- :mod:`~mmlib.results.ch2` -- impact tests (Table 2.5) and model frequencies
  (Table 2.6);
- :mod:`~mmlib.results.ch3` -- Table 3.1, eq. 3.25, Appendix B, example gains
  (Appendix B is the optimum that Chapter 3's P-PED design uses);
- :mod:`~mmlib.results.ch4` -- κ checks and the LAURA-SARA prediction maps;
- :mod:`~mmlib.results.ch5` -- the VS and OLS simulations;
- :mod:`~mmlib.results.ch6` -- SARA base stiffness, the IM frequency change
  (Figure 6.6) and the experiments;
- :mod:`~mmlib.results.testbed_budget` -- why Chapter 6 differs, measured on the
  test bed itself (the one results module allowed to import the test bed's studies,
  :mod:`mmlib.testbed.budget`);
- :mod:`~mmlib.results.appc` -- Appendix C (Guyan reduction);
- :mod:`~mmlib.results.ch7` -- the conclusions, each against the evidence.

:mod:`~mmlib.results.registry` holds the table registry,
:mod:`~mmlib.results.scorecard` the one :func:`~mmlib.results.scorecard.claim`
helper and the tolerance policy, :mod:`~mmlib.results.summary` the
``scorecard`` table, and :mod:`~mmlib.results.check` the regeneration check
(``make check``: every table rebuilt from an empty cache and compared with
``data/derived/`` within its stated tolerance).  Importing this
package imports the modules of :data:`MODULES` in that order, which registers
every table: there is no import at the bottom of a file and no cycle (the
chapter modules import the analysis modules of :mod:`mmlib`, never the
reverse).

The computations live below this package: the studies of :mod:`mmlib.studies`
(and the test bed's, :mod:`mmlib.testbed.budget`), built on the analysis modules
(:mod:`mmlib.impact`, :mod:`mmlib.experiment`, :mod:`mmlib.performance`,
:mod:`mmlib.recipes`, ...).  A chapter module calls studies and shapes tables and
claims, nothing else: it imports no model, gain, closed-loop or simulation module,
defines no cached study and imports no other chapter module
(``tests/test_structure.py``).
"""

from __future__ import annotations

import importlib

from .registry import (REGISTRY, Registry, TableSpec, UnknownTableError, available, build,
                       describe, read, register, write)
from .scorecard import claims

__all__ = ["MODULES", "REGISTRY", "Registry", "TableSpec", "UnknownTableError", "available",
           "build", "claims", "describe", "read", "register", "write"]

#: The modules that register tables, in the order ``python -m mmlib tables`` builds them.
MODULES = ("ch2", "ch3", "ch4", "ch5", "ch6", "testbed_budget", "testbed_filters", "appc", "ch7",
           "beyond", "structural", "summary")

for _name in MODULES:
    importlib.import_module(f"{__name__}.{_name}")
del _name
