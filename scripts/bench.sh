#!/usr/bin/env bash
# Benchmark of the ROS runtime (lockstep steps/s at 7 and 20 agents, real-time
# latency at 100 Hz, CPU and memory per process). Usage: scripts/bench.sh [--out bench.json]
set -euo pipefail
caller=$(pwd)
cd "$(dirname "$0")/.."
scripts/setup.sh
out=$caller/bench.json
if [[ "${1:-}" == "--out" ]]; then out=$(realpath -m "$caller/${2:?--out needs a file}"); [[ "$2" == /* ]] && out=$2; fi
exec .venv/bin/python -m swarm_runtime.bench --out "$out"
