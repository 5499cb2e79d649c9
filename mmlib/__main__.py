"""Entry point for ``python -m mmlib``; see :mod:`mmlib.cli`."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
