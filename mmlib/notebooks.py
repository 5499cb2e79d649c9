"""Execute the compendium's notebooks in place (``python -m mmlib notebooks``).

Notebooks are run top to bottom with :mod:`nbclient`, one fresh kernel each,
in sorted file-name order, with the notebook's own directory as the working
directory. The executed notebook (outputs included) replaces the file
atomically; a notebook whose execution fails is left untouched and a
:class:`NotebookExecutionError` naming it is raised.

Kernel resolution
-----------------
The kernel is always the Python running this module (:data:`sys.executable`,
i.e. ``.venv/bin/python`` under ``make``), never whatever a ``python3``
kernelspec in ``~/.local/share/jupyter`` or ``/usr/share/jupyter`` happens to
point to. :class:`CurrentEnvKernelSpecManager` answers the names ``python3``
and ``python`` with an in-memory spec whose ``argv`` is
``[sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]``;
other names are looked up as usual. This needs nothing installed beyond
``ipykernel`` in the running environment, so it works on a fresh machine.

Figures
-------
``make`` exports ``MPLBACKEND=Agg``, under which a kernel would embed no
figures. The kernel therefore gets ``MPLBACKEND`` set to the inline backend
(unless it already names a ``module://`` backend); the rest of the
environment (``PYTHONHASHSEED`` ...) is inherited.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import time
from collections.abc import Iterable
from pathlib import Path
from typing import TextIO

import nbformat
import zmq
from jupyter_client.kernelspec import KernelSpec, KernelSpecManager
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError
from traitlets import default

from . import paths as _paths
from .io import write_text_atomic

__all__ = [
    "KERNELSPEC",
    "CurrentEnvKernelManager",
    "CurrentEnvKernelSpecManager",
    "NotebookExecutionError",
    "execute",
    "find",
]

#: The ``kernelspec`` metadata written into every executed notebook.
KERNELSPEC = {
    "name": "python3",
    "display_name": "Python 3 (ipykernel)",
    "language": "python",
}

_INLINE = "module://matplotlib_inline.backend_inline"
_PYTHON_NAMES = {"python3", "python"}


class NotebookExecutionError(RuntimeError):
    """A notebook failed to execute.

    Attributes
    ----------
    path : pathlib.Path
        The notebook.
    """

    def __init__(self, path: Path, message: str) -> None:
        self.path = Path(path)
        super().__init__(f"{self.path.name}: {message}")


class CurrentEnvKernelSpecManager(KernelSpecManager):
    """A kernelspec manager that maps ``python3``/``python`` to this interpreter.

    Any other kernel name is looked up in the usual Jupyter data directories.
    """

    def get_kernel_spec(self, kernel_name: str) -> KernelSpec:
        """Return the spec of `kernel_name`.

        Parameters
        ----------
        kernel_name : str

        Returns
        -------
        jupyter_client.kernelspec.KernelSpec
            For ``python3``/``python``: ``argv`` runs :data:`sys.executable`.
        """
        if kernel_name.lower() in _PYTHON_NAMES:
            return self.kernel_spec_class(
                # capture_fd_output off: what the library writes to the process's own
                # stderr (progress lines, mmlib.progress) reaches the terminal, not the
                # stored cell outputs
                argv=[sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}",
                      "--IPKernelApp.capture_fd_output=False"],
                display_name=KERNELSPEC["display_name"],
                language="python",
                metadata={"debugger": True, "supported_encryption": ["curve"]},
                resource_dir="",
            )
        return super().get_kernel_spec(kernel_name)


class CurrentEnvKernelManager(AsyncKernelManager):
    """An :class:`~jupyter_client.AsyncKernelManager` using
    :class:`CurrentEnvKernelSpecManager`."""

    @default("kernel_spec_manager")
    def _kernel_spec_manager_default(self) -> KernelSpecManager:
        return CurrentEnvKernelSpecManager(data_dir=self.data_dir)

    @default("transport_encryption")
    def _transport_encryption_default(self) -> str:
        # Encrypt the (loopback) kernel channels when pyzmq can; this also
        # silences ipykernel's "running over TCP without encryption" warning.
        return "auto" if zmq.has("curve") else "disabled"


def find(names: Iterable[str | os.PathLike[str]] | None = None) -> list[Path]:
    """Resolve notebook names to paths, in sorted file-name order.

    Parameters
    ----------
    names : iterable of str or os.PathLike, optional
        Paths, or names inside :data:`mmlib.paths.NOTEBOOKS` with or without
        the ``.ipynb`` suffix. All ``notebooks/*.ipynb`` when None or empty.

    Returns
    -------
    list of pathlib.Path
        Absolute paths, without duplicates, sorted by file name.

    Raises
    ------
    FileNotFoundError
        If a name matches no notebook (the message lists the available ones).
    """
    names = list(names) if names is not None else []
    if not names:
        found = [p.resolve() for p in _paths.NOTEBOOKS.glob("*.ipynb") if p.is_file()]
    else:
        found = []
        for name in names:
            p = Path(name)
            candidates = [p, _paths.NOTEBOOKS / p, _paths.NOTEBOOKS / f"{p}.ipynb"]
            hit = next((c for c in candidates if c.suffix == ".ipynb" and c.is_file()), None)
            if hit is None:
                avail = sorted(q.name for q in _paths.NOTEBOOKS.glob("*.ipynb"))
                raise FileNotFoundError(
                    f"unknown notebook {str(name)!r}; available: {', '.join(avail) or '(none)'}"
                )
            found.append(hit.resolve())
    return sorted(dict.fromkeys(found), key=lambda q: (q.name, str(q)))


def _kernel_env() -> dict[str, str]:
    env = dict(os.environ)
    if not env.get("MPLBACKEND", "").startswith("module://"):
        env["MPLBACKEND"] = _INLINE
    return env


def _first_error(nb) -> str:
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error":
                return f"cell {i} raised {out.get('ename')}: {out.get('evalue')}"
    return "execution failed"


def execute(
    paths: Iterable[str | os.PathLike[str]] | None = None,
    *,
    timeout: int = 1200,
    kernel_name: str = "python3",
    stream: TextIO | None = None,
) -> list[Path]:
    """Execute notebooks in place.

    Parameters
    ----------
    paths : iterable of str or os.PathLike, optional
        Notebooks (see :func:`find`); all ``notebooks/*.ipynb`` when None or
        empty. Run in sorted file-name order.
    timeout : int, default 1200
        Per-cell time limit in seconds.
    kernel_name : str, default "python3"
        Kernel to run; ``"python3"`` is this interpreter (see the module
        docstring).
    stream : file-like, optional
        Where progress is printed; default :data:`sys.stdout`.

    Returns
    -------
    list of pathlib.Path
        The notebooks executed.

    Raises
    ------
    FileNotFoundError
        If a named notebook does not exist.
    NotebookExecutionError
        If a cell raises or times out; the message names the notebook and
        the cell. That notebook is left unchanged; notebooks before it have
        been written.
    ModuleNotFoundError
        If ``ipykernel`` is not installed in this environment.
    """
    if kernel_name.lower() in _PYTHON_NAMES and importlib.util.find_spec("ipykernel") is None:
        raise ModuleNotFoundError(
            f"ipykernel is not installed for {sys.executable}; run `make .venv/.stamp`",
            name="ipykernel",
        )
    stream = stream if stream is not None else sys.stdout
    notebooks = find(paths)
    if not notebooks:
        print(f"no notebooks in {_paths.NOTEBOOKS}", file=stream, flush=True)
    total = len(notebooks)
    for i, nb_path in enumerate(notebooks, start=1):
        print(f"[{i}/{total}] {nb_path.name} ... ", end="", file=stream, flush=True)
        t0 = time.perf_counter()
        nb = nbformat.read(nb_path, as_version=4)
        nb.metadata["kernelspec"] = dict(KERNELSPEC)
        client = NotebookClient(
            nb,
            timeout=timeout,
            kernel_name=kernel_name,
            kernel_manager_class=CurrentEnvKernelManager,
            resources={"metadata": {"path": str(nb_path.parent)}},
            allow_errors=False,
            record_timing=False,
            coalesce_streams=True,  # one output per stream: the same file on every run
        )
        try:
            client.execute(env=_kernel_env())
        except CellTimeoutError as exc:
            print("FAILED", file=stream, flush=True)
            raise NotebookExecutionError(nb_path, f"a cell timed out after {timeout} s") from exc
        except CellExecutionError as exc:
            print("FAILED", file=stream, flush=True)
            raise NotebookExecutionError(nb_path, _first_error(nb)) from exc
        except DeadKernelError as exc:
            print("FAILED", file=stream, flush=True)
            raise NotebookExecutionError(nb_path, f"the kernel died: {exc}") from exc
        nb.metadata["kernelspec"] = dict(KERNELSPEC)
        text = nbformat.writes(nb)
        write_text_atomic(text if text.endswith("\n") else text + "\n", nb_path)
        print(f"done in {time.perf_counter() - t0:.1f} s", file=stream, flush=True)
    return notebooks

