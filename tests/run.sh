#!/usr/bin/env bash
# The body of `make test`: the unit tests and the notebooks under nbval, in two streams at once.
#
#   tests/run.sh PYTHON JOBS
#
# JOBS=1 runs everything one after the other (unit tests, then every notebook). With JOBS=2
# (the Makefile's default, TEST_JOBS) two streams share the machine's cores:
#   stream A: the unit tests, then the light notebooks (every notebook not listed below);
#   stream B: the notebooks that compute the most on a cold cache (HEAVY below).
# The split is measured, not guessed (pytest --durations, fresh clone, cold cache, both streams
# running on 2 cores): on 18 Dec 2026, after the compiled test-bed loop, stream A (the unit tests
# 232 s, notebooks 02 and 07 29 s) took 271 s and stream B (03, 04, 05, 06, 08, C and T) 226 s,
# so notebook 02 (about 20 s) moved to stream B, before T. T runs last: it reads the calibration
# alternatives that stream A's tests have cached by then (mmlib.testbed.budget; the hold's spectral
# radii it computes itself: the unit test of the hold reads them from the committed
# rate_filter_options table). A notebook added later falls into stream A, so none is ever skipped. Stream B prints as it runs; stream A's output follows when both are done. The
# exit status is non-zero if either stream failed, and the last line names the stream(s).
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PY=${1:?usage: tests/run.sh PYTHON JOBS}
JOBS=${2:-2}
NBVAL=(--nbval-lax --nbval-current-env --nbval-sanitize-with nbval_sanitize.cfg)
HEAVY=(notebooks/03-Active-Damping-Gains.ipynb notebooks/04-Prediction-Maps.ipynb
       notebooks/05-Simulations.ipynb notebooks/06-Experiments.ipynb
       notebooks/08-Beyond-the-Thesis.ipynb notebooks/C-Guyan-Reduction.ipynb
       notebooks/02-Model.ipynb notebooks/T-Virtual-Test-Bed.ipynb)

shopt -s nullglob
ALL=(notebooks/*.ipynb)
LIGHT=()
for nb in "${ALL[@]}"; do
    [[ " ${HEAVY[*]} " == *" $nb "* ]] || LIGHT+=("$nb")
done
PRESENT=()
for nb in "${HEAVY[@]}"; do [[ -f $nb ]] && PRESENT+=("$nb"); done
HEAVY=("${PRESENT[@]}")

# notebooks write their figures to a scratch folder, not over the committed ones
figs=$(mktemp -d)
logs=$(mktemp -d)
child=
cleanup() {  # a background stream's pytest is stopped with it (Ctrl-C reaches only stream B)
    if [[ -n $child ]]; then pkill -TERM -P "$child" 2>/dev/null; kill "$child" 2>/dev/null; wait "$child" 2>/dev/null; fi
    rm -rf "$figs" "$logs"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

nbval() {  # nbval on the given notebooks (nothing to do for none)
    (($# == 0)) && return 0
    echo "MMLIB_FIGURES=$figs $PY -m pytest ${NBVAL[*]} $*"
    MMLIB_FIGURES=$figs "$PY" -m pytest "${NBVAL[@]}" "$@"
}

stream_a() {
    local rc=0 t0=$SECONDS
    echo "$PY -m pytest tests"
    "$PY" -m pytest tests || rc=1
    nbval "${LIGHT[@]}" || rc=1
    echo "stream A took $((SECONDS - t0)) s"
    return $rc
}

if ((${#ALL[@]} == 0)); then
    echo "$PY -m pytest tests"
    "$PY" -m pytest tests
    echo "no notebooks in notebooks/ yet: skipping the nbval step"
    exit
fi

if ((JOBS < 2)); then
    rc=0
    stream_a || rc=1
    nbval "${HEAVY[@]}" || rc=1
    exit $rc
fi

echo "make test: two streams at once (TEST_JOBS=$JOBS; TEST_JOBS=1 runs them one after the other)"
echo "  A: unit tests, then ${LIGHT[*]:-no notebooks} (output below when both are done)"
echo "  B: ${HEAVY[*]:-no notebooks} (output as it runs)"
stream_a > "$logs/a.txt" 2>&1 &
child=$!
rc_b=0
t0=$SECONDS
nbval "${HEAVY[@]}" || rc_b=1
echo "stream B took $((SECONDS - t0)) s"
rc_a=0
wait "$child" || rc_a=1
child=
echo
echo "---- stream A: unit tests and ${LIGHT[*]:-no notebooks} ----"
cat "$logs/a.txt"
failed=()
((rc_a == 0)) || failed+=("A (unit tests or ${LIGHT[*]:-})")
((rc_b == 0)) || failed+=("B (${HEAVY[*]})")
if ((${#failed[@]})); then
    echo "make test: FAILED in stream ${failed[*]}"
    exit 1
fi
echo "make test: both streams passed"
