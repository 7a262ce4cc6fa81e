"""Faults in a run: parsing --fault (in process) and the option's limits. (The real-time swarm that goes on
when agents stall, die and come back, and a cut graph: tests/test_realtime_runs.py.)"""

from __future__ import annotations

from pathlib import Path

import pytest
from swarm_runtime.faults import FaultError, parse_fault, schedule

from conftest import run_swarm, shortened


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
def test_a_receive_delay_is_for_real_time_only(tmp_path: Path) -> None:
    """--delay S (what it does to the agents: tests/test_in_process_swarm.py) is refused in lockstep."""
    refused = run_swarm(shortened("default", tmp_path, 6.0), tmp_path / "lockstep", "--delay", "0.1")
    assert refused.returncode == 2 and "--delay 0.1: a delay of 0..10 s, in real time only" in refused.stderr
