#!/usr/bin/env bash
# Benchmark of the ROS runtime (lockstep steps/s at 7 and 20 agents, real-time
# latency at 100 Hz, CPU and memory per process). Usage: scripts/bench.sh [--out bench.json]
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
cd "$(dirname "$0")/.."
scripts/setup.sh
out=$caller/bench.json
if [[ "${1:-}" == "--out" ]]; then out=$(absolute "${2:?--out needs a file}"); fi
exec .venv/bin/python -m swarm_runtime.bench --out "$out"
