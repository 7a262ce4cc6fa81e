#!/usr/bin/env bash
# Infotaxis and space-aware infotaxis in their papers' grid world (Vergassola et al. 2007; Loisy & Eloy 2022),
# beside OTTO's evaluation of the same worlds (Loisy & Eloy's code): the table of docs/beyond.md, section 10.
# Usage: scripts/reproduce_infotaxis.sh [--episodes N] [--seed S] [--out DIR]   (default 2000 episodes, runs/infotaxis_gridworld)
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
cd "$(dirname "$0")/.."
scripts/setup.sh
caller_args "$@"
exec .venv/bin/python -m field_server.experiments.infotaxis_gridworld "${args[@]}"
