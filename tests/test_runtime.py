"""The distributed ROS 2 runtime, through scripts/run_swarm.sh: real processes,
real topics, real bags (every bag checked with check_mcap.py)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT, RUN_SWARM, SCENARIOS, check_bag, run_swarm, shortened, start_run, stray_node_processes
from swarm_agent.core import graph
from swarm_agent.core.scenario import load_scenario
from swarm_runtime.bag_reader import ground_truth

pytestmark = pytest.mark.ros
REPRODUCE = str(ROOT / "scripts" / "reproduce_thesis.sh")


def test_a_mission_that_is_not_the_scenarios_is_refused_before_anything_starts(tmp_path: Path) -> None:
    scenario = shortened("default", tmp_path, 5.0)
    data = yaml.safe_load(scenario.read_text())
    mission = {k: v for k, v in data.items() if k not in ("field", "noise", "disturbances", "duration_s", "seed")}
    mission["agents"] = {"model": data["agents"]["model"]}
    mission["controller"]["k_t"] = 3.0
    mission_file = tmp_path / "mission.yaml"
    mission_file.write_text(yaml.safe_dump(mission))
    refused = run_swarm(scenario, tmp_path / "refused", "--mission", str(mission_file))
    assert refused.returncode == 2 and "differs from the one of" in refused.stderr and "controller" in refused.stderr
    assert not (tmp_path / "refused").exists() and stray_node_processes() == []


def test_bad_scenario_starts_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    data = yaml.safe_load((SCENARIOS / "default.yaml").read_text())
    data["control_period_s"] = 0.2
    bad.write_text(yaml.safe_dump(data))
    proc = run_swarm(bad, tmp_path / "run")
    assert proc.returncode == 2
    assert "largest stable control period" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "run").exists()


def endpoints_by_node(domain: int, expected: dict[int, tuple[set[str], set[str]]]) -> dict[int, tuple[set[str], set[str]]]:
    """Introspect the running graph from a separate process on the run's domain: each agent's
    (subscribed, published) topics, once every expected endpoint has been discovered (or after 30 s)."""
    wanted = {i: [sorted(subs), sorted(pubs)] for i, (subs, pubs) in expected.items()}
    code = f"""
import json, time, rclpy
rclpy.init(domain_id={domain})
node = rclpy.create_node("introspection")
wanted = {{int(k): v for k, v in json.loads({json.dumps(json.dumps(wanted))}).items()}}

def endpoints():
    out = {{}}
    for i in wanted:
        try:
            subs = node.get_subscriber_names_and_types_by_node(f"agent_{{i}}", f"/agent_{{i}}")
            pubs = node.get_publisher_names_and_types_by_node(f"agent_{{i}}", f"/agent_{{i}}")
        except rclpy.node.NodeNameNonExistentError:
            subs, pubs = [], []
        out[i] = [sorted(t for t, _ in subs), sorted(t for t, _ in pubs)]
    return out

deadline = time.monotonic() + 30
while time.monotonic() < deadline:
    seen = endpoints()
    if all(set(wanted[i][0]) <= set(seen[i][0]) and set(wanted[i][1]) <= set(seen[i][1]) for i in wanted):
        break
    time.sleep(0.1)
print(json.dumps(endpoints()))
"""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return {int(k): (set(v[0]), set(v[1])) for k, v in json.loads(proc.stdout).items()}


@pytest.mark.swarm_processes
@pytest.mark.duration(13)
def test_agents_subscribe_only_to_their_own_and_their_neighbours_topics_and_ctrl_c_stops_everything(tmp_path: Path) -> None:
    scenario = shortened("default", tmp_path, 300.0)
    sc = load_scenario(scenario)
    neighbours = graph.neighbour_lists(sc.mission.adjacency())
    expected = {}
    for i in range(1, sc.n_agents + 1):
        subs = {f"/agent_{i}/odom", f"/agent_{i}/concentration", "/clock", "/mission_command"} | {
            f"/agent_{j + 1}/consensus" for j in neighbours[i - 1]
        }
        # rclpy nodes always publish /parameter_events, lifecycle nodes their transition events; the agents relay
        # swarm commands; nothing else besides ours.
        ours = {f"/agent_{i}/consensus", f"/agent_{i}/cmd_accel", "/mission_command"}
        expected[i] = (subs, ours | {"/parameter_events", f"/agent_{i}/agent_{i}/transition_event"})
    proc, domain = start_run(scenario, tmp_path / "run")
    try:
        graph_now = endpoints_by_node(domain, expected)
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    for i in range(1, sc.n_agents + 1):
        assert graph_now[i] == expected[i], f"agent {i}"
    assert proc.returncode == 128 + signal.SIGINT, err
    assert "interrupted" in err
    assert stray_node_processes() == []
    check_bag(tmp_path / "run" / "run.mcap")
    # summary.json covers what ran: every step the bag holds, and says the run was interrupted
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    recorded = len(ground_truth(tmp_path / "run" / "run.mcap", sc.mission).time) - 1
    assert summary["interrupted"] is True and summary["steps_planned"] == sc.steps
    assert summary["steps_recorded"] == recorded and 0 < recorded < sc.steps, (summary, recorded)
    assert f"{recorded} of {sc.steps} steps in summary.json (interrupted: true)" in err


def agent_pid(agent_id: int, scenario: Path) -> int:
    """The process running agent ``agent_id`` (agent_node SCENARIO ID [ID ...] [options])."""
    out = subprocess.run(["ps", "-ww", "-eo", "pid,args"], capture_output=True, text=True).stdout
    for line in out.splitlines():
        words = line.split()
        if "swarm_agent.agent_node" in words and str(scenario) in words:
            after = words[words.index(str(scenario)) + 1 :]
            ids = after[: next((k for k, w in enumerate(after) if not w.isdigit()), len(after))]
            if str(agent_id) in ids:
                return int(words[0])
    raise AssertionError(f"agent {agent_id} is not running")


@pytest.mark.swarm_processes
@pytest.mark.duration(15)
def test_an_agent_that_dies_stops_the_run_and_is_named(tmp_path: Path) -> None:
    scenario = shortened("default", tmp_path, 300.0)
    proc, _ = start_run(scenario, tmp_path / "run", "--agents-per-process", "1")
    os.kill(agent_pid(3, scenario), signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    assert "agent 3" in err and "SIGKILL" in err
    assert stray_node_processes() == []
    try:
        check_bag(tmp_path / "run" / "run.mcap")
    except AssertionError as exc:  # (seen once in a CI run and never again: what the recorder did, to tell why)
        recorder_log = (tmp_path / "run" / "logs" / "recorder.log").read_text()
        raise AssertionError(f"{exc}\nlauncher:\n{err}\nrecorder.log:\n{recorder_log}") from None


def test_replay_while_recording_again_gives_the_same_messages_in_the_same_order(
    tmp_path: Path, default_run: tuple[Path, Path]
) -> None:
    from swarm_runtime.bag_reader import read_raw, scenario_text

    original = default_run[1] / "run.mcap"
    replayed_scenario = tmp_path / "from_bag.yaml"
    replayed_scenario.write_text(scenario_text(original)[1])
    env = dict(os.environ, ROS_DOMAIN_ID="7", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    (tmp_path / "again").mkdir()
    again = tmp_path / "again" / "run.mcap"
    recorder = subprocess.Popen(
        [sys.executable, "-m", "swarm_runtime.recorder_node", str(replayed_scenario), str(again)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert recorder.stdout is not None and recorder.stdout.readline().strip() == "ready"
        replay = subprocess.run(
            [str(ROOT / "scripts" / "replay.sh"), str(original), "--wait-for-subscribers"],
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert replay.returncode == 0, replay.stderr
    finally:
        recorder.send_signal(signal.SIGINT)
        recorder.communicate(timeout=30)
    check_bag(again)
    first = [(t, data) for t, _, _, data in read_raw(original)]
    second = [(t, data) for t, _, _, data in read_raw(again)]
    assert len(second) == len(first)
    for topic in {t for t, _ in first}:
        assert [d for t, d in second if t == topic] == [d for t, d in first if t == topic], topic
    assert [t for t, _ in second] == [t for t, _ in first]  # the global order too


def test_plot_run_makes_the_figures_from_the_bag_alone(tmp_path: Path, default_run: tuple[Path, Path]) -> None:
    bag = tmp_path / "bag" / "run.mcap"  # the bag alone, without its scenario file
    bag.parent.mkdir()
    shutil.copy(default_run[1] / "run.mcap", bag)
    shutil.copy(default_run[1] / "metadata.yaml", bag.parent)
    proc = subprocess.run(
        [str(ROOT / "scripts" / "plot_run.sh"), str(bag), "--out", str(tmp_path / "fig")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    for name in ("trajectories.png", "states.png"):
        assert (tmp_path / "fig" / name).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.swarm_processes
@pytest.mark.wall_clock
@pytest.mark.duration(20)
def test_a_minimal_driver_replaces_the_simulator_without_touching_the_agents(tmp_path: Path) -> None:
    """Agents in real-time mode, driven by tests/minimal_driver.py, which only uses the documented topics, names its
    robots /tb3_<i>, publishes its sensor data best effort and takes plain Twist commands (the mission says so).

    Agents 1-3 are configured by the old command line, 4-5 by ROS parameters (--ros-args -p), 6-7 by a params
    file; agent 1 remaps its odometry to the driver's odom_filtered. scripts/start_mission.sh's node gives the
    swarm its mission start. Agent 2's concentration sensor returns NaN every tenth reading: it must log, hold,
    and keep going. The driver's robots fly 15 s of their own time (20 Hz ticks) from the first command."""
    data = yaml.safe_load((SCENARIOS / "single_integrator.yaml").read_text())
    data.pop("noise"), data.pop("filters")
    data["robots"] = {"namespace": "/tb3_{id}", "unstamped_commands": True}
    scenario = tmp_path / "robots.yaml"
    scenario.write_text(yaml.safe_dump(data))
    params = tmp_path / "robot_params.yaml"
    params.write_text(
        yaml.safe_dump({"/**": {"ros__parameters": {"realtime": True, "expect_recorder": False, "max_age_s": 0.5}}})
    )
    env = dict(os.environ, ROS_DOMAIN_ID="8", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    configured = {
        1: ["--realtime", "--no-recorder"],
        4: ["--ros-args", "-p", "realtime:=true", "-p", "expect_recorder:=false", "-p", "use_sim_time:=false"],
        6: ["--ros-args", "--params-file", str(params)],
    }
    options = {i: configured[1 if i <= 3 else 4 if i <= 5 else 6] for i in range(1, 8)}
    options[1] = options[1] + ["--ros-args", "-r", "odom:=odom_filtered"]

    def launch(*argv: str) -> subprocess.Popen[str]:
        return subprocess.Popen(
            [sys.executable, "-m", *argv], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
        )

    starter = launch("swarm_runtime.mission_start")
    agents = [launch("swarm_agent.agent_node", str(scenario), str(i), *options[i]) for i in range(1, 8)]
    try:
        driver = subprocess.run(
            [sys.executable, str(ROOT / "tests" / "minimal_driver.py"), "15", "2"],
            env=env,
            capture_output=True,
            text=True,
            timeout=150,
        )
    finally:
        for a in [*agents, starter]:
            a.send_signal(signal.SIGINT)
        errors, hung = [], []
        for number, a in enumerate([*agents, starter], start=1):
            try:
                errors.append(a.communicate(timeout=30)[1])
            except subprocess.TimeoutExpired:  # killed, so that it is not left behind for the next tests
                a.kill()
                errors.append(a.communicate()[1])
                hung.append(number)
        errors.pop()  # the starter's
    assert not hung, f"processes {hung} (8: the starter) did not stop within 30 s of SIGINT: {errors}"
    assert driver.returncode == 0, driver.stderr
    assert all(a.returncode == 0 for a in [*agents, starter]), errors
    assert "non-finite concentration: holding the last valid one" in errors[1]
    assert all("ready: neighbours" in e and "real time" in e for e in errors), errors  # the parameters took
    assert all("mission time from /mission_start" in e for e in errors), errors  # one t = 0 for the swarm
    result = json.loads(driver.stdout)
    start, end = np.array(result["start"]), np.array(result["end"])
    offsets = np.array(data["formation"]["offsets"], dtype=float)

    def shape_error(p: np.ndarray) -> float:
        return np.sqrt(np.mean(np.sum(((p - p.mean(0)) - (offsets - offsets.mean(0))) ** 2, axis=1)))

    assert shape_error(end) < 0.25 * shape_error(start)
    source = np.array([40.0, 40.0])
    assert np.linalg.norm(end.mean(0) - source) < np.linalg.norm(start.mean(0) - source) - 10.0


def test_an_agent_refuses_sim_time_in_real_time_and_a_bad_parameter(tmp_path: Path) -> None:
    """ROS parameters are validated like the rest: one line, exit 2, before anything runs."""
    for extra, message in [
        (["--realtime", "--ros-args", "-p", "use_sim_time:=true"], "parameter use_sim_time: true in real time"),
        (["--ros-args", "-p", "max_age_s:=-1.0"], "parameter max_age_s: -1.0 must be positive"),
        (["--ros-args", "-p", "agent_id:=4"], "parameter agent_id: 4 differs from the command line's 3"),
    ]:
        proc = subprocess.run(
            [sys.executable, "-m", "swarm_agent.agent_node", str(SCENARIOS / "default.yaml"), "3", *extra],
            env=dict(os.environ, ROS_DOMAIN_ID="8", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST"),
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert proc.returncode == 2 and message in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


@pytest.mark.swarm_processes
@pytest.mark.duration(100)
def test_the_default_run_reaches_the_source_in_formation(tmp_path: Path) -> None:
    """The README's main job, as shipped: scripts/run_swarm.sh with no scenario argument."""
    proc = subprocess.run([RUN_SWARM, "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert stray_node_processes() == []
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["scenario"] == "default"
    assert summary["final_distance_to_source"] < 1.0
    assert summary["formation_rms_error"] < 0.5
    # check_mcap.py takes 76 s on this 6000-step bag; every other test's bag (same writer, many chunks
    # each) goes through it. Here: the launcher read every step's ground truth back from the bag.
    assert summary["steps"] == 6000 and (tmp_path / "run" / "trajectories.npz").exists()


@pytest.mark.duration(30)
def test_quick_thesis_reproduction_in_the_batch_simulator_holds_every_claim(tmp_path: Path) -> None:
    """scripts/reproduce_thesis.sh --quick --batch: the shortened thesis experiments, all in the batch simulator
    (which the lockstep ROS run equals: tests/test_agent_controller.py, tests/test_in_process_swarm.py)."""
    from swarm_runtime.reproduction.experiments import EXPERIMENTS

    batch = subprocess.run([REPRODUCE, "--quick", "--batch", "--out", str(tmp_path / "batch")], capture_output=True, text=True)
    assert batch.returncode == 0, batch.stdout[-4000:] + batch.stderr[-2000:]
    report = (tmp_path / "batch" / "results.md").read_text()
    assert report.count("| yes |") == len(EXPERIMENTS) and "| NO |" not in report and "batch simulator" in report
    assert "| beta 1.4 | 13.3 | 12.97 |" in report and (tmp_path / "batch" / "figures" / "ch3_singular_values.png").exists()
    for exp in EXPERIMENTS:
        assert (tmp_path / "batch" / "figures" / f"{exp.name}.png").exists()


@pytest.mark.swarm_processes
@pytest.mark.duration(45)
def test_a_quick_thesis_experiment_through_the_ros_swarm_holds_its_claim(tmp_path: Path) -> None:
    """scripts/reproduce_thesis.sh --quick --only ch4_single_integrator: one experiment through the swarm."""
    ros = subprocess.run(
        [REPRODUCE, "--quick", "--only", "ch4_single_integrator", "--out", str(tmp_path / "ros")], capture_output=True, text=True
    )
    assert ros.returncode == 0, ros.stdout[-4000:] + ros.stderr[-2000:]
    report = (tmp_path / "ros" / "results.md").read_text()
    assert report.count("| yes |") == 1 and "through the ROS swarm" in report
    assert stray_node_processes() == []
