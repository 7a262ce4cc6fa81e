"""Faults in a run: parsing --fault (in process), and a real-time swarm that goes on when agents stall,
die and come back (real processes, real bags)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from swarm_runtime.bag_reader import run_metadata
from swarm_runtime.faults import FaultError, parse_fault, schedule

from conftest import check_bag, near_source, run_swarm, shortened, stray_node_processes


def test_faults_parse_and_schedule_and_bad_ones_are_named() -> None:
    stop = parse_fault("stop:3@8+2", 7, 30.0)
    assert (stop.kind, stop.agent, stop.at_s, stop.duration_s) == ("stop", 3, 8.0, 2.0) and stop.label() == "stop:3@8+2"
    actions = schedule([parse_fault("kill:5@12", 7, 30.0), stop, parse_fault("restart:5@20", 7, 30.0)])
    assert [(a.what, a.agent, a.at_s) for a in actions] == [
        ("stop", 3, 8.0),
        ("continue", 3, 10.0),
        ("kill", 5, 12.0),
        ("restart", 5, 20.0),
    ]
    for bad, message in [
        ("explode:3@8", "not a fault"),
        ("kill:9@8", "agent 9 does not exist"),
        ("kill:3@40", "not within the run"),
        ("stop:3@8", "a stop takes"),
        ("kill:3@8+2", "a stop takes"),
        ("kill:three@8", "write kill:AGENT@T"),
    ]:
        with pytest.raises(FaultError, match=message):
            parse_fault(bad, 7, 30.0)


@pytest.mark.ros
def test_the_swarm_goes_on_when_an_agent_stalls_agents_die_and_a_restarted_one_rejoins(tmp_path: Path) -> None:
    """Real time, the formation started 8 m from the source. Agent 3 is stopped (SIGSTOP) for 2 s while the
    formation still forms (large commands): its body brakes instead of flying on with its last command. Agents 3
    and 5 are then killed at t = 5 s and agent 3 restarted at 12 s: the run completes, the losses are reported
    with their times, and the survivors (all but 5) reach the source in their formation (undisturbed, the batch
    run ends 0.65 m from it after 70 s)."""
    out = tmp_path / "run"
    labels = ["stop:3@1+2", "kill:3@5", "kill:5@5", "restart:3@12"]
    faults = [arg for label in labels for arg in ("--fault", label)]
    proc = run_swarm(near_source(tmp_path, 8.0, 70.0), out, "--realtime", *faults, "--no-figures")
    assert proc.returncode == 0, proc.stderr
    assert "agent_5 lost at t = " in proc.stdout and "the swarm goes on" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["faults"][0] == {"kind": "stop", "agent": 3, "at_s": 1.0, "duration_s": 2.0}
    lost = {a["id"]: a["time_s"] for a in summary["agents_lost"]}
    assert set(lost) == {3, 5} and all(4.5 < t < 7.0 for t in lost.values()), summary["agents_lost"]
    assert summary["agents_rejoined"] == [{"id": 3, "time_s": 12.0}] and summary["survivors"] == [1, 2, 3, 4, 6, 7]
    assert summary["survivors_final_distance_to_source"] < 1.5, summary
    assert summary["survivors_formation_rms_error"] < 0.5, summary
    log = (out / "logs" / "field_server.log").read_text()
    assert "agent 3: no command for" in log and "braking to a stop" in log and "agent 3: commands again" in log
    assert "agent 5: no command for" in log
    assert (out / "logs" / "agent_3.restart1.log").exists()
    check_bag(out / "run.mcap")
    assert run_metadata(out / "run.mcap")["faults"] == " ".join(labels)
    assert stray_node_processes() == []


@pytest.mark.ros
def test_a_cut_graph_leaves_the_isolated_agent_holding_and_the_connected_part_going_on(tmp_path: Path) -> None:
    """Agents 2 and 4 killed at t = 5 s (graph of Fig. 1.4: ring 2..7, spokes 1-2, 1-4, 1-6): agent 3 loses
    both its neighbours and is cut off; agents 1, 5 and 7 keep one neighbour each (6), fewer than the two the
    gradient needs, so their estimate falls back to eq. (2.10). The isolated agent has neither a formation
    term nor a gradient (fallback zero): its damping brings it to rest and it holds. The connected part
    {1, 5, 6, 7} goes on to the source (measured: 6.2 m at the cut, 1.3 m after 40 s)."""
    out = tmp_path / "run"
    proc = run_swarm(near_source(tmp_path, 8.0, 40.0), out, "--realtime", "--fault", "kill:2@5", "--fault", "kill:4@5")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["survivors"] == [1, 3, 5, 6, 7], summary
    run = np.load(out / "trajectories.npz")
    t, positions = run["time"], run["positions"]
    source = np.array([40.0, 80.0])
    connected = positions[:, [0, 4, 5, 6]].mean(axis=1)
    at_cut = float(np.linalg.norm(connected[np.searchsorted(t, 5.0)] - source))
    assert float(np.linalg.norm(connected[-1] - source)) < min(3.0, at_cut - 2.0), (at_cut, connected[-1])
    isolated = positions[np.searchsorted(t, 12.0) :, 2]
    assert np.max(np.linalg.norm(isolated - isolated[0], axis=1)) < 0.05  # at rest from a few seconds after the cut
    log = (out / "logs" / "agent_3.log").read_text()
    assert "no usable neighbour" in log and "holds" in log, log[-600:]
    assert "gradient by the fallback" in (out / "logs" / "agent_1.log").read_text()
    check_bag(out / "run.mcap")


@pytest.mark.ros
def test_a_receive_delay_is_for_real_time_only(tmp_path: Path) -> None:
    """--delay S (what it does to the agents: tests/test_in_process_swarm.py) is refused in lockstep."""
    refused = run_swarm(shortened("default", tmp_path, 6.0), tmp_path / "lockstep", "--delay", "0.1")
    assert refused.returncode == 2 and "--delay 0.1: a delay of 0..10 s, in real time only" in refused.stderr
