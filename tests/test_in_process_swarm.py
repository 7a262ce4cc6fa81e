"""The ROS nodes in process (tests/in_process.py): the simulator node and every agent node on one executor,
message for message what a launched run does, without starting processes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from in_process import in_process_swarm

from conftest import shortened
from field_server.batch import run_batch
from swarm_agent.core.scenario import load_scenario

pytestmark = pytest.mark.nodes

# A quadrotor's odometry carries its attitude as a quaternion and its velocity in the body frame: their round
# trip through the message is exact to 1 ulp only, and the hover model's start-up transient amplifies that
# (measured: 2e-20 m after one step, 1e-11 m after 20, 9e-9 m at most, then it settles); the other models'
# messages carry the numbers unchanged.
QUADROTOR_TOLERANCE_M = 1e-7


@pytest.mark.parametrize(
    "name, duration",
    [
        ("default", 15.0),
        ("single_integrator", 10.0),
        ("unicycle", 4.0),
        ("level_curve", 10.0),
        ("thesis/ch5_quadrotor", 2.0),
        ("thesis/ch3_sensor_network", 1.0),
        ("beyond/spatial_noise_adaptive", 30.0),
        ("beyond/free_formation", 10.0),
    ],
)
def test_a_lockstep_run_of_the_nodes_equals_the_batch_run(tmp_path: Path, name: str, duration: float) -> None:
    # Disturbance steps (thesis Sec. 7.5.1) on the level-curve run, to cover them too.
    extra = {"disturbances": [{"time_s": 5.0, "agents": [1, 3, 4], "displacement": [3.0, -2.0]}]} if name == "level_curve" else {}
    scenario = shortened(name, tmp_path, duration, **extra)
    sc = load_scenario(scenario)
    with in_process_swarm(scenario) as swarm:
        assert swarm.run() == 0
        ros, listener = swarm.positions, swarm.listener
    batch = run_batch(sc)
    assert ros.shape == batch.positions.shape
    tolerance = QUADROTOR_TOLERANCE_M if sc.mission.model.name == "quadrotor" else 1e-9
    assert np.max(np.abs(ros - batch.positions)) < tolerance
    if sc.mission.filters.enabled:  # the agents' filter states and scales, as shared on their consensus topics
        assert np.max(np.abs(listener.series("concentration_state") - batch.concentration_estimates)) < 1e-9
        assert np.max(np.abs(listener.series("formation_scale") - batch.formation_scales)) < 1e-9
    if sc.mission.formation_scale.enabled:  # the run must have widened for the comparison to mean something
        assert batch.formation_scales.max() > 2.0


def test_agents_run_from_a_mission_only_file_under_their_robots_names_and_equal_the_batch_run(tmp_path: Path) -> None:
    """What a robot carries: the mission alone (no field, start positions, noise or duration); its robots have
    names of their own (robots.namespace), which every node follows."""
    scenario = shortened("default", tmp_path, 5.0)
    data = yaml.safe_load(scenario.read_text())
    data["robots"] = {"namespace": "/lab/robot_{id}"}
    scenario.write_text(yaml.safe_dump(data))
    mission = {k: v for k, v in data.items() if k not in ("field", "noise", "disturbances", "duration_s", "seed")}
    mission["agents"] = {"model": data["agents"]["model"]}
    mission_file = tmp_path / "mission.yaml"
    mission_file.write_text(yaml.safe_dump(mission))
    sc = load_scenario(scenario)
    with in_process_swarm(scenario, mission_file) as swarm:
        assert swarm.run() == 0
        ros = swarm.positions
        names = {name for name, _ in swarm.listener.get_topic_names_and_types()}
        assert all(node.get_namespace() == f"/lab/robot_{node.config.agent_id}" for node in swarm.agents)
    assert "/lab/robot_3/consensus" in names and "/lab/robot_3/odom" in names
    assert ros.shape == (sc.steps + 1, 7, 2)
    assert np.max(np.abs(ros - run_batch(sc).positions)) < 1e-9
