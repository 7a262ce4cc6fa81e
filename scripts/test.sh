#!/usr/bin/env bash
# The test command: installs what is missing (scripts/setup.sh), then lint,
# types and the test suite. Extra arguments go to pytest (e.g. -k gradient).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Tests that start ROS processes see only this machine, on a domain of their own.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
echo "== ruff"
.venv/bin/ruff check src tests
echo "== mypy"
.venv/bin/mypy --no-error-summary
echo "== pytest"
.venv/bin/python -m pytest "$@"
