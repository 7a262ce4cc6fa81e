#!/usr/bin/env bash
# Make a swarm key for signed messages (docs/topics.md, "Signed messages"): 32 random bytes as 64 hex digits,
# mode 600. Usage: scripts/swarm_key.sh FILE   (then run_swarm.sh --key FILE; each robot gets a copy)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_agent.signing "$@"
