#!/usr/bin/env bash
# The test command: installs what is missing (scripts/setup.sh), then lint,
# format, types and the test suite.
#   scripts/test.sh          everything (CI): every test, ROS processes included
#   scripts/test.sh --fast   ruff, ruff format --check, mypy and the quick tests: none of the markers `ros`
#                            (processes), `nodes` (ROS nodes in the test process), `long` (long batch runs)
# Other arguments go to pytest (e.g. -k gradient).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export SWARM_SEEK_SETUP_DONE=$PWD # the scripts the tests start need not check the installation again
selection=()
if [[ "${1:-}" == "--fast" ]]; then selection=(-m "not ros and not nodes and not long"); shift; fi
# Tests that start ROS processes see only this machine, on a domain of their own.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
echo "== ruff"
.venv/bin/ruff check src tests
.venv/bin/ruff format --check src tests
echo "== mypy"
.venv/bin/mypy --no-error-summary
echo "== pytest"
.venv/bin/python -m pytest "${selection[@]}" "$@"
