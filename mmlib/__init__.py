"""mmlib: active damping of macro-micro manipulators.

A helper library for the research compendium that re-creates C. J. Van Vliet,
*Predicted and Observed Active Damping Performance of Macro-Micro
Manipulators*, M.A.Sc. thesis, University of Victoria, 1997.

Modules (by topic, in the style of python-control):

- :mod:`mmlib.paths`, :mod:`mmlib.style`, :mod:`mmlib.io`,
  :mod:`mmlib.progress`, :mod:`mmlib.cache` -- repository paths, one-call
  notebook set-up, atomic writes, progress lines on the terminal, the disk
  cache of the long studies.
- :mod:`mmlib.structures` -- generic planar linearised model builder: beam
  elements, rigid bodies, harmonic-drive joints, assembly into M and K.
- :mod:`mmlib.models` -- manipulator instances: LAURA-SARA (Ch. 2), VS1-VS4
  and OLS (Ch. 5).
- :mod:`mmlib.checks` -- input checks shared by the analysis modules
  (sampled records, coordinate names).
- :mod:`mmlib.modal` -- modal analysis, Guyan reduction, translational
  decoupling, the eq. 3.2 partition and dominant mode (App. C, eq. 3.21-3.23).
- :mod:`mmlib.closedloop` -- the one closed loop: the state matrix of eq. 3.1
  under joint PD gains (one configuration or a stack), and the one stability
  verdict (``stable`` / ``marginal`` / ``unstable``) under one tolerance.
- :mod:`mmlib.msd`, :mod:`mmlib.gains` -- Appendix B optimum, P-PED,
  Impedance Matching, closed loop (poles, damping; Ch. 3).
- :mod:`mmlib.gainmethods` -- the one registry of gain methods (names, options,
  defaults).
- :mod:`mmlib.recipes` -- the gains of LAURA-SARA, OLS and VS (``METHODS``,
  ``gains_for``, the 7 % ``IM_REDUCTION``; §3.4.2, Ch. 5-6).
- :mod:`mmlib.maps`, :mod:`mmlib.kappa`, :mod:`mmlib.simulate`,
  :mod:`mmlib.stats` -- prediction maps, the damping measure, exact linear
  responses, r2 (Ch. 4).
- :mod:`mmlib.grids` -- every study's configuration grid and the one ±180°
  convention.
- :mod:`mmlib.performance` -- the Chapter 5 studies (``grid_study``, of which
  the OLS study is one case).
- :mod:`mmlib.manipulator`, :mod:`mmlib.advise`, :mod:`mmlib.study` -- your
  own manipulator as a TOML description (the thesis's in
  ``mmlib/manipulators/``), where to put its micro-manipulator with which
  gains (``python -m mmlib advise``), and the Chapter 5 study of it
  (``python -m mmlib study``).
- :mod:`mmlib.sweeps`, :mod:`mmlib.tuning`, :mod:`mmlib.bounds`,
  :mod:`mmlib.methods` -- batched eigenvalue κ over configurations, IM
  tuning beyond the thesis (ζ, Den Hartog, retuning), the decentralised-PD
  bound with an LQR reference, and two Chapter 1 methods (Ch. 7 future
  work, notebook 08).
- :mod:`mmlib.data`, :mod:`mmlib.fitting`, :mod:`mmlib.impact`,
  :mod:`mmlib.strain`, :mod:`mmlib.experiment` -- records, eq. 2.5 fits of
  impact records, strain energy from gauges, experimental kappa (Ch. 2, 6).
- :mod:`mmlib.testbed` -- the virtual test bed that writes ``data/raw``
  (never imported by the analysis modules).
- :mod:`mmlib.studies` -- the studies behind the tables (one module per part
  of the thesis, each cached); the test bed's own are :mod:`mmlib.testbed.budget`.
- :mod:`mmlib.results` -- the thesis's tables and claims, one module per
  chapter, each calling the studies, the registry behind ``python -m mmlib tables``, the scorecard, and
  the regeneration check behind ``make check`` (:mod:`mmlib.results.check`;
  built on everything above; nothing above imports it).
- :mod:`mmlib.thesis` -- the thesis's printed values, typed once, with sources.
- :mod:`mmlib.plotting`, :mod:`mmlib.testing` -- figures, tolerance helpers.
"""

__version__ = "0.1.0"
