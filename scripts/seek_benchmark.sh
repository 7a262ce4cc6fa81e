#!/usr/bin/env bash
# How often each method finds the global maximum on random fields of four classes (batch simulator):
# fixed formation (thesis), adaptive formation scale, true gradient, centralised least squares, and the
# fixed formation at its widest. Writes DIR/beyond.json, runs.csv, table.md, beyond_<class>.png.
# Usage: scripts/seek_benchmark.sh [--count N] [--out DIR] [--seed S] [--duration SECONDS] [--jobs J] [--base SCENARIO]
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
cd "$(dirname "$0")/.."
scripts/setup.sh
launcher_args "$@"
exec .venv/bin/python -m field_server.seek_benchmark "${args[@]}"
