"""The plume searchers that fly without the swarm's formation, in the batch simulator.

Surge-cast (core.surge_cast) and infotaxis (core.infotaxis): each robot of the scenario runs it from its own
readings and its own anemometer, without communication (one robot is the single-robot baseline, N robots
are N independent searchers, as many as the swarm), or, for the swarm's infotaxis, pooling the hits of its
neighbours on the scenario's graph. The truth (field, plume, MOX sensors, noise, the bodies' limits) is the
same ``TruthSimulator`` the swarm's runs use, so every method meets the same plumes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from field_server.trajectories import Trajectories
from field_server.truth import Measurements, TruthSimulator
from swarm_agent.core import infotaxis
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.graph import SwarmGraph, adjacency
from swarm_agent.core.scenario import Scenario
from swarm_agent.core.scenario.gas_schema import InfotaxisConfig
from swarm_agent.core.surge_cast import SurgeCastConfig, SurgeCastState, accelerations, wanted_velocities

# The benchmark's surge-cast: core.surge_cast's defaults. field_server.plume_tuning's grid (48 combinations, seed
# 1001) found none better beyond chance: 0-2 of 30 single-robot successes each (docs/beyond.md, section 7).
SURGE_CAST = SurgeCastConfig()


# The benchmark's infotaxis, single and pooled: the best of field_server.plume_tuning's grid of the model's
# diffusivity, lifetime and rate (27 combinations, seed 1001; docs/beyond.md, section 8).
INFOTAXIS = InfotaxisConfig(diffusivity=0.25, lifetime_s=50.0, hit_rate=10.0)
INFOTAXIS_SWARM = InfotaxisConfig(diffusivity=0.25, lifetime_s=100.0, hit_rate=10.0)


def run_surge_cast(scenario: Scenario, config: SurgeCastConfig = SURGE_CAST, record_every: int = 1) -> Trajectories:
    """Every robot of ``scenario`` (double integrators with anemometers) casting and surging alone.

    Steps 0, K, 2K, ... (K = ``record_every``) and the final state are kept."""
    state = SurgeCastState.initial(scenario.n_agents)

    def velocity(m: Measurements) -> np.ndarray:
        nonlocal state
        assert m.winds is not None  # with anemometers
        wanted, state, _ = wanted_velocities(config, state, m.time, m.concentrations, m.winds)
        return accelerations(config.velocity_gain, wanted, m.velocities)

    return fly_searchers(scenario, "surge-cast", velocity, record_every)


def run_infotaxis(
    scenario: Scenario, config: InfotaxisConfig = INFOTAXIS, pooled: bool = False, record_every: int = 1
) -> Trajectories:
    """Every robot of ``scenario`` searching by infotaxis: alone, or ``pooled`` with its graph neighbours' hits.

    The grid is centred on the robots' start centroid. Steps 0, K, 2K, ... (K = ``record_every``) and the final
    state are kept. (The same search as a mission's ``infotaxis`` section flown by run_batch and the agents.)"""
    n = scenario.n_agents
    centre = np.asarray(scenario.world.initial_positions, float)[:, :2].mean(axis=0)
    config = replace(config, grid_centre=(float(centre[0]), float(centre[1])), pool_neighbours=pooled)
    graph = SwarmGraph.from_adjacency(adjacency(n, scenario.mission.edges))
    state = infotaxis.InfotaxisState.initial(n, n, len(infotaxis.grid(config)))
    period, agents = scenario.mission.control_period_s, np.arange(n)

    def velocity(m: Measurements) -> np.ndarray:
        nonlocal state
        assert m.winds is not None  # with anemometers
        wanted, state = infotaxis.step(config, state, period, graph, agents, m.positions[:, :2], m.concentrations, m.winds)
        return accelerations(config.velocity_gain, wanted, m.velocities)

    return fly_searchers(scenario, "infotaxis", velocity, record_every)


def fly_searchers(
    scenario: Scenario, method: str, control: Callable[[Measurements], np.ndarray], record_every: int
) -> Trajectories:
    """The robots of ``scenario`` flying ``control`` (measurements -> accelerations) through its truth."""
    if scenario.mission.model.name != "double_integrator" or not scenario.world.sensors.has_anemometer:
        raise ScenarioError(f"{scenario.name}: {method} flies double integrators with anemometers (sensors.anemometer)")
    truth = TruthSimulator(scenario)
    kept_positions, kept_velocities, times = [], [], []
    for k in range(scenario.steps):
        m = truth.measure()
        if k % record_every == 0:
            kept_positions.append(truth.positions.copy())
            kept_velocities.append(truth.velocities.copy())
            times.append(truth.time)
        truth.advance(control(m))
    kept_positions.append(truth.positions.copy())
    kept_velocities.append(truth.velocities.copy())
    times.append(truth.time)
    n = len(times)
    zeros = np.zeros((n, scenario.n_agents))
    return Trajectories(np.array(times), np.array(kept_positions), np.array(kept_velocities), zeros, zeros)
