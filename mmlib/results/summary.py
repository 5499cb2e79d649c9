"""The ``scorecard`` table: every claim of every chapter, in one CSV.

Registered last (:data:`mmlib.results.MODULES`), so that ``python -m mmlib
tables`` lists and builds it after the chapters whose claims it collects.
"""

from __future__ import annotations

import pandas as pd

from .. import paths
from .registry import register
from .scorecard import claims, markdown

__all__ = ["scorecard"]


@register("scorecard", description="every reproduced number beside the thesis's printed value",
          default_dir=paths.DATA_DERIVED, companions={"scorecard.md": markdown})
def scorecard() -> pd.DataFrame:
    """All claims, one row per entry: ``claim, source, unit, thesis, reproduced, rel_diff,
    verdict, note, claim_key``.

    ``rel_diff`` is ``(reproduced - thesis) / |thesis|`` (NaN for
    qualitative claims and findings); the verdict follows the policy of
    :mod:`mmlib.results.scorecard` (:func:`~mmlib.results.scorecard.claim`);
    ``claim_key`` names the claim (a printed table, matrix or range) an entry
    belongs to.  ``python -m mmlib tables`` also writes
    ``data/derived/scorecard.md``: the headline in claims and entries, the
    claims of several entries, and the rows grouped by verdict and chapter
    (:func:`~mmlib.results.scorecard.markdown`), readable without Jupyter.
    """
    return claims()
