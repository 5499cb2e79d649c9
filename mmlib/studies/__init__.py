"""The studies behind the tables: every computation the thesis's tables and claims are read from.

One module per part of the thesis, each holding the studies (cached with
:func:`mmlib.cache.cached`, so one ``make reproduce`` computes each once) that the
matching :mod:`mmlib.results` module turns into tables and claims:

- :mod:`~mmlib.studies.chapter2` -- the impact fits of the records (Table 2.5) and the
  model's frequencies (Table 2.6);
- :mod:`~mmlib.studies.chapter3` -- the Appendix B optimum and the example gains;
- :mod:`~mmlib.studies.chapter4` -- the κ checks and the LAURA-SARA maps;
- :mod:`~mmlib.studies.chapter5` -- the VS and OLS studies;
- :mod:`~mmlib.studies.chapter6` -- SARA's base stiffness, the IM frequency change
  (Figure 6.6), the measured κ of the records and the design model's prediction of them;
- :mod:`~mmlib.studies.appendix_c` -- the Guyan reduction of Appendix C;
- :mod:`~mmlib.studies.beyond` -- the Chapter 7 future work (ζ, retuning, the bound
  search, configuration choice, the Chapter 1 methods).

The studies that need the virtual test bed (the loss budget, the calibration band,
the full-matrix stability on the truth model, the regeneration ensemble) live beside
it, in :mod:`mmlib.testbed.budget`, on its side of the rule that the analysis never
imports the test bed.

The layers run one way (``tests/test_structure.py``): these modules import the
analysis modules of :mod:`mmlib` and each other, never :mod:`mmlib.results`;
:mod:`mmlib.results` modules call them and shape tables and claims, nothing else, and
import no other results module but the registry and the scorecard helpers.  A study's
cache key covers the import closure of the module that defines it, so an edit of a
table's shape or a claim's text recomputes nothing.
"""
