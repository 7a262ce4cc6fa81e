"""Run-summary metrics against their direct definitions."""

from __future__ import annotations

import numpy as np

from field_server.metrics import min_interagent_distance, min_obstacle_clearance
from swarm_agent.core.scenario import Obstacle


def test_closest_pair_per_step_equals_all_pairwise_distances() -> None:
    rng = np.random.default_rng(3)
    positions = rng.normal(0.0, 5.0, (40, 9, 2))
    pair = np.linalg.norm(positions[:, :, None] - positions[:, None, :], axis=-1)
    pair[:, np.arange(9), np.arange(9)] = np.inf
    assert min_interagent_distance(positions) == pair.min()
    positions[17, 4] = positions[17, 2]  # two agents at one point
    assert min_interagent_distance(positions) == 0.0


def test_obstacle_clearance_is_the_distance_to_the_nearest_edge() -> None:
    positions = np.array([[[0.0, 3.0], [10.0, 0.0]], [[3.0, 4.0], [10.0, 2.5]]])
    obstacles = (Obstacle(center=(0.0, 0.0), radius=1.0), Obstacle(center=(10.0, 4.0), radius=1.0))
    assert min_obstacle_clearance(positions, obstacles) == 0.5
