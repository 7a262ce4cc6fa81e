"""Reproducing the thesis' experiments through the ROS swarm: ``scripts/reproduce_thesis.sh [--quick]``.

Every experiment is a scenario of scenarios/thesis/ run by run_swarm.sh
(lockstep); its claim is checked on the run's summary and bag. The report
(``results.md``: thesis claim, our measurement, whether it holds) and the
figures (made from the bags) go to ``--out`` (default docs/, with figures
under docs/figures/). ``--quick`` runs shortened variants (the formation
starts near its goal and runs for fewer seconds) that check the same claims;
the test suite runs them.

Covered: Chs. 4, 5 (quadrotors), 6 and 7 (double-integrator and quadrotor
level tracking). Not yet: the Ch. 2 estimator comparison and the Ch. 3
sensor-network filters through the swarm, the centralised baselines and the
parameter sweep (issue 4).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from swarm_agent.core.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[3]
THESIS = ROOT / "scenarios" / "thesis"
# Noisy normalised gradients disagree between agents, so their mean (what moves the centroid) is shorter
# than 1: with the Ch. 5 noise the swarm travels about 15 % below k_T x ramp gain (noise-free: about 5 %).
SPEED_TOLERANCE_QUADROTOR = 0.25
TRAVEL_AFTER_S = 10.0  # the travel speed is the centroid's median speed after this, farther than 5 m from the source


@dataclass(frozen=True)
class Outcome:
    measured: str
    holds: bool


@dataclass(frozen=True)
class Experiment:
    name: str  # the scenario file's stem
    figure: str
    claim: str  # the thesis' claim, quoted or paraphrased
    check: Callable[[dict, dict], Outcome]  # (summary, extras) -> outcome
    quick: dict = field(default_factory=dict)  # top-level scenario overrides for --quick
    quick_start_m: float | None = None  # --quick: the formation starts this far from the source


def _reaches_source(limit_m: float, formation_m: float) -> Callable[[dict, dict], Outcome]:
    def check(s: dict, _: dict) -> Outcome:
        d, f = s["final_distance_to_source"], s["formation_rms_error"]
        return Outcome(f"centroid {d:.2f} m from the source, formation RMS error {f:.2f} m", d < limit_m and f < formation_m)

    return check


def _formation_only(s: dict, _: dict) -> Outcome:
    f = s["formation_rms_error"]
    return Outcome(f"formation RMS error {f:.3f} m (min inter-agent distance {s['min_interagent_distance']:.2f} m)", f < 0.1)


def _avoids(with_obstacles: bool, seeks: bool) -> Callable[[dict, dict], Outcome]:
    def check(s: dict, extras: dict) -> Outcome:
        radius = extras["avoidance_radius"]
        ok = s["min_interagent_distance"] > radius
        text = f"min inter-agent distance {s['min_interagent_distance']:.2f} m (avoidance radius {radius} m)"
        if with_obstacles:
            ok &= s["min_obstacle_clearance"] > radius
            text += f", min obstacle clearance {s['min_obstacle_clearance']:.2f} m"
        if seeks:
            ok &= s["final_distance_to_source"] < 1.0
            text += f", centroid {s['final_distance_to_source']:.2f} m from the source"
        else:
            ok &= s["formation_rms_error"] < 0.1
            text += f", formation RMS error {s['formation_rms_error']:.3f} m"
        return Outcome(text, bool(ok))

    return check


def _quadrotors_reach_source(limit_m: float, formation_m: float) -> Callable[[dict, dict], Outcome]:
    """Ch. 5: source found, formation kept, and the travel speed is the one k_T sets (k_T x K_FT's ramp gain)."""

    def check(s: dict, extras: dict) -> Outcome:
        d, f, v, v_set = s["final_distance_to_source"], s["formation_rms_error"], extras["travel_speed"], extras["set_speed"]
        return Outcome(
            f"centroid {d:.2f} m from the source, formation RMS error {f:.2f} m; travel speed {v:.2f} m/s "
            f"(k_T x ramp gain of K_FT = {v_set:.2f} m/s); largest tilt {extras['max_tilt_deg']:.0f} deg (start-up transient)",
            d < limit_m and f < formation_m and abs(v / v_set - 1) < SPEED_TOLERANCE_QUADROTOR,
        )

    return check


def _level(bound: float, speed: float | None = None) -> Callable[[dict, dict], Outcome]:
    """Level error bounds after convergence; with ``speed``, the centroid's travel speed within 15 % of it."""

    def check(s: dict, extras: dict) -> Outcome:
        mean, mx, v = s["level_error_mean"], s["level_error_max"], extras["travel_speed"]
        return Outcome(
            f"level error at the centroid mean {mean:.3f}, max {mx:.3f}; centroid speed {v:.2f} m/s",
            mean < bound and mx < 2 * bound and (speed is None or abs(v / speed - 1) < 0.15),
        )

    return check


EXPERIMENTS = (
    Experiment(
        "ch4_double_integrator",
        "4.2-4.4",
        "agents maintain the formation and locate the maximum at (40, 80)",
        _reaches_source(1.0, 0.5),
        {"duration_s": 30.0},
        6.0,
    ),
    Experiment(
        "ch4_single_integrator",
        "4.5-4.7",
        "agents maintain the desired formation and locate the maximum",
        _reaches_source(1.0, 0.5),
        {"duration_s": 20.0},
        8.0,
    ),
    Experiment(
        "ch5_quadrotor",
        "5.2-5.5",
        "quadrotors keep the formation, reach (40, 80) at a constant speed set by k_T = 0.5, and stop there",
        _quadrotors_reach_source(1.5, 0.5),
        {"duration_s": 50.0},
        22.0,
    ),
    Experiment("ch6_case1_formation", "6.2", "all agents reach the desired formation", _formation_only, {"duration_s": 30.0}),
    Experiment(
        "ch6_case2_avoidance",
        "6.3",
        "agents reach the formation and avoid entering each other's region",
        _avoids(False, False),
        {"duration_s": 30.0},
    ),
    Experiment(
        "ch6_case3_seeking",
        "6.4",
        "the group moves up the gradient, avoids collisions and locates the source",
        _avoids(False, True),
        {"duration_s": 25.0},
        8.0,
    ),
    Experiment(
        "ch6_case4_obstacles",
        "6.5",
        "as 6.4, and agents avoid the obstacles on the way",
        _avoids(True, True),
        {"duration_s": 75.0},
        45.0,
    ),
    Experiment(
        "ch7_level_curve",
        "7.2",
        "the formation moves along psi = 1 and rejects the disturbance steps at 600 s",
        _level(0.05),
        {"duration_s": 160.0, "disturbances": [{"time_s": 120.0, "agents": [1, 3, 4], "displacement": [4.0, -4.0]}]},
        80.0,
    ),  # quick: start on the curve psi = 1, 80 m from the source
    Experiment(
        "ch7_combined",
        "7.3",
        "seek, then track the level curves psi = 1 and 2 in turn",
        _level(0.1),
        {
            "duration_s": 240.0,
            "mode": {
                "kind": "combined",
                "phases": [
                    {"start_s": 0, "law": "source_seeking", "k_t": 1.0, "gamma": 1.5},
                    {"start_s": 40, "law": "level_curve", "psi_ref": 1.0, "k_t": 0.75, "gamma": 1.5},
                    {"start_s": 140, "law": "level_curve", "psi_ref": 2.0, "k_t": 0.75, "gamma": 1.5},
                ],
            },
        },
    ),
    Experiment(
        "ch7_moving_source",
        "7.5 (text)",
        "the agents track a level curve while the source moves at 0.2 m/s",
        _level(0.25),
        {"duration_s": 100.0},
    ),
    Experiment(
        "ch7_expanding", "7 (text)", "the agents track a level curve of an expanding field", _level(0.15), {"duration_s": 100.0}
    ),
    Experiment(
        "ch7_quadrotor_moving_source",
        "7.4",
        "quadrotors track psi = 1 at 0.5 m/s while the source moves at 0.2 m/s",
        _level(0.1, speed=0.5),
        {"duration_s": 40.0},
        70.0,
    ),  # quick: start near the curve psi = 1
)


def _quick_variant(exp: Experiment, path: Path, workdir: Path) -> Path:
    data = yaml.safe_load(path.read_text())
    data.update(exp.quick)
    if exp.quick_start_m is not None:
        scenario = load_scenario(path)
        from field_server.fields import GaussianField

        source = GaussianField(scenario.field).source_position(0.0)
        start = np.array(scenario.initial_positions)
        centroid = start.mean(axis=0)[:2]
        shift = np.zeros(start.shape[1])
        shift[:2] = (source - centroid) * (1.0 - exp.quick_start_m / np.linalg.norm(source - centroid))
        data["agents"]["initial_positions"] = (start + shift).tolist()
        if scenario.model == "quadrotor":  # the LQR loop holds the thesis' origin: move it with the agents
            data["controller"]["hold_position"] = (np.array(scenario.controller.hold_position) + shift).tolist()
    out = workdir / f"{exp.name}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _extras(scenario, traj) -> dict:
    """Measurements the checks need beyond summary.json."""
    from field_server.fields import GaussianField
    from field_server.metrics import source_track

    extras: dict = {"avoidance_radius": scenario.controller.avoidance_radius}
    centroid = traj.positions.mean(axis=1)[:, :2]
    speed = np.linalg.norm(np.diff(centroid, axis=0), axis=1) / np.diff(traj.time)
    far = np.linalg.norm(centroid - source_track(GaussianField(scenario.field), traj.time), axis=1)[1:] > 5.0
    travelling = speed[far & (traj.time[1:] > TRAVEL_AFTER_S)]
    extras["travel_speed"] = float(np.median(travelling)) if len(travelling) else float("nan")
    if scenario.model == "quadrotor":
        from swarm_agent.core import quadrotor

        extras["set_speed"] = scenario.controller.k_t * quadrotor.ramp_gain(quadrotor.thesis_design())
        extras["max_tilt_deg"] = float(np.degrees(traj.tilts.max()))
    return extras


def _bar(done: int, total: int, label: str) -> str:
    width = 30
    filled = int(width * done / total)
    return f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label}"


def run_experiments(out: Path, quick: bool, only: list[str] | None = None) -> list[tuple[Experiment, Outcome]]:
    from field_server.plotting import plot_run, plot_states
    from swarm_runtime.bag_reader import ground_truth

    chosen = [e for e in EXPERIMENTS if not only or e.name in only]
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for k, exp in enumerate(chosen):
            print(_bar(k, len(chosen), exp.name), flush=True)
            path = THESIS / f"{exp.name}.yaml"
            if quick:
                path = _quick_variant(exp, path, work)
            run_dir = work / exp.name
            proc = subprocess.run(
                [str(ROOT / "scripts" / "run_swarm.sh"), str(path), "--out", str(run_dir)], capture_output=True, text=True
            )
            if proc.returncode != 0:
                rows.append((exp, Outcome(f"the run failed: {proc.stderr.strip().splitlines()[-1]}", False)))
                continue
            scenario = load_scenario(path)
            summary = json.loads((run_dir / "summary.json").read_text())
            traj = ground_truth(run_dir / "run.mcap", scenario.n_agents, scenario.model)
            plot_run(scenario, traj.time, traj.positions, traj.velocities, figures / f"{exp.name}.png")
            plot_states(scenario, traj.time, traj.positions, traj.velocities, figures / f"{exp.name}_states.png")
            rows.append((exp, exp.check(summary, _extras(scenario, traj))))
        print(_bar(len(chosen), len(chosen), "done"), flush=True)
    return rows


def write_report(rows: list[tuple[Experiment, Outcome]], out: Path, quick: bool) -> Path:
    lines = [
        "# Thesis experiments reproduced through the ROS swarm",
        "",
        f"Generated by `scripts/reproduce_thesis.sh{' --quick' if quick else ''}`: every row is a lockstep run of "
        "`scenarios/thesis/<experiment>.yaml` through `scripts/run_swarm.sh`; figures are made from the bags.",
        "Deviations from the thesis (gains, noise convention, errata) are in docs/design.md and the scenario files.",
        "",
        "| experiment | thesis figure | thesis claim | measured | holds |",
        "|---|---|---|---|---|",
    ]
    for exp, outcome in rows:
        verdict = "yes" if outcome.holds else "NO"
        lines.append(f"| [{exp.name}](figures/{exp.name}.png) | {exp.figure} | {exp.claim} | {outcome.measured} | {verdict} |")
    lines += [
        "",
        "Not yet reproduced: Ch. 2 (estimators), Ch. 3 (filters), baselines and sweeps.",
    ]
    path = out / "results.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reproduce_thesis.sh", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shortened variants checking the same claims")
    parser.add_argument("--out", default=str(ROOT / "docs"), help="where results.md and figures/ go")
    parser.add_argument("--only", nargs="+", help="only these experiments")
    opts = parser.parse_args(argv)
    out = Path(opts.out)
    rows = run_experiments(out, opts.quick, opts.only)
    report = write_report(rows, out, opts.quick)
    failed = [exp.name for exp, outcome in rows if not outcome.holds]
    for exp, outcome in rows:
        print(f"  {'ok  ' if outcome.holds else 'FAIL'} {exp.name}: {outcome.measured}")
    print(f"wrote {report}" + (f"; claims not holding: {failed}" if failed else "; every claim holds"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
