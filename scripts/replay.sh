#!/usr/bin/env bash
# Republish a bag with its original timing, like `ros2 bag play`.
# Usage: scripts/replay.sh BAG [--rate R] [--topics T ...] [--loop] [--clock] [--wait-for-subscribers]
#        [--live [--live-port P] [--live-host ADDRESS]]   (serve it to Foxglove: docs/foxglove.md)
# Uses the caller's ROS_DOMAIN_ID (default 0) and localhost discovery unless
# ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise.
set -euo pipefail
bag=$(realpath "${1:?usage: scripts/replay.sh BAG [options]}"); shift
cd "$(dirname "$0")/.."
scripts/setup.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
exec .venv/bin/python -m swarm_runtime.replay_node "$bag" "$@"
