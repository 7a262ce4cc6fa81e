"""Throughput and scale through ROS: several agents per process, a 100-agent lockstep run equal to the batch
run, and the benchmark's file (its shape, not its speed)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from swarm_runtime.bag_reader import ground_truth
from swarm_runtime.bench import grid_scenario

from conftest import ROOT, SCENARIOS, check_bag, run_swarm, shortened, stray_node_processes
from field_server.batch import run_batch
from swarm_agent.core.scenario import load_scenario

pytestmark = pytest.mark.ros


def test_agents_grouped_in_processes_still_equal_the_batch_run(tmp_path: Path) -> None:
    """--agents-per-process 3: processes of agents 1-3, 4-6 and 7 (one node each, own names and topics)."""
    scenario = shortened("default", tmp_path, 5.0)
    out = tmp_path / "run"
    proc = run_swarm(scenario, out, "--agents-per-process", "3", "--no-figures")
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in (out / "logs").glob("agent*.log")) == ["agent_7.log", "agents_1-3.log", "agents_4-6.log"]
    log = (out / "logs" / "agents_4-6.log").read_text()
    assert all(f"[agent_{i}.agent_{i}]: ready" in log for i in (4, 5, 6))
    sc = load_scenario(scenario)
    assert np.max(np.abs(ground_truth(out / "run.mcap", sc.mission).positions - run_batch(sc).positions)) < 1e-9
    refused = run_swarm(scenario, tmp_path / "refused", "--agents-per-process", "3", "--realtime", "--fault", "kill:3@1")
    assert refused.returncode == 2 and "--fault acts on one agent's process" in refused.stderr


def test_a_100_agent_lockstep_run_of_the_shipped_scenario_equals_the_batch_run(tmp_path: Path) -> None:
    data = yaml.safe_load((SCENARIOS / "swarm_100.yaml").read_text())
    data["duration_s"] = 1.0
    scenario = tmp_path / "swarm_100.yaml"
    scenario.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    proc = run_swarm(scenario, out, "--no-figures", timeout=600)
    assert proc.returncode == 0, proc.stderr
    check_bag(out / "run.mcap")
    sc = load_scenario(scenario)
    ros = ground_truth(out / "run.mcap", sc.mission)
    assert ros.positions.shape == (21, 100, 2)
    assert np.max(np.abs(ros.positions - run_batch(sc).positions)) < 1e-9
    assert stray_node_processes() == []


def test_bench_quick_writes_the_figures_the_issue_names(tmp_path: Path) -> None:
    out = tmp_path / "bench.json"
    proc = subprocess.run(
        [str(ROOT / "scripts" / "bench.sh"), "--quick", "--out", str(out)], capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    bench = json.loads(out.read_text())
    lockstep = bench["lockstep"]["7_agents"]
    for key in ("steps_per_s", "startup_s", "rss_mb_total", "cpu_s_per_step"):
        assert isinstance(lockstep[key], float) and lockstep[key] > 0, (key, lockstep)
    for n in (7, 100):
        batch = bench["batch"][f"{n}_agents"]
        assert batch["wall_s"] > 0 and batch["rss_mb_peak"] > 0 and batch["steps"] == 2000, batch
    assert out.with_suffix(".png").stat().st_size > 10_000


def test_a_20_agent_lockstep_run_equals_the_batch_run(tmp_path: Path) -> None:
    """The benchmark's 4 x 5 grid swarm (two agent processes of ten)."""
    scenario = tmp_path / "grid.yaml"
    scenario.write_text(yaml.safe_dump(dict(grid_scenario(), duration_s=2.0)))
    proc = run_swarm(scenario, tmp_path / "run", "--no-figures")
    assert proc.returncode == 0, proc.stderr
    sc = load_scenario(scenario)
    ros = ground_truth(tmp_path / "run" / "run.mcap", sc.mission)
    assert ros.positions.shape == (41, 20, 2)
    assert np.max(np.abs(ros.positions - run_batch(sc).positions)) < 1e-9
