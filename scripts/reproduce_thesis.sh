#!/usr/bin/env bash
# The thesis' experiments through the ROS swarm, with a results report and figures.
# Usage: scripts/reproduce_thesis.sh [--quick] [--out DIR] [--only NAME ...]
# Default output: docs/results.md and docs/figures/.
set -euo pipefail
caller=$(pwd)
args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) o=${2:?--out needs a directory}; [[ "$o" == /* ]] || o="$caller/$o"; args+=(--out "$o"); shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_runtime.reproduce "${args[@]}"
