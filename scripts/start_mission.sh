#!/usr/bin/env bash
# Real robots: publish the swarm's mission start (t = 0) on /mission_start and keep it for late joiners.
# Usage: scripts/start_mission.sh [--in S]   (Ctrl-C ends it; uses the caller's ROS_DOMAIN_ID and discovery)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_runtime.mission_start "$@"
