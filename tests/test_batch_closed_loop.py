"""Closed-loop acceptance of the batch simulator on the shipped scenarios."""

import dataclasses
import json
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from conftest import ROOT
from field_server.batch import run_batch
from field_server.fields import ScalarField
from field_server.metrics import SUMMARY_KEYS, summarise
from field_server.trajectories import Trajectories
from swarm_agent.core.scenario import Scenario


def summary_of(scenario: Scenario) -> tuple[Any, dict]:
    r = run_batch(scenario)
    return r, summarise(scenario, r.time, r.positions, r.velocities, r.wall_time_s)


@pytest.mark.long
def test_default_scenario_with_noise_reaches_the_source_in_formation(scenario_named: Callable[[str], Scenario]) -> None:
    _, s = summary_of(scenario_named("default"))
    print(json.dumps(s, indent=1))
    assert s["final_distance_to_source"] < 1.0
    assert s["formation_rms_error"] < 0.5
    assert s["source_position"] == [40.0, 80.0]


@pytest.mark.long
def test_default_scenario_without_noise_ends_within_0_3_m(scenario_named: Callable[[str], Scenario]) -> None:
    sc = scenario_named("default")
    quiet = sc.replaced(
        noise=dataclasses.replace(sc.world.noise, position_variance=(0.0,) * 7, concentration_variance=(0.0,) * 7),
        filters=dataclasses.replace(sc.mission.filters, enabled=False),
    )
    _, s = summary_of(quiet)
    assert s["final_distance_to_source"] < 0.3
    assert s["formation_rms_error"] < 0.5


def test_runs_are_deterministic_for_a_seed(scenario_named: Callable[[str], Scenario]) -> None:
    sc = scenario_named("default").replaced(duration_s=20.0)
    a, b = run_batch(sc), run_batch(sc)
    assert np.array_equal(a.positions, b.positions)
    c = run_batch(sc.replaced(seed=sc.world.seed + 1))
    assert not np.array_equal(a.positions, c.positions)


@pytest.mark.long
def test_level_curve_centroid_tracks_psi_ref_at_the_commanded_speed(scenario_named: Callable[[str], Scenario]) -> None:
    sc = scenario_named("level_curve")
    r, s = summary_of(sc)
    assert s["level_error_mean"] < 0.05
    phase = sc.mission.mode.phases[0]
    centroid = r.positions.mean(axis=1)
    late = r.time >= sc.world.duration_s / 2
    speed = np.linalg.norm(np.diff(centroid[late], axis=0), axis=1).mean() / sc.mission.control_period_s
    assert speed == pytest.approx(phase.k_t / phase.gamma, rel=0.1)
    field = ScalarField(sc.world.field)
    agent_err = np.abs(field.value(r.positions[late], 0.0) - phase.psi_ref).mean()
    print(f"centroid level error {s['level_error_mean']:.4f}, agents' {agent_err:.3f}, speed {speed:.3f} m/s")


@pytest.mark.long
def test_combined_mode_switches_from_seeking_to_tracking_both_levels(scenario_named: Callable[[str], Scenario]) -> None:
    sc = scenario_named("combined")
    r, s = summary_of(sc)
    field = ScalarField(sc.world.field)
    centroid = r.positions.mean(axis=1)
    for k, phase in enumerate(sc.mission.mode.phases[1:], start=1):
        end = sc.mission.mode.phases[k + 1].start_s if k + 1 < len(sc.mission.mode.phases) else sc.world.duration_s
        late = (r.time > (phase.start_s + end) / 2) & (r.time <= end)
        assert np.abs(field.value(centroid[late]) - phase.psi_ref).mean() < 0.1, f"phase {k}"
    assert s["level_error_max"] < 0.5


@pytest.mark.long
def test_unicycles_reach_the_source_without_entering_the_avoidance_radius(scenario_named: Callable[[str], Scenario]) -> None:
    sc = scenario_named("unicycle")
    _, s = summary_of(sc)
    print(json.dumps(s, indent=1))
    assert s["final_distance_to_source"] < 1.0
    assert s["min_interagent_distance"] > sc.mission.controller.avoidance_radius
    assert s["min_obstacle_clearance"] > sc.mission.controller.avoidance_radius


def test_single_integrators_reach_the_source(scenario_named: Callable[[str], Scenario]) -> None:
    _, s = summary_of(scenario_named("single_integrator"))
    assert s["final_distance_to_source"] < 1.0


@pytest.mark.ros
def test_simulate_script_writes_trajectories_summary_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = subprocess.run([str(ROOT / "scripts" / "simulate.sh"), "--out", str(out)], capture_output=True, text=True, check=True)
    assert "final_distance_to_source" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert tuple(summary) == SUMMARY_KEYS
    assert summary["scenario"] == "default" and summary["steps"] == 6000
    traj = Trajectories.load(out / "trajectories.npz")  # the layout run_swarm.sh writes from a bag
    assert traj.positions.shape == (6001, 7, 2) and traj.tilts.shape == (6001, 7)
    with np.load(out / "estimates.npz") as estimates:
        assert estimates["gradients"].shape == (6000, 7, 2)
    assert (out / "states.png").exists()
    assert (out / "trajectories.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
