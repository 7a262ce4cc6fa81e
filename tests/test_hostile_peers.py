"""Hostile or sloppy peers on a launched run's domain, where the recorder is concerned: a peer flooding /clock.
The run is unharmed or stopped with the intrusion named, and its bag finished; never crashed, never silently
changed. (Forged consensus states and a foreign odometry publisher, which the agents and the simulator
screen: tests/test_in_process_swarm.py.)"""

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
