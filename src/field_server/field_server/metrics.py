"""Run summaries from trajectories (the keys of summary.json).

Both the batch simulator and the ROS runtime write these keys; a key that
does not apply to a run is None (null in JSON). Definitions:
- distances to the source and level errors use the horizontal position;
- formation_rms_error: RMS over agents and the last 10 s of
  ||(r_i - centroid) - (r_Fi - mean r_F)|| [m] (3-D for quadrotors); with the
  adaptive scale, against the offsets at the best-fitting scale; None for a
  free formation;
- level_error_*: |psi(centroid) - psi_ref| over the second half of every
  level-curve phase (after convergence) [field units];
- min_interagent_distance / min_obstacle_clearance: over t > 0 [m].

Memory stays O(steps x N) for the trajectories plus O(N) per step: the
closest pair is found step by step with a KD-tree, never by forming every
pairwise distance of every step at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from field_server.fields import ScalarField
from swarm_agent.core.scenario import Mission, Obstacle, Scenario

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


def formation_errors(positions: np.ndarray, offsets: np.ndarray, max_scale: float = 1.0) -> np.ndarray:
    """Per agent ||(r_i - centroid) - s (r_Fi - mean r_F)|| of positions (..., N, p); shape (..., N).

    s = 1, or, for a formation with the adaptive scale (docs/beyond.md), the least-squares fit of the scale
    at each time, within [1, max_scale]: the shape error at the scale the swarm flies."""
    centroid = positions.mean(axis=-2, keepdims=True)
    shape, centred = positions - centroid, offsets - offsets.mean(axis=0)
    scale = np.ones(positions.shape[:-2] + (1, 1))
    if max_scale > 1.0:
        fitted = np.einsum("...np,np->...", shape, centred) / max(float(np.sum(centred**2)), 1e-300)
        scale = np.clip(fitted, 1.0, max_scale)[..., None, None]
    return np.linalg.norm(shape - scale * centred, axis=-1)


def formation_rms_error(mission: Mission, positions: np.ndarray) -> float | None:
    """RMS of ``formation_errors`` over agents (and times) of positions (..., N, p); None for a free formation
    (it has no shape to keep)."""
    if mission.free_spacing is not None:
        return None
    fs = mission.formation_scale
    errors = formation_errors(positions, np.array(mission.offsets), fs.max_scale if fs.enabled else 1.0)
    return float(np.sqrt(np.mean(errors**2)))


def swarm_metrics(scenario: Scenario, field: ScalarField, t: float, positions: np.ndarray) -> tuple[float, float, float]:
    """(distance to source, formation RMS error, level error) of the true positions (N, p) at time t; NaN
    where one does not apply (no source; no level-curve phase on). What the simulator publishes for plots."""
    centroid = positions.mean(axis=0)[:2]
    distance = float(np.linalg.norm(centroid - field.source_position(t))) if field.has_source else np.nan
    formation = formation_rms_error(scenario.mission, positions)
    psi_ref = scenario.mission.mode.phase_at(t).psi_ref
    level = abs(float(field.value(centroid, t)) - psi_ref) if psi_ref is not None else np.nan
    return distance, np.nan if formation is None else formation, level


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


def min_obstacle_clearance(positions: np.ndarray, obstacles: Sequence[Obstacle]) -> float:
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
    formation_rms = formation_rms_error(scenario.mission, positions[last])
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


def survivor_summary(scenario: Scenario, time: np.ndarray, positions: np.ndarray, survivors: list[int]) -> dict[str, Any]:
    """The survivors' figures of a run that lost agents: their centroid's final distance to the source and their
    formation RMS error over the last LAST_WINDOW_S (against their own offsets), ids 1-based."""
    rows = [i - 1 for i in survivors]
    if not rows:
        return {"survivors": [], "survivors_final_distance_to_source": None, "survivors_formation_rms_error": None}
    field = ScalarField(scenario.world.field)
    pos = positions[:, rows]
    centroid = pos.mean(axis=1)
    offsets = np.array(scenario.mission.offsets)[rows]
    last = time >= time[-1] - LAST_WINDOW_S
    shape_err = (pos - centroid[:, None]) - (offsets - offsets.mean(axis=0))
    distance = float(np.linalg.norm(centroid[-1, :2] - field.source_position(float(time[-1])))) if field.has_source else None
    return {
        "survivors": survivors,
        "survivors_final_distance_to_source": distance,
        "survivors_formation_rms_error": float(np.sqrt(np.mean(np.sum(shape_err[last] ** 2, axis=-1)))),
    }


def summary_table(summary: dict[str, Any]) -> str:
    """The summary as an aligned two-column table (floats to 4 significant digits)."""
    width = max(len(k) for k in summary)
    lines = []
    for key, value in summary.items():
        if isinstance(value, float):
            value = f"{value:.4g}"
        elif isinstance(value, list):
            value = "[" + ", ".join(f"{v:.3f}" if isinstance(v, float) else str(v) for v in value) + "]"
        lines.append(f"  {key:<{width}}  {value}")
    return "\n".join(lines)


# -- measurements of the thesis reproduction (swarm_runtime.reproduction) ---------------------------

TRAVEL_AFTER_S = 10.0  # the travel speed is the centroid's median speed after this, farther than TRAVEL_FAR_M
TRAVEL_FAR_M = 5.0
# Disturbance recovery: formation and level errors back below these (or their pre-disturbance range), for this long.
RECOVERED_LEVEL, RECOVERED_SHAPE_M, RECOVERY_HOLD_S = 0.02, 0.1, 10.0


def travel_speed(field: ScalarField, time: np.ndarray, positions: np.ndarray) -> float:
    """The centroid's median speed while it travels: after TRAVEL_AFTER_S, farther than TRAVEL_FAR_M from the source."""
    centroid = positions.mean(axis=1)[:, :2]
    speed = np.linalg.norm(np.diff(centroid, axis=0), axis=1) / np.diff(time)
    far = np.linalg.norm(centroid - source_track(field, time), axis=1)[1:] > TRAVEL_FAR_M
    travelling = speed[far & (time[1:] > TRAVEL_AFTER_S)]
    return float(np.median(travelling)) if len(travelling) else float("nan")


def recovery_time(scenario: Scenario, time: np.ndarray, positions: np.ndarray) -> float:
    """Seconds from the first disturbance until formation and level are back within what they were before.

    Back means: the formation's RMS shape error and the centroid's level error
    below the largest values of the RECOVERY_HOLD_S before the disturbance
    (at least RECOVERED_SHAPE_M / RECOVERED_LEVEL), and staying there for
    RECOVERY_HOLD_S. NaN without a window before the disturbance, inf if never.
    """
    field, t_d = ScalarField(scenario.world.field), min(d.time_s for d in scenario.world.disturbances)
    centroid = positions.mean(axis=1)[:, :2]
    ref = np.array([np.nan if (p := scenario.mission.mode.phase_at(t).psi_ref) is None else p for t in time])
    level = np.abs(np.array([field.value(c, t) for c, t in zip(centroid, time, strict=True)]) - ref)
    offsets = np.array(scenario.mission.offsets)
    shape = (positions - positions.mean(axis=1, keepdims=True)) - (offsets - offsets.mean(axis=0))
    shape_rms = np.sqrt(np.mean(np.sum(shape**2, axis=-1), axis=1))
    before = (time >= t_d - RECOVERY_HOLD_S) & (time < t_d)
    if not before.any():
        return float("nan")
    ok = (level <= max(RECOVERED_LEVEL, float(np.nanmax(level[before])))) & (
        shape_rms <= max(RECOVERED_SHAPE_M, float(shape_rms[before].max()))
    )
    hold = int(round(RECOVERY_HOLD_S / scenario.mission.control_period_s))
    for k in np.flatnonzero(time >= t_d):
        if k + hold <= len(ok) and ok[k : k + hold].all():
            return float(time[k] - t_d)
    return float("inf")


def gradient_errors(
    field: ScalarField, time: np.ndarray, positions: np.ndarray, steps: np.ndarray, gradients: np.ndarray
) -> dict:
    """Ch. 2: the agents' shared estimates against the true gradient at the true positions, agent 1 and all agents.

    ``steps`` (K,) and ``gradients`` (K, N, 2) as shared on the consensus
    topics, where the state of step k carries the estimate made at step k - 1.
    """
    made_at = steps[1:] - 1
    est = gradients[1:]
    true = np.array([field.gradient(positions[k, :, :2], time[k]) for k in made_at])
    err = np.linalg.norm(est - true, axis=-1)
    cos = np.einsum("kia,kia->ki", est, true) / np.maximum(np.linalg.norm(est, axis=-1) * np.linalg.norm(true, axis=-1), 1e-300)
    angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return {
        "rms_agent_1": float(np.sqrt(np.mean(err[:, 0] ** 2))),
        "rms_all": float(np.sqrt(np.mean(err**2))),
        "direction_deg_agent_1": float(angle[:, 0].mean()),
        "direction_deg_all": float(angle.mean()),
        "peak_gradient": float(np.linalg.norm(true, axis=-1).max()),
    }


def fusion_errors(field: ScalarField, time: np.ndarray, states: np.ndarray, transient_s: float, converged_within: float) -> dict:
    """Ch. 3: filter states x_i[k] (K, N) at ``time`` (K,) against the true uniform signal r(t_k).

    The RMS error after ``transient_s``, and when the mean |x_i - r| first fell below ``converged_within``.
    """
    truth = np.array([field.signal_value(tk) for tk in time])
    err = states - truth[:, None]
    converged = np.flatnonzero(np.abs(err).mean(axis=1) < converged_within)
    return {
        "rms_after_transient": float(np.sqrt(np.mean(err[time >= transient_s] ** 2))),
        "convergence_s": float(time[converged[0]]) if len(converged) else float("inf"),
    }
