"""mmlib: active damping of macro-micro manipulators.

A helper library for the research compendium that re-creates C. J. Van Vliet,
*Predicted and Observed Active Damping Performance of Macro-Micro
Manipulators*, M.A.Sc. thesis, University of Victoria, 1997.

Modules (by topic, in the style of python-control):

- :mod:`mmlib.paths` -- repository paths (never working-directory relative).
- :mod:`mmlib.style` -- one-call notebook set-up.
- :mod:`mmlib.structures` -- generic planar linearised model builder: beam
  elements, rigid bodies, harmonic-drive joints, assembly into M and K.
- :mod:`mmlib.models` -- manipulator instances (LAURA-SARA, thesis Ch. 2).
- :mod:`mmlib.modal` -- modal analysis, Guyan reduction, translational
  decoupling (thesis App. C, eq. 3.21-3.23).
- :mod:`mmlib.tables` -- the registry behind ``python -m mmlib tables``.
- :mod:`mmlib.thesis` -- the thesis's printed values, typed once, with sources.
"""

__version__ = "0.1.0"
