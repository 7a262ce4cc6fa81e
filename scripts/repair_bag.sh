#!/usr/bin/env bash
# Rewrite an unfinished bag (recorder killed, disk full) as a finished one that
# ros2 bag and Foxglove open; the original is kept as BAG.unfinished.
# Usage: scripts/repair_bag.sh BAG
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
bag=$(absolute "${1:?usage: scripts/repair_bag.sh BAG}"); shift
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_runtime.bag_repair "$bag" "$@"
