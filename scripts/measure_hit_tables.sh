#!/usr/bin/env bash
# Measured hit tables for infotaxis, per plume class (docs/beyond.md, section 15).
# Usage: scripts/measure_hit_tables.sh [--classes C1,C2] [--out FILE]
set -euo pipefail
source "$(dirname "$0")/caller_paths.sh"
cd "$(dirname "$0")/.."
scripts/setup.sh
caller_args "$@"
exec .venv/bin/python -m field_server.experiments.hit_table "${args[@]}"
