"""Hostile or sloppy peers on a run's domain: forged consensus states and a foreign odometry
publisher. The run is unharmed or stopped with the intrusion named; never crashed, never silently changed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, check_bag, shortened, start_run, stray_node_processes

pytestmark = pytest.mark.ros


def intrude(domain: int, topic: str, kind: str, count: int) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run(
        [sys.executable, str(ROOT / "tests" / "intruder.py"), topic, kind, str(count)],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )


def wait_under_clock_flood(run: subprocess.Popen, domain: int) -> str:
    """Flood /clock on the run's domain until the run ends; returns the run's stderr."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    flood = subprocess.Popen(
        [sys.executable, str(ROOT / "tests" / "intruder.py"), "/clock", "clock_flood", "60"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        return run.communicate(timeout=120)[1]
    finally:
        flood.send_signal(signal.SIGINT)
        flood.communicate(timeout=60)


def logs_without_tracebacks(run_dir: Path) -> dict[str, str]:
    logs = {p.stem: p.read_text() for p in (run_dir / "logs").glob("*.log")}
    for name, text in logs.items():
        assert "Traceback" not in text, f"{name} crashed:\n{text[-2000:]}"
    return logs


@pytest.mark.parametrize(
    "topic, kind",
    [("/agent_2/consensus", "forged_state"), ("/agent_4/odom", "odometry")],
    ids=["forged_consensus_states", "foreign_odometry"],
)
def test_a_foreign_publisher_stops_a_lockstep_run_and_is_named(tmp_path: Path, topic: str, kind: str) -> None:
    scenario = shortened("default", tmp_path, 300.0)
    proc, domain = start_run(scenario, tmp_path / "run", "--agents-per-process", "1")  # a log per agent
    try:
        sent = intrude(domain, topic, kind, 6)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.communicate(timeout=60)
    assert sent.returncode == 0 and "sent 6" in sent.stdout, sent.stderr
    assert proc.returncode == 1, err
    assert "intrusion" in err and topic in err and "/intruder" in err, err
    logs = logs_without_tracebacks(tmp_path / "run")
    if kind == "forged_state":  # agent 2's neighbours screened the forged states before the run stopped
        assert any("ignored" in logs[f"agent_{j}"] for j in (1, 3, 7)), {j: logs[f"agent_{j}"][-500:] for j in (1, 3, 7)}
    assert stray_node_processes() == []
    check_bag(tmp_path / "run" / "run.mcap")


def test_forged_states_in_real_time_are_ignored_and_reported_and_the_run_goes_on(tmp_path: Path) -> None:
    scenario = shortened("default", tmp_path, 8.0)
    proc, domain = start_run(scenario, tmp_path / "run", "--realtime")
    sent = intrude(domain, "/agent_2/consensus", "forged_state", 30)
    _, err = proc.communicate(timeout=120)
    assert sent.returncode == 0, sent.stderr
    assert proc.returncode == 0, err
    logs = logs_without_tracebacks(tmp_path / "run")
    assert all("ignored" in logs[f"agent_{j}"] for j in (1, 3, 7))
    assert any("intrusion: /agent_2/consensus has 2 publishers" in logs[f"agent_{j}"] for j in (1, 3, 7))
    assert stray_node_processes() == []
    check_bag(tmp_path / "run" / "run.mcap")


def test_a_busy_peer_on_a_recorded_topic_gets_the_run_stopped_by_name_and_the_bag_finished(tmp_path: Path) -> None:
    """A peer floods /clock (which the simulator publishes) and never lets it go quiet: the run stops with
    the intrusion named and the recorder finalises its bag within the launcher's grace (no SIGKILL)."""
    scenario = shortened("default", tmp_path, 300.0)
    proc, domain = start_run(scenario, tmp_path / "run")
    err = wait_under_clock_flood(proc, domain)
    assert proc.returncode == 1, err
    assert "intrusion" in err and "/clock" in err and "/intruder" in err, err
    assert "SIGKILL" not in err and "killed" not in err, err
    logs_without_tracebacks(tmp_path / "run")
    check_bag(tmp_path / "run" / "run.mcap")
    assert stray_node_processes() == []


def test_a_clock_flood_in_real_time_is_not_recorded_and_the_run_completes(tmp_path: Path) -> None:
    """A real-time run has no /clock: a peer flooding it reaches no node of the run."""
    scenario = shortened("default", tmp_path, 4.0)
    proc, domain = start_run(scenario, tmp_path / "run", "--realtime")
    err = wait_under_clock_flood(proc, domain)
    assert proc.returncode == 0, err
    report = check_bag(tmp_path / "run" / "run.mcap")
    assert "/clock" not in report
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["steps"] == 80
    assert stray_node_processes() == []
