"""Runs every variant of the chosen experiments through the swarm (the launcher, lockstep) and judges their claims.

``batch=True`` runs them in the batch simulator instead, which the lockstep ROS run equals (tests check
both: tests/test_agent_controller.py, tests/test_in_process_swarm.py): the same claims in a fraction of the time.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from field_server.trajectories import Trajectories
from swarm_agent.core.scenario import Scenario, apply_changes, load_scenario
from swarm_runtime.bag_reader import ConsensusSeries
from swarm_runtime.reproduction.claims import Outcome
from swarm_runtime.reproduction.experiments import EXPERIMENTS, Experiment, RunData, Variant

ROOT = Path(__file__).resolve().parents[4]
THESIS = ROOT / "scenarios" / "thesis"


def variant_file(exp: Experiment, variant: Variant, quick: bool, workdir: Path) -> Path:
    """The scenario file of one variant (the shipped one if nothing changes)."""
    path = THESIS / f"{exp.name}.yaml"
    if quick:
        path = quick_file(exp, path, workdir)
    if not variant.changes:
        return path
    data = apply_changes(yaml.safe_load(path.read_text()), variant.changes)
    out = workdir / f"{exp.name}_{variant.label.replace(' ', '_').replace('.', '')}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def quick_file(exp: Experiment, path: Path, workdir: Path) -> Path:
    """--quick: the experiment's overrides, and the formation moved to ``quick_start_m`` from the source."""
    data = yaml.safe_load(path.read_text())
    data.update(exp.quick)
    if exp.quick_start_m is not None:
        from field_server.fields import ScalarField

        scenario = load_scenario(path)
        source = ScalarField(scenario.world.field).source_position(0.0)
        start = np.array(scenario.world.initial_positions)
        centroid = start.mean(axis=0)[:2]
        shift = np.zeros(start.shape[1])
        shift[:2] = (source - centroid) * (1.0 - exp.quick_start_m / np.linalg.norm(source - centroid))
        data["agents"]["initial_positions"] = (start + shift).tolist()
        if "hold_position" in scenario.mission.model.model_only_gains:  # the LQR loop holds the thesis' origin: move it along
            data["controller"]["hold_position"] = (np.array(scenario.mission.controller.hold_position) + shift).tolist()
    out = workdir / f"{exp.name}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def extras(scenario: Scenario, traj: Trajectories) -> dict:
    """Measurements the checks need beyond summary.json."""
    from field_server.fields import ScalarField
    from field_server.metrics import recovery_time, travel_speed

    m = scenario.mission
    found: dict = {"avoidance_radius": m.controller.avoidance_radius}
    found["travel_speed"] = travel_speed(ScalarField(scenario.world.field), traj.time, traj.positions)
    set_speed = m.model.set_speed(m.controller)
    if set_speed is not None:
        found["set_speed"] = set_speed
    if m.model.attitude_size:
        found["max_tilt_deg"] = float(np.degrees(traj.tilts.max()))
    if scenario.world.disturbances and any(p.psi_ref is not None for p in m.mode.phases):
        found["recovery_s"] = recovery_time(scenario, traj.time, traj.positions)
    return found


def _bar(done: int, total: int, label: str) -> str:
    width = 30
    filled = int(width * done / total)
    return f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label}"


def _through_ros(path: Path, run_dir: Path, exp: Experiment) -> RunData | str:
    """One variant through the swarm: its RunData, or why the run failed."""
    from swarm_runtime.bag_reader import consensus_series

    # lockstep; the agents read stamps, so they need no /clock (20 % faster); the figures are drawn here
    proc = subprocess.run(
        [sys.executable, "-m", "swarm_runtime.launcher", str(path), "--out", str(run_dir), "--no-sim-time", "--no-figures"],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0:
        return proc.stderr.strip().splitlines()[-1]
    scenario = load_scenario(path)
    traj = Trajectories.load(run_dir / "trajectories.npz")  # the launcher's reading of the bag
    shared = consensus_series(run_dir / "run.mcap", scenario.mission) if exp.measure else None
    return RunData(scenario, traj, shared)


def _in_batch(path: Path, run_dir: Path) -> RunData:
    """One variant in the batch simulator: the RunData its lockstep ROS run gives, and its summary.json."""
    from field_server.batch import run_batch
    from field_server.metrics import summarise

    scenario = load_scenario(path)
    result = run_batch(scenario)
    run_dir.mkdir(parents=True)
    summary = summarise(scenario, result.time, result.positions, result.velocities, result.wall_time_s)
    (run_dir / "summary.json").write_text(json.dumps(summary))
    steps = len(result.gradients)
    shared = ConsensusSeries(  # what the agents share at step k: phi_i[k], the estimate of step k - 1, s_i[k]
        steps=np.arange(steps),
        concentration_state=result.concentration_estimates
        if scenario.mission.filters.enabled
        else np.full((steps, scenario.n_agents), np.nan),
        gradient=np.concatenate([np.zeros_like(result.gradients[:1]), result.gradients[:-1]]),
        formation_scale=result.formation_scales,
    )
    return RunData(scenario, result.trajectories(), shared)


def run_experiments(
    out: Path, quick: bool, only: list[str] | None = None, batch: bool = False
) -> list[tuple[Experiment, Outcome]]:
    """Run (through the swarm, or in the batch simulator), measure, draw and judge; figures go to ``out``/figures."""
    from field_server.plotting import plot_figures

    chosen = [e for e in EXPERIMENTS if not only or e.name in only]
    plan = [(exp, v) for exp in chosen for v in exp.variants if not quick or v.label in (exp.quick_variants or (v.label,))]
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    rows = []
    done = 0
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for exp in chosen:
            measurements: dict[str, dict] = {}
            data: dict[str, RunData] = {}
            failure = None
            for _, variant in [(e, v) for e, v in plan if e is exp]:
                print(_bar(done, len(plan), f"{exp.name} {variant.label}".strip()), flush=True)
                done += 1
                path = variant_file(exp, variant, quick, work)
                run_dir = work / f"{exp.name}_{len(data)}"
                run = _in_batch(path, run_dir) if batch else _through_ros(path, run_dir, exp)
                if isinstance(run, str):
                    failure = f"the run {variant.label} failed: {run}".replace("run  ", "run ")
                    break
                scenario, traj = run.scenario, run.trajectories
                data[variant.label] = run
                summary = json.loads((run_dir / "summary.json").read_text())
                measurements[variant.label] = summary | extras(scenario, traj) | (exp.measure(run) if exp.measure else {})
            if failure:
                rows.append((exp, Outcome(failure, False)))
                continue
            if exp.plot is not None:
                exp.plot(data, figures / f"{exp.name}.png")
            else:
                run = data[""]
                plot_figures(run.scenario, run.trajectories, figures / f"{exp.name}.png", figures / f"{exp.name}_states.png")
            rows.append((exp, exp.check(measurements)))
        print(_bar(len(plan), len(plan), "done"), flush=True)
    return rows
