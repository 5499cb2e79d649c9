"""One-call set-up for notebooks, scripts and tests.

Call :func:`setup` once at the top of every notebook::

    from mmlib import style
    style.setup()

It fixes the plotting style and the print precision of NumPy and pandas so
that executed notebooks look the same on every machine and their text
outputs are stable enough to be compared by ``nbval``.

Importing this module has no side effects; it is safe on a headless machine.
"""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import numpy as np
import pandas as pd

__all__ = ["RC_PARAMS", "setup", "below"]

#: The matplotlib rcParams that :func:`setup` applies.
RC_PARAMS: dict[str, Any] = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.5,
    "legend.frameon": False,
    "axes.formatter.useoffset": False,
    # Stable ids in SVG output, so that re-saving a figure gives the same file.
    "svg.hashsalt": "mmlib",
}

_INLINE = "module://matplotlib_inline.backend_inline"


def _jupyter_shell() -> Any | None:
    """Return the running IPython kernel shell, or None outside a kernel."""
    try:
        # optional dependency: IPython exists only where a notebook kernel can run
        from IPython import get_ipython  # type: ignore[import-not-found]
    except ImportError:
        return None
    shell = get_ipython()
    if shell is None or type(shell).__name__ != "ZMQInteractiveShell":
        return None
    return shell


def _configure_backend() -> None:
    """Choose the matplotlib backend without ever needing a display.

    Outside a Jupyter kernel the configured backend is kept: ``MPLBACKEND``,
    the repository's ``matplotlibrc`` (``Agg``), or matplotlib's own headless
    fall-back. Inside a kernel whose backend is non-interactive (for example
    ``MPLBACKEND=Agg`` inherited from ``make``), switch to the inline backend
    so that figures are embedded in the executed notebook. An interactive
    backend the user chose (inline, widget, ...) is left alone.
    """
    shell = _jupyter_shell()
    if shell is None:
        return
    backend = str(mpl.get_backend()).lower()
    if backend in {"agg", "pdf", "ps", "svg", "cairo", "pgf", "template"}:
        shell.run_line_magic("matplotlib", "inline")


def setup() -> None:
    """Apply the compendium's plotting and printing style.

    Idempotent: calling it twice is the same as calling it once. Safe on a
    headless machine (no display is ever opened).

    The function

    - keeps the configured matplotlib backend, except inside a Jupyter kernel
      with a non-interactive backend, where it switches to the inline backend
      so that figures appear in the notebook;
    - updates :data:`matplotlib.rcParams` with :data:`RC_PARAMS` (grid, font
      sizes, ``figure.dpi`` 100, ``savefig.dpi`` 150, ``figure.figsize``
      (6.4, 4.0));
    - sets ``np.set_printoptions(precision=4, suppress=True, linewidth=110)``;
    - sets pandas ``display.precision`` to 4 and ``display.width`` to 120.

    Returns
    -------
    None

    Examples
    --------
    >>> from mmlib import style
    >>> style.setup()
    >>> import matplotlib as mpl
    >>> tuple(mpl.rcParams["figure.figsize"])
    (6.4, 4.0)
    """
    _configure_backend()
    # Importing pyplot lets IPython hook in its backend integration *before*
    # our rcParams are applied, so that they are not overridden afterwards.
    if _jupyter_shell() is not None:
        import matplotlib.pyplot  # noqa: F401
    mpl.rcParams.update(RC_PARAMS)
    np.set_printoptions(precision=4, suppress=True, linewidth=110)
    pd.set_option("display.precision", 4)
    pd.set_option("display.width", 120)


def below(value: float, limit: float, fmt: str = ".1e") -> str:
    """Print a rounding-level quantity as the bound it is: ``"below 1e-10"``.

    A quantity that should be zero (a relative difference between two exact
    computations, a residual of a closed-form check) comes out at a few 1e-15
    to 1e-11 that differ from machine to machine; a notebook output checked by
    nbval states the bound instead, and shows the value only when it is not
    below the bound (then the check fails, as it should).

    Parameters
    ----------
    value : float
        The quantity (its absolute value is compared).
    limit : float
        The bound.
    fmt : str
        Format of the value when it is not below ``limit``.

    Examples
    --------
    >>> below(3e-14, 1e-10)
    'below 1e-10'
    >>> below(0.02, 1e-10)
    '2.0e-02 (not below 1e-10)'
    """
    v = abs(float(value))
    if v < limit:
        return f"below {limit:g}"
    return f"{float(value):{fmt}} (not below {limit:g})"
