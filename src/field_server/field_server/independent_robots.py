"""Robots that search on their own, in the batch simulator: the classic single-robot plume methods.

Each robot of the scenario runs surge-cast (core.surge_cast) from its own readings and its own anemometer,
without communication: one robot is the single-robot baseline, N robots are N independent searchers
(as many as the swarm). The truth (field, plume, MOX sensors, noise, the bodies' limits) is the same
``TruthSimulator`` the swarm's runs use, so every method meets the same plumes.
"""

from __future__ import annotations

import numpy as np

from field_server.trajectories import Trajectories
from field_server.truth import TruthSimulator
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Scenario
from swarm_agent.core.surge_cast import SurgeCastConfig, SurgeCastState, accelerations, wanted_velocities

# The benchmark's surge-cast: core.surge_cast's defaults. field_server.plume_tuning's grid (48 combinations, seed
# 1001) found none better beyond chance: 0-2 of 30 single-robot successes each (docs/beyond.md, section 7).
SURGE_CAST = SurgeCastConfig()


def run_surge_cast(scenario: Scenario, config: SurgeCastConfig = SURGE_CAST, record_every: int = 1) -> Trajectories:
    """Every robot of ``scenario`` (double integrators with anemometers) casting and surging alone.

    Steps 0, K, 2K, ... (K = ``record_every``) and the final state are kept."""
    if scenario.mission.model.name != "double_integrator" or not scenario.world.sensors.has_anemometer:
        raise ScenarioError(f"{scenario.name}: surge-cast flies double integrators with anemometers (sensors.anemometer)")
    truth = TruthSimulator(scenario)
    state = SurgeCastState.initial(scenario.n_agents)
    kept_positions, kept_velocities, times = [], [], []
    for k in range(scenario.steps):
        m = truth.measure()
        if k % record_every == 0:
            kept_positions.append(truth.positions.copy())
            kept_velocities.append(truth.velocities.copy())
            times.append(truth.time)
        assert m.winds is not None  # with anemometers
        wanted, state, _ = wanted_velocities(config, state, truth.time, m.concentrations, m.winds)
        truth.advance(accelerations(config, wanted, m.velocities))
    kept_positions.append(truth.positions.copy())
    kept_velocities.append(truth.velocities.copy())
    times.append(truth.time)
    n = len(times)
    zeros = np.zeros((n, scenario.n_agents))
    return Trajectories(np.array(times), np.array(kept_positions), np.array(kept_velocities), zeros, zeros)
