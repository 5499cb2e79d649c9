"""The one-way structure of :mod:`mmlib`, read from the source with :mod:`ast`.

Every ``import`` statement of the package is read, at module level and inside
functions alike (a lazy import that closes a loop is still a loop):

* no import cycle among mmlib's modules;
* the analysis modules never import the test bed, the results package or the
  command line; the test bed never imports the results package;
* no module imports a private name (``_x``) of another module.
"""

from __future__ import annotations

import ast
import functools
import re
from pathlib import Path

import pytest

import mmlib

PKG = Path(mmlib.__file__).parent


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _resolve(name: str, node: ast.ImportFrom | None, here: str, is_pkg: bool) -> str:
    if node is None or node.level == 0:
        return name
    base = here.split(".") if is_pkg else here.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([name] if name else []))


def _imports(mod: str) -> list[tuple[str, list[str], int]]:
    """``(target module, imported names, line)`` of every import in ``mod``."""
    path = MODULES[mod]
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(a.name, [], node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(node.module or "", node, mod, is_pkg)
            names = [a.name for a in node.names]
            subs = [n for n in names if f"{target}.{n}" in MODULES]
            out += [(f"{target}.{n}", [], node.lineno) for n in subs]
            rest = [n for n in names if n not in subs]
            if rest or not subs:
                out.append((target, rest, node.lineno))
    return out


@functools.lru_cache(maxsize=None)  # read once: 65 parametrised tests use it (not mutated)
def _graph() -> dict[str, set[str]]:
    g = {}
    for mod in MODULES:
        deps = set()
        for target, _, _ in _imports(mod):
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            # importing a submodule runs its package's __init__: not an edge of the code
            if target and target != mod and not mod.startswith(target + "."):
                deps.add(target)
        g[mod] = deps
    return g


def test_the_graph_sees_known_edges():
    g = _graph()
    assert "mmlib.modal" in g["mmlib.gains"]
    assert "mmlib.results.registry" in g["mmlib.results.ch2"]
    assert "mmlib.studies.chapter2" in g["mmlib.results.ch2"]
    assert "mmlib.impact" in g["mmlib.studies.chapter2"]


def test_no_import_cycle():
    g = _graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(g[m]):
            if state.get(d) == 1:
                cycle = stack[stack.index(d):] + [d]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(g):
        if m not in state:
            visit(m)


def _layer(mod: str) -> str:
    if mod in ("mmlib.results.testbed_budget", "mmlib.results.testbed_filters"):
        # the one results module that measures the test bed itself (issue 13: full-matrix
        # stability, loss budget, calibration band); no other results module imports it
        return "results_testbed"
    if mod.startswith("mmlib.testbed"):
        return "testbed"
    if mod.startswith("mmlib.results"):
        return "results"
    if mod in ("mmlib.cli", "mmlib.__main__", "mmlib.notebooks"):
        return "entry"
    return "analysis"


#: Which layers each layer may import.
ALLOWED = {"analysis": {"analysis"}, "testbed": {"analysis", "testbed"},
           "results": {"analysis", "results"},
           "results_testbed": {"analysis", "results", "testbed"},
           "entry": {"analysis", "results", "results_testbed", "testbed", "entry"}}


@pytest.mark.parametrize("mod", sorted(MODULES))
def test_imports_run_one_way(mod):
    for dep in _graph()[mod]:
        assert _layer(dep) in ALLOWED[_layer(mod)], (
            f"{mod} ({_layer(mod)}) imports {dep} ({_layer(dep)})")


def test_analysis_never_imports_the_testbed_at_run_time():
    """The same, as Python sees it: importing the analysis loads no test bed."""
    import subprocess
    import sys

    analysis = [m for m in MODULES if _layer(m) == "analysis" and m != "mmlib"]
    code = ("import importlib, sys\n"
            f"for m in {analysis!r}: importlib.import_module(m)\n"
            "print(sorted(m for m in sys.modules if m.startswith(('mmlib.testbed', "
            "'mmlib.results', 'mmlib.cli'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=300).stdout.strip()
    assert out == "[]"


@pytest.mark.parametrize("mod", sorted(MODULES))
def test_no_private_cross_module_imports(mod):
    for target, names, line in _imports(mod):
        if not target.startswith("mmlib"):
            continue
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private, f"{mod}:{line} imports private {private} from {target}"


def test_every_subpackage_is_installed():
    """pyproject.toml lists every package, so a non-editable install is complete."""
    import tomllib

    conf = tomllib.loads((PKG.parent / "pyproject.toml").read_text())
    listed = set(conf["tool"]["setuptools"]["packages"])
    found = {_module_name(p) for p in PKG.rglob("__init__.py")}
    assert found <= listed, sorted(found - listed)


# -- one closed loop ---------------------------------------------------------------------------
# The first-order state matrix [[0, I], [-M^-1 K, -M^-1 C]] is built in mmlib.closedloop only:
# no other module assembles a block with an identity in its upper right, and no other module
# keeps a stability tolerance of its own.
_STATE_MATRIX = (
    "np.block([[np.zeros((n, n)), np.eye(n)]",
    "[:n, n:] = np.eye(",
    "[:, :n, n:] = np.eye(",
    "[:n, n:2 * n] = np.eye(",
)
_STABILITY = ("stable_within", "UNSTABLE_RTOL", "STABLE_TOL", "rho < 1.0", "rho > 1.0",
              "s.real > 1e-9", "s.real[nz] < 0")


@pytest.mark.parametrize("mod", sorted(MODULES))
def test_no_hand_built_state_matrix_or_stability_tolerance(mod):
    if mod == "mmlib.closedloop":
        return
    text = MODULES[mod].read_text(encoding="utf-8")
    for pattern in _STATE_MATRIX + _STABILITY:
        assert pattern not in text, f"{mod}: {pattern!r} (use mmlib.closedloop)"


def test_the_patterns_would_be_found():
    text = (PKG / "closedloop.py").read_text(encoding="utf-8")
    assert "A[:, :n, n:] = np.eye(n)" in text  # the primitive itself matches a pattern


# -- one place for the grids -------------------------------------------------------------------
# Every study's configuration grid is a named constant of mmlib.grids, under its one +-180 deg
# convention (half-open for statistics, closed only where a figure plots the edge twice).
_GRID_PATTERNS = (re.compile(r"arange\(\s*-180"), re.compile(r"range\(\s*-180"),
                  re.compile(r"linspace\(\s*-180"))


@pytest.mark.parametrize("mod", sorted(MODULES))
def test_grids_are_defined_in_one_place(mod):
    if mod == "mmlib.grids":
        return
    text = MODULES[mod].read_text(encoding="utf-8")
    for pattern in _GRID_PATTERNS:
        assert not pattern.search(text), f"{mod}: {pattern.pattern!r} (use mmlib.grids)"


def test_the_grid_pattern_would_be_found():
    assert _GRID_PATTERNS[0].search((PKG / "grids.py").read_text(encoding="utf-8"))


# -- a study layer -----------------------------------------------------------------------------
# Every computation behind a table lives in mmlib.studies (or, where it needs the test bed, in
# mmlib.testbed.budget); a results module calls studies and shapes tables and claims.  It imports
# no model, gain, closed-loop or simulation module, defines no cached study, and imports no
# other results module but the registry and the scorecard helpers.
_RESULTS_EXEMPT = {"mmlib.results", "mmlib.results.registry", "mmlib.results.scorecard",
                   "mmlib.results.summary", "mmlib.results.check"}
_RESULTS_MAY_IMPORT = {"mmlib.thesis", "mmlib.stats", "mmlib.paths", "mmlib.grids",
                       "mmlib.results.registry", "mmlib.results.scorecard"}
_TABLE_MODULES = sorted(m for m in MODULES if m.startswith("mmlib.results.")
                        and m not in _RESULTS_EXEMPT)


def _allowed_for_results(mod: str, dep: str) -> bool:
    if dep in _RESULTS_MAY_IMPORT or dep.startswith("mmlib.studies"):
        return True
    return (mod, dep) in {("mmlib.results.testbed_budget", "mmlib.testbed.budget"),
                          ("mmlib.results.testbed_filters", "mmlib.testbed.rate_filters")}


@pytest.mark.parametrize("mod", _TABLE_MODULES)
def test_results_modules_only_call_studies(mod):
    for dep in _graph()[mod]:
        assert _allowed_for_results(mod, dep), (
            f"{mod} imports {dep}: a table module calls mmlib.studies (or mmlib.testbed.budget) "
            "and shapes tables; computations belong in a study")


@pytest.mark.parametrize("mod", _TABLE_MODULES)
def test_results_modules_define_no_study(mod):
    text = MODULES[mod].read_text(encoding="utf-8")
    for pattern in ("@cached", "lru_cache", "ProcessPoolExecutor"):
        assert pattern not in text, f"{mod}: {pattern} (a cached study belongs in mmlib.studies)"


def test_studies_never_import_results():
    for mod in MODULES:
        if mod.startswith("mmlib.studies") or mod == "mmlib.testbed.budget":
            bad = [d for d in _graph()[mod] if d.startswith("mmlib.results")]
            assert not bad, f"{mod} imports {bad}"


def test_the_analysis_never_imports_the_studies():
    for mod in MODULES:
        if _layer(mod) == "analysis" and not mod.startswith("mmlib.studies"):
            bad = [d for d in _graph()[mod] if d.startswith("mmlib.studies")]
            assert not bad, f"{mod} imports {bad}: the studies are built on the analysis"


def test_the_study_rule_would_catch_a_sideways_import():
    assert not _allowed_for_results("mmlib.results.ch7", "mmlib.results.ch6")
    assert not _allowed_for_results("mmlib.results.ch6", "mmlib.recipes")
    assert not _allowed_for_results("mmlib.results.ch6", "mmlib.testbed.budget")
    assert _allowed_for_results("mmlib.results.testbed_budget", "mmlib.testbed.budget")
