"""Progress lines for long runs: to the terminal, never into a notebook's stored output.

A notebook kernel replaces :data:`sys.stderr` by a stream whose text is stored
in the cell's output, so a progress line with a timing would change the
committed notebook on every run.  :func:`terminal` is the process's own
standard error (:data:`sys.__stderr__`), which a kernel inherits from the
command that started it (``make reproduce``, nbval): progress stays visible on
the terminal and out of the notebook.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["terminal", "Progress"]


def terminal() -> TextIO:
    """The process's standard error, or :data:`sys.stderr` when it has none."""
    return sys.__stderr__ if sys.__stderr__ is not None else sys.stderr


class Progress:
    """Count work done and print ``LABEL: i/n (t s)`` about ten times over a run.

    Parameters
    ----------
    label : str
    total : int
    stream : file-like, None or False, optional
        Where to print: default :func:`terminal`; ``False`` prints nothing.
    every : int, optional
        Print every ``every`` steps (default a tenth of ``total``) and at the end.
    """

    def __init__(self, label: str, total: int, *, stream: TextIO | None | bool = None,
                 every: int | None = None) -> None:
        self.label = label
        self.total = int(total)
        self.stream = None if stream is False else (stream or terminal())
        self.every = max(1, every if every is not None else self.total // 10)
        self.done = 0
        self._t0 = time.perf_counter()

    def step(self, n: int = 1) -> None:
        """Mark ``n`` more steps done, printing a line when one is due."""
        self.done += n
        if self.stream is None:
            return
        if self.done % self.every == 0 or self.done == self.total:
            print(f"  {self.label}: {self.done}/{self.total} "
                  f"({time.perf_counter() - self._t0:.1f} s)", file=self.stream, flush=True)
