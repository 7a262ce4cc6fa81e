#!/usr/bin/env bash
# A real-time swarm across network namespaces ("hosts") joined by a bridge, optionally with packet loss.
# Usage (root): scripts/multihost.sh [SCENARIO] [--hosts K] [--loss PERCENT] [--out DIR] [run_swarm.sh options]
# Same outputs as run_swarm.sh; summary.json adds "network". See docs/robots.md.
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
cd "$(dirname "$0")/.."
scripts/setup.sh
args=()
if [[ $# -gt 0 && "$1" != -* ]]; then args+=("$(absolute "$1")"); shift; fi
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) args+=(--out "$(absolute "${2:?--out needs a directory}")"); shift 2 ;;
    --mission) args+=(--mission "$(absolute "${2:?--mission needs a file}")"); shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
exec .venv/bin/python -m swarm_runtime.multihost "${args[@]}"
