#!/usr/bin/env bash
# The test command: installs what is missing (scripts/setup.sh), then lint,
# format, types and the test suite (in full, the types are checked beside the suite's second phase).
#   scripts/test.sh          everything (CI): every test, ROS processes included
#   scripts/test.sh --fast   ruff, ruff format --check, mypy and the quick tests: none of the markers `ros`
#                            (processes), `nodes` (ROS nodes in the test process), `long` (long batch runs)
# Other arguments go to pytest, in each phase (e.g. -k gradient).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export SWARM_SEEK_SETUP_DONE=$PWD # the scripts the tests start need not check the installation again
selection=()
if [[ "${1:-}" == "--fast" ]]; then selection=(-m "not ros and not nodes and not long"); shift; fi
# Tests that start ROS processes see only this machine, on a domain of their own.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# One BLAS thread per process, as every run's processes have (swarm_runtime.launcher): two pytest workers on two
# cores whose BLAS pools spin against each other took 40 s each for two 1-2 s tests (--fast: 77 s against 30 s).
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}" OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" MKL_NUM_THREADS="${MKL_NUM_THREADS:-1}"
echo "== ruff"
.venv/bin/ruff check src tests
.venv/bin/ruff format --check src tests
# Phases: the tests that keep no real time and start no whole swarm as processes (batch runs, nodes in process, short
# scripts) on two workers; then those with a swarm in process in real time, two at a time (each takes under one
# core); then the whole swarms as processes in lockstep, two at a time; last, one at a time, the real-time swarms as
# processes (each takes 1.5 of the 2 cores). Every phase runs; the first failing one's code is the result.
# (--dist loadgroup hands each worker one test, or one group, at a time: the longest first where they say so.)
status=0
phase() {
  .venv/bin/python -m pytest "$@" || { code=$?; if ((code != 5 && status == 0)); then status=$code; fi; } # 5: none selected
}
if ((${#selection[@]})); then
  echo "== mypy"
  .venv/bin/mypy --no-error-summary
  echo "== pytest"
  phase -n 2 "${selection[@]}" "$@"
else
  echo "== pytest"
  phase -n 2 -m "not swarm_processes and not wall_clock" "$@"
  # mypy runs beside the second phase, whose swarms in real time leave most of a core idle (niced: they come first)
  types_out=$(mktemp)
  nice -n 19 .venv/bin/mypy --no-error-summary >"$types_out" 2>&1 &
  types_pid=$!
  phase -n 2 --dist loadgroup -m "wall_clock and not swarm_processes" "$@"
  echo "== mypy (beside the second phase)"
  types_code=0
  wait $types_pid || types_code=$?
  cat "$types_out"
  rm -f "$types_out"
  if ((types_code != 0 && status == 0)); then status=$types_code; fi
  phase -n 2 --dist loadgroup -m "swarm_processes and not wall_clock" "$@"
  phase -m "swarm_processes and wall_clock" "$@"
fi
exit $status
