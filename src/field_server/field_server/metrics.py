"""Run summaries from trajectories (the keys of summary.json).

Both the batch simulator and the ROS runtime write these keys; a key that
does not apply to a run is None (null in JSON). Definitions:
- distances to the source and level errors use the horizontal position;
- formation_rms_error: RMS over agents and the last 10 s of
  ||(r_i - centroid) - (r_Fi - mean r_F)|| [m] (3-D for quadrotors);
- level_error_*: |psi(centroid) - psi_ref| over the second half of every
  level-curve phase (after convergence) [field units];
- min_interagent_distance / min_obstacle_clearance: over t > 0 [m].

Memory stays O(steps x N) for the trajectories plus O(N) per step: the
closest pair is found step by step with a KD-tree, never by forming every
pairwise distance of every step at once.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from field_server.fields import ScalarField
from swarm_agent.core.scenario import Scenario

SUMMARY_KEYS = (
    "scenario",
    "n_agents",
    "model",
    "mode",
    "duration_s",
    "control_period_s",
    "final_centroid",
    "source_position",
    "final_distance_to_source",
    "time_to_within_2m_s",
    "formation_rms_error",
    "mean_speed_last_10s",
    "level_error_mean",
    "level_error_max",
    "min_interagent_distance",
    "min_obstacle_clearance",
    "steps",
    "wall_time_s",
    "realtime_factor",
)

LAST_WINDOW_S = 10.0
WITHIN_M = 2.0


def source_track(field: ScalarField, time: np.ndarray) -> np.ndarray:
    """Source position at every time (K+1, 2)."""
    return np.array([field.source_position(t) for t in time])


def level_errors(scenario: Scenario, field: ScalarField, time: np.ndarray, centroid: np.ndarray) -> np.ndarray | None:
    """|psi(centroid) - psi_ref| at the samples after convergence, or None without level tracking."""
    phases = scenario.mission.mode.phases
    errors = []
    for k, phase in enumerate(phases):
        if phase.psi_ref is None:  # not a level-curve phase
            continue
        end = phases[k + 1].start_s if k + 1 < len(phases) else scenario.world.duration_s
        window = (time >= phase.start_s + 0.5 * (end - phase.start_s)) & (time <= end)
        for t, c in zip(time[window], centroid[window], strict=True):
            errors.append(abs(float(field.value(c, t)) - phase.psi_ref))
    return np.array(errors) if errors else None


def min_interagent_distance(positions: np.ndarray) -> float:
    """The smallest distance between two agents over all steps of (K, N, D) positions.

    Per step, each agent's nearest other agent from a KD-tree (O(N log N)); agents at
    the same point give 0."""
    return min(float(cKDTree(p).query(p, k=2)[0][:, 1].min()) for p in positions)


def min_obstacle_clearance(positions: np.ndarray, obstacles) -> float:
    """The smallest distance from an agent to an obstacle's edge over (K, N, D) positions, step by step."""
    centres = np.array([o.center for o in obstacles])
    radii = np.array([o.radius for o in obstacles])
    return min(float((np.linalg.norm(p[:, None, : centres.shape[1]] - centres, axis=-1) - radii).min()) for p in positions)


def summarise(
    scenario: Scenario, time: np.ndarray, positions: np.ndarray, velocities: np.ndarray, wall_time_s: float
) -> dict[str, Any]:
    """The summary.json dictionary of a run from its true trajectories."""
    field = ScalarField(scenario.world.field)
    centroid = positions.mean(axis=1)
    planar = centroid[:, :2]  # the field lives in the horizontal plane (quadrotors also have an altitude)
    sources = source_track(field, time)
    dist = np.linalg.norm(planar - sources, axis=-1)
    within = np.flatnonzero(dist <= WITHIN_M)
    last = time >= time[-1] - LAST_WINDOW_S
    offsets = np.array(scenario.mission.offsets)
    shape_err = (positions - centroid[:, None]) - (offsets - offsets.mean(axis=0))
    formation_rms = float(np.sqrt(np.mean(np.sum(shape_err[last] ** 2, axis=-1))))
    speed = float(np.linalg.norm(velocities[last], axis=-1).mean())
    levels = level_errors(scenario, field, time, planar)
    after_start = positions[1:]
    clearance = min_obstacle_clearance(after_start, scenario.mission.obstacles) if scenario.mission.obstacles else None
    n = scenario.n_agents
    duration = float(time[-1])
    return {
        "scenario": scenario.name,
        "n_agents": n,
        "model": scenario.mission.model.name,
        "mode": scenario.mission.mode.kind,
        "duration_s": duration,
        "control_period_s": scenario.mission.control_period_s,
        "final_centroid": centroid[-1].tolist(),
        "source_position": sources[-1].tolist() if field.has_source else None,
        "final_distance_to_source": float(dist[-1]) if field.has_source else None,
        "time_to_within_2m_s": float(time[within[0]]) if len(within) else None,
        "formation_rms_error": formation_rms,
        "mean_speed_last_10s": speed,
        "level_error_mean": float(levels.mean()) if levels is not None else None,
        "level_error_max": float(levels.max()) if levels is not None else None,
        "min_interagent_distance": min_interagent_distance(after_start),
        "min_obstacle_clearance": clearance,
        "steps": scenario.steps,
        "wall_time_s": wall_time_s,
        "realtime_factor": duration / wall_time_s if wall_time_s > 0 else None,
    }


def summary_table(summary: dict[str, Any]) -> str:
    """The summary as an aligned two-column table (floats to 4 significant digits)."""
    width = max(len(k) for k in summary)
    lines = []
    for key, value in summary.items():
        if isinstance(value, float):
            value = f"{value:.4g}"
        elif isinstance(value, list):
            value = "[" + ", ".join(f"{v:.3f}" for v in value) + "]"
        lines.append(f"  {key:<{width}}  {value}")
    return "\n".join(lines)
