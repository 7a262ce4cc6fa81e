"""Real-time swarms as processes, which take as long as the time they simulate: a run with faults (an agent
stalls, two die, one restarts) and a run across network namespaces ("hosts") with packet loss. (A cut graph,
in real time in process: tests/test_in_process_swarm.py.)

One at a time (conftest.realtime_run: each takes about 1.5 of the 2 cores), each on a ROS domain of its own (the
launcher's lock; multihost: namespaces of its own). Real processes, real bags.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import CAN_MAKE_HOSTS, DEFAULT_SOURCE, FAULTS, FORMATION_OFFSETS, MULTIHOST, RUN_SWARM, check_bag, realtime_run
from field_server.trajectories import Trajectories
from swarm_runtime.bag_reader import run_metadata

pytestmark = [pytest.mark.ros, pytest.mark.swarm_processes, pytest.mark.wall_clock]


@pytest.mark.duration(55)
def test_the_swarm_goes_on_when_an_agent_stalls_agents_die_and_a_restarted_one_rejoins(tmp_path: Path) -> None:
    """The formation started 4 m from the source. Agent 3 is stopped (SIGSTOP) for 2 s while the formation
    still forms (large commands): its body brakes instead of flying on with its last command. Agents 3 and 5
    are then killed at t = 5 s and agent 3 restarted at 12 s: the run completes, the losses are reported with
    their times, and the survivors (all but 5) reach the source in their formation (undisturbed, the batch runs
    of seeds 1-3, with the tenth of the noise these runs have, within 0.7 m of it from 20 s)."""
    faults = [arg for label in FAULTS for arg in ("--fault", label)]
    code, stdout, stderr = realtime_run(tmp_path, RUN_SWARM, 4.0, 30.0, ["--realtime", *faults, "--no-figures"])
    out = tmp_path / "run"
    assert code == 0, stderr
    assert "agent_5 lost at t = " in stdout and "the swarm goes on" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["faults"][0] == {"kind": "stop", "agent": 3, "at_s": 1.0, "duration_s": 2.0}
    lost = {a["id"]: a["time_s"] for a in summary["agents_lost"]}
    assert set(lost) == {3, 5} and all(4.5 < t < 7.0 for t in lost.values()), summary["agents_lost"]
    assert summary["agents_rejoined"] == [{"id": 3, "time_s": 12.0}] and summary["survivors"] == [1, 2, 3, 4, 6, 7]
    # where the survivors hold the formation: each one's position less its offset, averaged (their centroid lies
    # about 1 m beside it without agent 5's offset); measured: 0.84-0.89 m on average from 20 s (five runs)
    trajectories, offsets = Trajectories.load(out / "trajectories.npz"), np.array(FORMATION_OFFSETS)
    survivors = [i - 1 for i in summary["survivors"]]
    centre = (trajectories.positions[:, survivors, :2] - offsets[survivors]).mean(axis=1)
    last = np.linalg.norm(centre[trajectories.time >= 20.0] - DEFAULT_SOURCE, axis=1)
    print(json.dumps({"formation_centre_from_20_s": float(last.mean())}))
    assert float(last.mean()) < 1.5 and summary["survivors_final_distance_to_source"] < 2.5, (last.mean(), summary)
    assert summary["survivors_formation_rms_error"] < 0.5, summary
    # the run's timing is in its summary: agent 5 answers nothing from 5 s of the 30, agent 3 from 5 s to 12 s and
    # while stopped: (25 + 9) / (7 x 30), about 16 % of the (agent, measurement) pairs missed
    assert 0 < summary["latency_p50_ms"] <= summary["latency_p99_ms"] and summary["latency_samples"] > 2500, summary
    # (the real-time factor counts the start-up too: 0.97 measured alone; a run beside another kept 0.6)
    assert 0.12 < summary["missed_fraction"] < 0.2 and summary["realtime_factor"] > 0.9, summary
    log = (out / "logs" / "field_server.log").read_text()
    assert "agent 3: no command for" in log and "braking to a stop" in log and "agent 3: commands again" in log
    assert "agent 5: no command for" in log
    assert (out / "logs" / "agent_3.restart1.log").exists()
    check_bag(out / "run.mcap")
    assert run_metadata(out / "run.mcap")["faults"] == " ".join(FAULTS)


@pytest.mark.skipif(not CAN_MAKE_HOSTS, reason="needs root, ip, nft")
@pytest.mark.duration(50)
def test_the_swarm_reaches_the_source_across_hosts_with_packet_loss(tmp_path: Path) -> None:
    """scripts/multihost.sh: 4 hosts, 5 % of the frames on the bridge dropped (the lossless case is the same run
    with no rule), discovery through a Fast DDS discovery server on host 1 (simple discovery is every other run's,
    on loopback); the bridge's counters see discovery, user data and every host's traffic."""
    options = ["--hosts", "4", "--loss", "5", "--discovery-server", "--no-figures"]
    code, stdout, stderr = realtime_run(tmp_path, MULTIHOST, 4.0, 30.0, options)
    out = tmp_path / "run"
    assert code == 0, stderr
    assert "multihost: 4 hosts" in stdout
    summary = json.loads((out / "summary.json").read_text())
    network = summary["network"]
    print(json.dumps(network | {"final_distance_to_source": summary["final_distance_to_source"]}))
    assert network["hosts"] == 4 and network["loss_percent"] == 5.0 and network["latency_p50_ms"] is not None
    # near the source the centroid wanders with the noise: judged on its average distance over the last 10 s (batch
    # runs without loss, seeds 1-3: 0.29-0.65 m; measured with the loss: 0.35-0.50 m in four runs)
    trajectories = Trajectories.load(out / "trajectories.npz")
    last = trajectories.time >= 20.0
    wander = np.linalg.norm(trajectories.positions[last].mean(axis=1)[:, :2] - DEFAULT_SOURCE, axis=1)
    print(json.dumps({"centroid_from_20_s": float(wander.mean())}))
    assert float(wander.mean()) < 1.5, (wander.mean(), summary["final_distance_to_source"])
    assert network["missed_fraction"] > 0.01  # the bridge does drop frames: steps go unanswered
    assert network["discovery"] == "server at 10.77.0.1:11811" and network["startup_s"] > 0, network
    assert 0 < network["discovery_frames"] < network["user_frames"] and network["agent_host_kbit_s"] > 0, network
    assert all(h["sent_bytes"] > 0 and h["received_bytes"] > 0 for h in network["per_host"]), network
    assert (out / "run.mcap").stat().st_size > 1_000_000  # (a real-time bag's form: the faults run checks it)
