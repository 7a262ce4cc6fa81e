#!/usr/bin/env bash
# The quadrotor controller design (LQR + H-infinity, thesis Ch. 5): order, gamma, A_hat stability.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/python -m swarm_agent.quadrotor_report
