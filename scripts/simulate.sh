#!/usr/bin/env bash
# Batch simulator: runs a scenario in one process with the same core as the
# ROS agents. Usage: scripts/simulate.sh [SCENARIO] [--out DIR] [--record-every K] [--no-figures]
# Defaults: scenarios/default.yaml, runs/<scenario file name>/batch.
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
cd "$(dirname "$0")/.."
scripts/setup.sh
scenario=scenarios/default.yaml
if [[ $# -gt 0 && "$1" != --* ]]; then scenario=$(absolute "$1"); shift; fi
out="runs/$(basename "${scenario%.*}")/batch"
args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=$(absolute "${2:?--out needs a directory}"); shift 2 ;;
    -h|--help) exec .venv/bin/python -m field_server.batch_cli --help ;;
    *) args+=("$1"); shift ;;
  esac
done
exec .venv/bin/python -m field_server.batch_cli "$scenario" --out "$out" "${args[@]}"
