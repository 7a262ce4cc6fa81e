"""What a finished run leaves: summary.json, trajectories.npz and the figures, all from the bag, and the summary
the launcher prints."""

from __future__ import annotations

import json
import os
from pathlib import Path

from swarm_agent.core.scenario import Scenario
from swarm_runtime.supervisor import RunError

# A real-time run's timing in its summary.json: the measurement-to-command latency the simulator saw, the fraction
# of (agent, measurement) pairs no command answered, and simulated over wall time.
# behind_s: the seconds its factor over 5 s was below 0.9 (field_server.realtime_pace), and the lowest such factor.
REALTIME_KEYS = (
    "latency_p50_ms",
    "latency_p99_ms",
    "latency_samples",
    "missed_fraction",
    "realtime_factor",
    "behind_s",
    "realtime_factor_min_5s",
)


def write_results(
    scenario: Scenario,
    out: Path,
    final: dict,
    figures: bool = True,
    faults: dict | None = None,
    realtime: bool = False,
) -> dict:
    """summary.json, trajectories.npz (the true states per step) and the figures, from the bag alone.

    ``faults`` (real-time runs and runs with --fault): {"faults": [...], "agents_lost": [...]}, added to
    the summary with the survivors' figures (field_server.metrics.survivor_summary). A lockstep bag must hold
    every step; a ``realtime`` one may miss steps whose ground truth the recorder did not keep up with (a swarm
    larger than the machine: 100 agents at 20 Hz on 2 cores), and the summary then says how many it holds."""
    from field_server.metrics import summarise, survivor_summary
    from swarm_runtime.bag_reader import ground_truth

    traj = ground_truth(out / "run.mcap", scenario.mission)
    expected = scenario.steps + 1
    if len(traj.time) != expected and not (realtime and len(traj.time) > 1):
        raise RunError(f"the bag holds {len(traj.time)} ground-truth steps, expected {expected}")
    summary = summarise(scenario, traj.time, traj.positions, traj.velocities, float(final.get("wall_time_s") or 0.0))
    if len(traj.time) != expected:
        summary |= {"steps_recorded": len(traj.time) - 1, "recorder_behind": True}
    if faults is not None:
        lost_at_end = {a["id"] for a in faults["agents_lost"]} - {a["id"] for a in faults["agents_rejoined"]}
        survivors = [i for i in range(1, scenario.n_agents + 1) if i not in lost_at_end]
        summary |= faults | survivor_summary(scenario, traj.time, traj.positions, survivors)
    if "missed_fraction" in final:  # a real-time run is judged by its timing too (the simulator's final record)
        summary |= {key: final.get(key) for key in REALTIME_KEYS}
    summary["cpus"] = len(os.sched_getaffinity(0))  # the cores the run's processes could use (taskset, cgroups)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    traj.save(out / "trajectories.npz")
    if figures:
        from field_server.plotting import plot_figures

        plot_figures(scenario, traj, out / "trajectories.png", out / "states.png")
    return summary


def write_interrupted_summary(scenario: Scenario, out: Path, final: dict) -> dict:
    """summary.json of a run stopped before its end (Ctrl-C, SIGTERM): ``interrupted: true``, the steps the bag holds
    and, if it holds any, the figures of what ran (and trajectories.npz); no figures. Never raises for a bag that
    could not be read: the summary then says why."""
    from field_server.metrics import summarise
    from swarm_runtime.bag_reader import ground_truth

    summary: dict = {"scenario": scenario.name, "interrupted": True, "steps_planned": scenario.steps, "steps_recorded": 0}
    try:
        traj = ground_truth(out / "run.mcap", scenario.mission)
    except Exception as exc:  # a bag the recorder could not finish: what the user can still read is the reason
        summary["bag_problem"] = f"{type(exc).__name__}: {exc}"
        traj = None
    if traj is not None and len(traj.time) > 1:  # (the metrics need a step after the start)
        try:
            wall = float(final.get("wall_time_s") or 0.0)
            summary |= summarise(scenario, traj.time, traj.positions, traj.velocities, wall)
        except (ValueError, IndexError) as exc:
            summary["summary_problem"] = f"{type(exc).__name__}: {exc}"
        summary |= {"interrupted": True, "steps_planned": scenario.steps, "steps_recorded": len(traj.time) - 1}
        traj.save(out / "trajectories.npz")
    if "missed_fraction" in final:
        summary |= {key: final.get(key) for key in REALTIME_KEYS}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def print_summary(scenario: Scenario, out: Path, summary: dict, final: dict, seconds: float, figures: bool) -> None:
    from field_server.metrics import summary_table

    print(f"\n{scenario.name}: {scenario.steps} steps in {seconds:.1f} s (start-up included)")
    print(summary_table(summary))
    if "latency_p50_ms" in final:
        print(
            f"  measurement-to-command latency: p50 {final['latency_p50_ms']:.2f} ms, p99 {final['latency_p99_ms']:.2f} ms "
            f"({final['latency_samples']} commands)"
        )
    if summary.get("recorder_behind"):
        print(
            f"  the bag holds the ground truth of {summary['steps_recorded']} of {scenario.steps} steps: the recorder fell "
            "behind the run (more messages than this machine records in real time); the figures are of those steps"
        )
    if summary.get("behind_s"):
        print(
            f"  real time: BEHIND the wall clock (below 0.9 over 5 s) for {summary['behind_s']:.1f} s, lowest "
            f"{summary['realtime_factor_min_5s']:.2f}x: the agents acted on older measurements (a slower machine or more "
            "load than this swarm needs; docs/design.md)"
        )
    written = "" if not figures else ", trajectories.png, states.png"
    print(f"wrote {out}/run.mcap, metadata.yaml, summary.json, trajectories.npz{written}")
