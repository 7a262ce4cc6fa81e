"""The per-agent controller (what each agent node runs) reproduces the
vectorised batch simulator when every agent only sees its neighbours' data."""

from collections.abc import Callable

import numpy as np
import pytest

from field_server.batch import run_batch
from field_server.truth import TruthSimulator
from swarm_agent.core.agent import AgentConfig, AgentController
from swarm_agent.core.scenario import Scenario


def run_distributed(scenario: Scenario) -> np.ndarray:
    truth = TruthSimulator(scenario)
    agents = [AgentController(AgentConfig.from_mission(scenario.mission, i + 1)) for i in range(scenario.n_agents)]
    positions = [truth.positions.copy()]
    while not truth.done:
        m = truth.measure()
        shared = [a.share(m.step, m.positions[i], m.velocities[i], m.concentrations[i]) for i, a in enumerate(agents)]
        nearby = truth.nearby_agents()
        commands = []
        for i, a in enumerate(agents):
            nbrs = [shared[j - 1] for j in a.config.neighbour_ids]
            wind = m.winds[i] if m.winds is not None else None
            commands.append(a.act(m.time, shared[i], m.headings[i], nbrs, nearby[i], m.attitudes[i], wind).command)
        truth.advance(np.array(commands))
        positions.append(truth.positions.copy())
    return np.array(positions)


@pytest.mark.parametrize(
    "name",
    [
        "default",
        "single_integrator",
        "unicycle",
        "level_curve",
        pytest.param("combined", marks=pytest.mark.long),
        "thesis/ch5_quadrotor",
        pytest.param("beyond/spatial_noise_adaptive", marks=pytest.mark.long),
        "beyond/free_formation",
        pytest.param("beyond/plume_search", marks=pytest.mark.long),
    ],
)
def test_per_agent_controllers_equal_the_batch_run(scenario_named: Callable[[str], Scenario], name: str) -> None:
    sc = scenario_named(name)
    # the whole run: widening, travel, narrowing; the plume search's first surges, returns and casts
    long = {"combined": 200.0, "beyond/spatial_noise_adaptive": 150.0, "beyond/plume_search": 40.0}
    sc = sc.replaced(duration_s=min(sc.world.duration_s, long.get(name, 200 * sc.mission.control_period_s)))
    batch = run_batch(sc).positions
    distributed = run_distributed(sc)
    assert distributed.shape == batch.shape
    assert np.max(np.abs(distributed - batch)) < 1e-9
