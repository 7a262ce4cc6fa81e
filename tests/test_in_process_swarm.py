"""The ROS nodes in process (tests/in_process.py): the simulator node and every agent node on one executor,
message for message what a launched run does, without starting processes."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import intruder
import numpy as np
import pytest
import rclpy
import yaml
from geometry_msgs.msg import Vector3Stamped
from in_process import in_process_swarm
from rclpy.serialization import serialize_message

from conftest import SCENARIOS, near_source, shortened
from field_server.batch import run_batch
from field_server.simulator_schedules import LockstepSimulatorSchedule
from swarm_agent import exit_codes, topics
from swarm_agent.core.scenario import load_scenario
from swarm_msgs.msg import ConsensusState
from swarm_runtime.bench import grid_scenario

pytestmark = pytest.mark.nodes

# A quadrotor's odometry carries its attitude as a quaternion and its velocity in the body frame: their round
# trip through the message is exact to 1 ulp only, and the hover model's start-up transient amplifies that
# (measured: 2e-20 m after one step, 1e-11 m after 20, 9e-9 m at most, then it settles); the other models'
# messages carry the numbers unchanged.
QUADROTOR_TOLERANCE_M = 1e-7


VARIANTS = {  # name+variant: a shipped scenario with changes
    # disturbance steps (thesis Sec. 7.5.1) on the level-curve run, to cover them too
    "disturbed": {"disturbances": [{"time_s": 5.0, "agents": [1, 3, 4], "displacement": [3.0, -2.0]}]},
    # the benchmark's coarse_to_fine: the adaptive scale started at its widest
    "wide_first": {
        "formation_scale": yaml.safe_load((SCENARIOS / "beyond" / "spatial_noise_adaptive.yaml").read_text())["formation_scale"]
        | {"initial_scale": 4.0}
    },
}


@pytest.mark.parametrize(
    "name, duration",
    [
        ("default", 15.0),
        ("single_integrator", 10.0),
        ("quadrotor_fleet", 10.0),  # a lagged vehicle with a speed limit (the agents saturate, the bodies lag)
        ("unicycle", 4.0),
        ("level_curve+disturbed", 10.0),
        ("thesis/ch5_quadrotor", 2.0),
        ("thesis/ch3_sensor_network", 1.0),
        ("beyond/spatial_noise_adaptive", 30.0),
        ("beyond/spatial_noise_adaptive+wide_first", 10.0),
        ("beyond/free_formation", 10.0),
        ("beyond/basin_hopping", 35.0),  # the first maximum at ~22 s, then the first leg
    ],
)
def test_a_lockstep_run_of_the_nodes_equals_the_batch_run(tmp_path: Path, name: str, duration: float) -> None:
    shipped, _, variant = name.partition("+")
    scenario = shortened(shipped, tmp_path, duration, **VARIANTS.get(variant, {}))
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
    if sc.mission.basin_hopping is not None:  # ... or concluded a maximum and left it on a leg
        assert listener.series("basin_hops").max() >= 1


def wind_velocity(m: Vector3Stamped) -> np.ndarray:
    return np.array([m.vector.x, m.vector.y])


SEARCHES: dict[str, dict[str, dict] | None] = {  # each agent flies its own search: the benchmark's methods
    "infotaxis_swarm": None,  # the shipped scenario: infotaxis pooling the neighbours' hits
    "infotaxis_alone": {"infotaxis": {"pool_neighbours": False}},  # the single-robot baseline, one per agent
    "surge_cast": {"surge_cast": {}},  # the single-robot surge-cast, one per agent
    "surge_cast_stepwise": {"surge_cast": {"stepwise": True}},  # its classic stepwise form
    "infotaxis_space_aware": {"infotaxis": {"space_aware": True}},  # the swarm's infotaxis by Loisy & Eloy's cost
    "infotaxis_averaged": {"infotaxis": {"alternative_models": [{"diffusivity": 2.27, "lifetime_s": 2981.0, "hit_rate": 0.109}]}},
    # settled early (a tenth of the posterior near its mode), each agent still probes around the mode
    "infotaxis_probing": {"infotaxis": {"probe_radius_m": 2.0, "settle_mass": 0.1}},
    # the same on the complete graph: every agent hears (and pools) every other (docs/beyond.md, section 17)
    "infotaxis_probing_complete": {"infotaxis": {"probe_radius_m": 2.0, "settle_mass": 0.1}, "graph": {"generator": "complete"}},
    # with the intermittent plume's measured hit table (as scenarios/beyond/infotaxis_tables.yaml weighs it)
    "infotaxis_tabled": {
        "infotaxis": {
            "alternative_models": yaml.safe_load((SCENARIOS / "beyond/infotaxis_tables.yaml").read_text())["infotaxis"][
                "alternative_models"
            ][2:]
        }
    },
}


@pytest.mark.parametrize("search", list(SEARCHES))
def test_a_search_of_its_own_flown_by_the_nodes_equals_the_batch_run(tmp_path: Path, search: str) -> None:
    """scenarios/beyond/infotaxis_swarm.yaml started 10 m downwind of the source (in the gas), 12 s, with each
    search of the benchmark's that flies no formation: pooled infotaxis (each agent pools the hits of the
    neighbours it hears through their shared states, as the batch run pools its graph's), infotaxis alone and
    surge-cast (unconnected searchers, one truth)."""
    start = np.array(yaml.safe_load((SCENARIOS / "beyond/infotaxis_swarm.yaml").read_text())["agents"]["initial_positions"])
    scenario = shortened("beyond/infotaxis_swarm", tmp_path, 12.0)
    data = yaml.safe_load(scenario.read_text())
    data["agents"]["initial_positions"] = (start + [-16.0, 12.0]).tolist()
    change = SEARCHES[search]
    if change is not None and "infotaxis" in change:
        data["infotaxis"] |= change["infotaxis"]
        data |= {key: value for key, value in change.items() if key != "infotaxis"}
    elif change is not None:
        del data["infotaxis"]
        data |= change
    scenario.write_text(yaml.safe_dump(data))
    sc = load_scenario(scenario)
    with in_process_swarm(scenario) as swarm:
        assert swarm.run() == 0
        ros, readings = swarm.positions, swarm.listener.series("concentration_input")
    batch = run_batch(sc)
    assert np.max(np.abs(ros - batch.positions)) < 1e-9
    assert (readings > 0).mean() > 0.05, "hits to act on (measured: 7 % for surge-cast, more for infotaxis)"
    legs = np.diff(ros[::20, :, :2], axis=0)  # each agent's displacement per decision (1 s)
    assert np.linalg.norm(legs - legs.mean(axis=1, keepdims=True), axis=-1).max() > 0.5, "legs of their own, no formation"


def test_a_plume_search_of_the_nodes_equals_the_batch_run_and_the_anemometers_publish_the_wind(tmp_path: Path) -> None:
    """The filament plume read through MOX sensors and the swarm's plume search (its agents read their
    anemometers and share their memory), started 10 m downwind of the source (in the gas)."""
    start = np.array(yaml.safe_load((SCENARIOS / "beyond/plume_search.yaml").read_text())["agents"]["initial_positions"])
    start += [-16.0, 12.0]
    scenario = shortened("beyond/plume_search", tmp_path, 10.0)
    data = yaml.safe_load(scenario.read_text())
    data["agents"]["initial_positions"] = start.tolist()
    scenario.write_text(yaml.safe_dump(data))
    sc = load_scenario(scenario)
    winds: list[np.ndarray] = []
    with in_process_swarm(scenario) as swarm:
        probe = rclpy.create_node("wind_probe", context=swarm.context)
        probe.create_subscription(Vector3Stamped, "/agent_5/wind", lambda m: winds.append(wind_velocity(m)), topics.RELIABLE)
        swarm.add(probe)
        assert swarm.run() == 0
        ros, readings = swarm.positions, swarm.listener.series("concentration_input")
        detections, valid = swarm.listener.series("plume_detection_s"), swarm.listener.series("plume_anchor_valid")
    batch = run_batch(sc)
    assert np.max(np.abs(ros - batch.positions)) < 1e-9
    assert (readings > 0).mean() > 0.1 and (readings == 0).mean() > 0.1, "MOX detections and silences both"
    assert len(winds) == sc.steps and abs(np.linalg.norm(winds, axis=1).mean() - 1.0) < 0.05
    assert valid[-1].all() and valid[0].sum() == 0, "every agent knows where gas rose (by consensus), none at first"
    assert np.ptp(detections[-1]) < 0.5 and detections[-1].min() > 0, "they agree on the latest detection"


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


@pytest.mark.parametrize(
    "topic, make",
    [("/agent_2/consensus", intruder.forged_state), ("/agent_4/odom", intruder.odometry)],
    ids=["forged_consensus_states", "foreign_odometry"],
)
def test_a_foreign_publisher_stops_a_lockstep_run_and_is_named(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], topic: str, make: Callable[[int], Any]
) -> None:
    """A peer on the run's domain publishes on a run topic: the nodes that read it see a second publisher and
    stop the lockstep run (exit 5) with the topic and the intruder named; forged states are screened meanwhile."""
    scenario = shortened("default", tmp_path, 300.0)
    with in_process_swarm(scenario) as swarm:
        peer = rclpy.create_node("intruder", context=swarm.context)
        swarm.add(peer)
        pub = peer.create_publisher(type(make(0)), topic, intruder.QOS)
        swarm.spin_until(lambda: pub.get_subscription_count() > 0 and swarm.simulator.truth.step > 5, 30.0)
        for k in range(6):
            pub.publish(make(k))
            swarm.spin_until(lambda: True, 1.0)
        assert swarm.run(timeout_s=30.0) == exit_codes.INTRUSION
        screened = {agent.config.agent_id: sum(agent._ignored.values()) for agent in swarm.agents}
    err = capfd.readouterr().err
    assert "intrusion" in err and topic in err and "/intruder" in err, err[-3000:]
    assert "Traceback" not in err
    if "consensus" in topic:  # agent 2's neighbours screened the forged states before the run stopped
        assert any(screened[j] for j in (1, 3, 7)), screened


@pytest.mark.wall_clock
@pytest.mark.duration(6)
def test_forged_states_in_real_time_are_ignored_and_reported_and_the_run_goes_on(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    scenario = shortened("default", tmp_path, 6.0)
    with in_process_swarm(scenario, realtime=True) as swarm:
        peer = rclpy.create_node("intruder", context=swarm.context)
        swarm.add(peer)
        pub = peer.create_publisher(ConsensusState, "/agent_2/consensus", intruder.QOS)
        swarm.spin_until(lambda: swarm.simulator.truth.step > 10, 30.0)
        for k in range(30):
            pub.publish(intruder.forged_state(k))
            pub.publish(serialize_message(intruder.forged_state(k))[:40])  # a payload cut short: no ConsensusState
            swarm.spin_until(lambda: True, 0.01)
        assert swarm.run(timeout_s=60.0) == 0
        screened = {agent.config.agent_id: sum(agent._ignored.values()) for agent in swarm.agents}
        undecodable = {agent.config.agent_id: agent._ignored["undecodable"] for agent in swarm.agents}
    err = capfd.readouterr().err
    assert all(screened[j] for j in (1, 3, 7)), screened
    assert all(undecodable[j] for j in (1, 3, 7)) and "a payload that does not decode" in err, undecodable
    assert "intrusion: /agent_2/consensus has 2 publishers" in err and "Traceback" not in err


@pytest.mark.wall_clock
def test_an_injected_receive_delay_ages_the_neighbours_states(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """receive_delay_s holds each neighbour state that long in the agents' receive path (no netem here). Beyond
    the max age (0.5 s) every state is stale on use: each agent reports its neighbours lost and holds."""
    scenario = shortened("default", tmp_path, 4.0)
    with in_process_swarm(scenario, realtime=True, receive_delay_s=0.6) as swarm:
        assert swarm.run(timeout_s=60.0) == 0
    err = capfd.readouterr().err
    for i in range(1, 8):
        assert f"[agent_{i}.agent_{i}]: neighbour(s)" in err and "no usable neighbour left" in err
    assert err.count("no usable neighbour left") >= 7, err[-3000:]


@pytest.mark.parametrize("name", ["grid_20", pytest.param("swarm_100", marks=pytest.mark.duration(40))])
def test_a_large_lockstep_run_of_the_nodes_equals_the_batch_run(tmp_path: Path, name: str) -> None:
    """The benchmark's 4 x 5 grid swarm (2 s) and the shipped 100-agent scenario (1 s): every node, one executor."""
    data = grid_scenario() if name == "grid_20" else yaml.safe_load((SCENARIOS / "swarm_100.yaml").read_text())
    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(yaml.safe_dump(dict(data, duration_s=2.0 if name == "grid_20" else 1.0)))
    sc = load_scenario(scenario)
    with in_process_swarm(scenario) as swarm:
        assert swarm.run(timeout_s=300.0) == 0
        ros = swarm.positions
    assert ros.shape == (sc.steps + 1, sc.n_agents, 2)
    assert np.max(np.abs(ros - run_batch(sc).positions)) < 1e-9


def test_an_agent_that_stops_answering_ends_a_lockstep_run_by_name(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """Agent 5 stops answering (its callbacks no longer run, as a stopped process): the simulator waits its step
    timeout for the command and ends the run (exit 3; the launcher's 1) naming the silent agent."""
    with in_process_swarm(shortened("default", tmp_path, 300.0)) as swarm:
        schedule = swarm.simulator.schedule
        assert isinstance(schedule, LockstepSimulatorSchedule)
        schedule.step_timeout_s = 2.0
        swarm.spin_until(lambda: swarm.simulator.truth.step >= 10, 30.0)
        swarm.silence(5)
        assert swarm.run(timeout_s=30.0) == exit_codes.AGENT_TIMEOUT
        step = swarm.simulator.truth.step
    err = capfd.readouterr().err
    assert f"agent(s) [5] sent no command for t = {step * 0.05:.3f} s within 2 s" in err, err[-2000:]


@pytest.mark.wall_clock
@pytest.mark.duration(25)
def test_a_cut_graph_leaves_the_isolated_agent_holding_and_the_connected_part_going_on(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    """In real time, agents 2 and 4 are gone at t = 5 s (graph of Fig. 1.4: ring 2..7, spokes 1-2, 1-4, 1-6):
    agent 3 loses both its neighbours and is cut off; agents 1, 5 and 7 keep one neighbour each (6), fewer than
    the two the gradient needs, so their estimate falls back to eq. (2.10). The isolated agent has neither a
    formation term nor a gradient (fallback zero): its damping brings it to rest and it holds. The connected
    part {1, 5, 6, 7} goes on to the source (measured, with a tenth of the default's noise: 5.4 m at the cut, 1.0 m
    after 25 s)."""
    scenario = near_source(tmp_path, 8.0, 25.0, noise_scale=0.1)
    with in_process_swarm(scenario, realtime=True) as swarm:
        started = time.monotonic()
        swarm.spin_until(lambda: swarm.simulator.truth.time >= 5.0, 30.0)
        swarm.kill(2)
        swarm.kill(4)
        assert swarm.run(timeout_s=90.0) == 0
        realtime_factor = swarm.simulator.truth.time / (time.monotonic() - started)
        positions, dt = swarm.positions, swarm.simulator.scenario.mission.control_period_s
    err = capfd.readouterr().err
    source = np.array([40.0, 80.0])
    connected = positions[:, [0, 4, 5, 6]].mean(axis=1)
    at_cut = float(np.linalg.norm(connected[round(5.0 / dt)] - source))
    end = float(np.linalg.norm(connected[-1] - source))
    assert end < min(3.0, at_cut - 2.0), f"{at_cut=:.2f} m, {end=:.2f} m, real-time factor {realtime_factor:.2f}"
    isolated = positions[round(12.0 / dt) :, 2]
    assert np.max(np.linalg.norm(isolated - isolated[0], axis=1)) < 0.05  # at rest from a few seconds after the cut
    agent_3 = "\n".join(line for line in err.splitlines() if "[agent_3.agent_3]" in line)
    assert "no usable neighbour" in agent_3 and "holds" in agent_3, agent_3[-600:]
    assert any("[agent_1.agent_1]" in line and "gradient by the fallback" in line for line in err.splitlines())


@pytest.mark.parametrize(
    "name, duration, commands",
    [
        (
            "default",
            12.0,
            [{"time_s": 3.0, "kind": "pause"}, {"time_s": 6.0, "kind": "resume"}, {"time_s": 9.0, "kind": "abort"}],
        ),
        (
            "level_curve",
            10.0,
            [{"time_s": 0.0, "kind": "seek", "formation_scale": 1.5}, {"time_s": 5.0, "kind": "track", "psi_ref": 1.5}],
        ),
        ("thesis/ch5_quadrotor", 2.0, [{"time_s": 1.0, "kind": "pause"}]),
    ],
    ids=["pause_resume_abort", "seek_then_track", "quadrotor_pause"],
)
def test_a_lockstep_run_with_swarm_commands_equals_the_batch_run(
    tmp_path: Path, name: str, duration: float, commands: list[dict[str, Any]]
) -> None:
    """The simulator issues the scenario's schedule on /mission_command; every agent switches at each command's
    time, as the batch run does, and says in its shared state which command it flies."""
    scenario = shortened(name, tmp_path, duration, commands=commands)
    sc = load_scenario(scenario)
    with in_process_swarm(scenario) as swarm:
        assert swarm.run() == 0
        ros, flown = swarm.positions, swarm.listener.series("command_sequence")
    batch = run_batch(sc)
    tolerance = QUADROTOR_TOLERANCE_M if sc.mission.model.name == "quadrotor" else 1e-9
    assert np.max(np.abs(ros - batch.positions)) < tolerance
    times = np.arange(sc.steps) * sc.mission.control_period_s
    # step k shares what was flown at step k - 1: the newest command due then
    expected = [
        max([k + 1 for k, c in enumerate(commands) if c["time_s"] <= t - sc.mission.control_period_s + 1e-9], default=0)
        for t in times
    ]
    assert flown.tolist() == [[e] * sc.n_agents for e in expected]
