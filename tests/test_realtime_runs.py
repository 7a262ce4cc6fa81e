"""Real-time swarms as processes, which take as long as the time they simulate: a run with faults (an agent
stalls, two die, one restarts) and a run across network namespaces ("hosts") with packet loss. (A cut graph,
in real time in process: tests/test_in_process_swarm.py.)

Both start together (conftest.realtime_process_runs) at the first of the suite's wall-clock tests, which run last,
in process, while these two go on beside them; each test here then waits for its own run. Each run has a ROS
domain of its own (the launcher's lock; multihost: namespaces of its own). Real processes, real bags.
"""

from __future__ import annotations

import json

import pytest
from swarm_runtime.bag_reader import run_metadata

from conftest import CAN_MAKE_HOSTS, FAULTS, Run, check_bag

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]


def test_the_swarm_goes_on_when_an_agent_stalls_agents_die_and_a_restarted_one_rejoins(
    realtime_process_runs: dict[str, Run],
) -> None:
    """The formation started 8 m from the source. Agent 3 is stopped (SIGSTOP) for 2 s while the formation
    still forms (large commands): its body brakes instead of flying on with its last command. Agents 3 and 5
    are then killed at t = 5 s and agent 3 restarted at 12 s: the run completes, the losses are reported with
    their times, and the survivors (all but 5) reach the source in their formation (undisturbed, the batch run
    ends 0.65 m from it after 70 s)."""
    code, stdout, stderr = realtime_process_runs["faults"].wait()
    out = realtime_process_runs["faults"].out
    assert code == 0, stderr
    assert "agent_5 lost at t = " in stdout and "the swarm goes on" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["faults"][0] == {"kind": "stop", "agent": 3, "at_s": 1.0, "duration_s": 2.0}
    lost = {a["id"]: a["time_s"] for a in summary["agents_lost"]}
    assert set(lost) == {3, 5} and all(4.5 < t < 7.0 for t in lost.values()), summary["agents_lost"]
    assert summary["agents_rejoined"] == [{"id": 3, "time_s": 12.0}] and summary["survivors"] == [1, 2, 3, 4, 6, 7]
    assert summary["survivors_final_distance_to_source"] < 1.5, summary
    assert summary["survivors_formation_rms_error"] < 0.5, summary
    # the run's timing is in its summary: agent 5 answers nothing from 5 s of the 70, agent 3 from 5 s to 12 s and
    # while stopped: about 15 % of the (agent, measurement) pairs missed
    assert 0 < summary["latency_p50_ms"] <= summary["latency_p99_ms"] and summary["latency_samples"] > 5000, summary
    assert 0.12 < summary["missed_fraction"] < 0.2 and summary["realtime_factor"] > 0.95, summary
    log = (out / "logs" / "field_server.log").read_text()
    assert "agent 3: no command for" in log and "braking to a stop" in log and "agent 3: commands again" in log
    assert "agent 5: no command for" in log
    assert (out / "logs" / "agent_3.restart1.log").exists()
    check_bag(out / "run.mcap")
    assert run_metadata(out / "run.mcap")["faults"] == " ".join(FAULTS)


@pytest.mark.skipif(not CAN_MAKE_HOSTS, reason="needs root, ip, nft")
def test_the_swarm_reaches_the_source_across_hosts_with_packet_loss(realtime_process_runs: dict[str, Run]) -> None:
    """scripts/multihost.sh: 4 hosts, 5 % of the frames on the bridge dropped (the lossless case is the same run
    with no rule), discovery through a Fast DDS discovery server on host 1 (simple discovery is every other run's,
    on loopback); the bridge's counters see discovery, user data and every host's traffic."""
    code, stdout, stderr = realtime_process_runs["multihost"].wait()
    out = realtime_process_runs["multihost"].out
    assert code == 0, stderr
    assert "multihost: 4 hosts" in stdout
    summary = json.loads((out / "summary.json").read_text())
    network = summary["network"]
    print(json.dumps(network | {"final_distance_to_source": summary["final_distance_to_source"]}))
    assert network["hosts"] == 4 and network["loss_percent"] == 5.0 and network["latency_p50_ms"] is not None
    assert summary["final_distance_to_source"] < 1.5, summary
    assert network["missed_fraction"] > 0.01  # the bridge does drop frames: steps go unanswered
    assert network["discovery"] == "server at 10.77.0.1:11811" and network["startup_s"] > 0, network
    assert 0 < network["discovery_frames"] < network["user_frames"] and network["agent_host_kbit_s"] > 0, network
    assert all(h["sent_bytes"] > 0 and h["received_bytes"] > 0 for h in network["per_host"]), network
    assert (out / "run.mcap").stat().st_size > 1_000_000  # (a real-time bag's form: the faults run checks it)
