#!/usr/bin/env bash
# Command a running swarm: seek | track PSI | pause | resume | abort (docs/robots.md, "Commanding a swarm").
# Usage: scripts/swarm_cmd.sh KIND [PSI] [--lead S]   (uses the caller's ROS_DOMAIN_ID and discovery)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_runtime.swarm_cmd "$@"
