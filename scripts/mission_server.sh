#!/usr/bin/env bash
# The swarm's mission as a ROS action (/swarm/mission) with pause / resume / abort / set_psi_ref services, on any
# computer of the swarm (docs/robots.md, "Commanding a swarm"). Usage: scripts/mission_server.sh MISSION_FILE
# (uses the caller's ROS_DOMAIN_ID and discovery; Ctrl-C ends it, the agents fly on with the last command)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_runtime.mission_server "$@"
