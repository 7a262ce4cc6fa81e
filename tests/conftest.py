"""Shared fixtures: the repository layout and a loader for shipped scenarios."""

from __future__ import annotations

from pathlib import Path

import pytest

from swarm_agent.core.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def scenario_named():
    def load(name: str) -> Scenario:
        return load_scenario(SCENARIOS / f"{name}.yaml")

    return load
