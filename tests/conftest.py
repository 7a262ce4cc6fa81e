"""Shared fixtures: the repository layout, a loader for shipped scenarios and the workplace's bag checker."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from swarm_agent.core.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def check_mcap_path() -> Path | None:
    """The bag checker: $SWARM_SEEK_CHECK_MCAP, or ../shared/tools/check_mcap.py beside the checkout."""
    given = os.environ.get("SWARM_SEEK_CHECK_MCAP")
    candidate = Path(given) if given else ROOT.parent / "shared" / "tools" / "check_mcap.py"
    return candidate if candidate.is_file() else None


def check_bag(bag: Path) -> str:
    """Run check_mcap.py on a bag (the test fails on any FAIL line); skips when the checker is absent."""
    checker = check_mcap_path()
    if checker is None:
        pytest.skip("check_mcap.py not found: set SWARM_SEEK_CHECK_MCAP to the workplace's shared/tools/check_mcap.py")
    proc = subprocess.run([sys.executable, str(checker), str(bag)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


@pytest.fixture
def scenario_named():
    def load(name: str) -> Scenario:
        return load_scenario(SCENARIOS / f"{name}.yaml")

    return load
