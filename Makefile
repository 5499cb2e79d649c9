# mmlib research compendium.
#
#   make reproduce   write all derived tables, then execute every notebook in place
#   make test        unit tests and the notebooks under nbval, in two streams at once
#                    (tests/run.sh; TEST_JOBS=1 runs them one after the other)
#   make check       rebuild every table from an empty cache into a scratch folder and
#                    compare it with data/derived/ within each table's stated tolerance
#   make lab         open JupyterLab on notebooks/ (read and run the notebooks interactively)
#   make clean       remove the virtual environment
#
# The virtual environment .venv is built from environment.txt (pinned) and the
# package itself (editable). It is re-created from scratch whenever
# environment.txt is newer than .venv/.stamp (or the stamp is missing), and
# the package is re-installed when pyproject.toml changes.

SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := test

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
# --no-compile: the byte code of the modules a run imports is written when they are first
# imported, not for the whole environment at install time (33 s instead of 51 s, measured)
PIP_FLAGS := --quiet --progress-bar off --no-compile
# make test's streams (tests/run.sh): 2 on the 2 cores CI has; 1 for one after the other
TEST_JOBS ?= 2

export MPLBACKEND := Agg
export PYTHONHASHSEED := 0
# The compendium's matrices are small (at most a few hundred rows): threaded BLAS only adds
# overhead, and on a loaded 2-core machine it slows eigen-decompositions a hundredfold.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MKL_NUM_THREADS := 1

.PHONY: reproduce test check lab clean

$(VENV)/.stamp: environment.txt pyproject.toml
	@if [ -d $(VENV) ] && { [ environment.txt -nt $(VENV)/.stamp ] || ! $(PY) -c '' 2>/dev/null; }; then \
	    echo "environment.txt changed (or $(VENV) is incomplete): re-creating $(VENV)"; \
	    rm -rf $(VENV); \
	fi
	@if [ ! -d $(VENV) ]; then echo "$(PYTHON) -m venv $(VENV)"; $(PYTHON) -m venv $(VENV); fi
	$(PY) -m pip install $(PIP_FLAGS) -r environment.txt
	$(PY) -m pip install $(PIP_FLAGS) --no-build-isolation --no-deps -e .
	touch $@

reproduce: $(VENV)/.stamp
	$(PY) -m mmlib tables
	$(PY) -m mmlib notebooks

test: $(VENV)/.stamp
	tests/run.sh $(PY) $(TEST_JOBS)

check: $(VENV)/.stamp
	$(PY) -m mmlib check

lab: $(VENV)/.stamp
	$(PY) -m jupyter lab notebooks

clean:
	rm -rf $(VENV)
