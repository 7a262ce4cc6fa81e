"""The batch simulator: a whole scenario in one process, vectorised over agents.

It runs exactly the core functions the ROS agents and simulator node run,
in the same order per control step k (t = k T):

1. apply disturbances due at t; measure: position, velocity and
   concentration plus white noise (drawn in this order from one seeded
   generator, so a seed fixes the run);
2. the gradient comes from the consensus-filter states of step k (or the raw
   measurements when filters are off); the filters then step to k + 1 with
   the inputs of step k (an agent only has its neighbours' data of step k);
3. the control law of the active phase, with formation and damping terms
   from the measured positions and velocities (quadrotors: the LQR loop and
   the formation controller K_FT of eq. (5.2)/(7.17) with its state);
4. the dynamics advance one period under a zero-order hold.

It is the reference the distributed ROS run must reproduce.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from field_server.trajectories import Trajectories, tilts
from field_server.truth import TruthSimulator
from swarm_agent.core import consensus, control, flocking, formation_scale, gradient
from swarm_agent.core.errors import RankDeficientNeighbourhoodError
from swarm_agent.core.formation_scale import ScaleState
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.models import ControlStep, Sensing
from swarm_agent.core.scenario import FIELD_DIMENSION, Scenario


@dataclass(frozen=True)
class BatchResult:
    """Trajectories of a run; arrays indexed [recorded step, agent, axis].

    Every ``record_every``-th step is recorded (all of them by default) and the final state always: the
    states have one row per recorded step plus the final one; the per-step series (gradients, commands, ...)
    one row per recorded step before the end.
    """

    time: np.ndarray  # (R+1,) [s]
    positions: np.ndarray  # (K+1, N, p) true positions [m] (p = 3 for quadrotors, else 2)
    velocities: np.ndarray  # (K+1, N, p) true velocities [m/s]
    headings: np.ndarray  # (K+1, N) unicycle heading [rad], zeros otherwise
    tilts: np.ndarray  # (K+1, N) quadrotors: |(roll, pitch)| [rad], zeros otherwise
    gradients: np.ndarray  # (K, N, 2) estimated gradient used at each step
    gradient_status: np.ndarray  # (K, N) gradient.GradientStatus codes
    commands: np.ndarray  # (K, N, m) commands (m = 2; unicycle: v, w; quadrotor: m = 4 inputs)
    concentrations: np.ndarray  # (K, N) true field value at each agent
    concentration_estimates: np.ndarray  # (K, N) what the gradient used: filter states phi_i[k] (raw without filters)
    formation_scales: np.ndarray  # (K, N) s_i[k] of the adaptive scale (eq. (B.5)), ones without it
    wall_time_s: float

    def trajectories(self) -> Trajectories:
        """The true states in the layout a ROS run's bag gives (trajectories.npz)."""
        return Trajectories(self.time, self.positions, self.velocities, self.headings, self.tilts)

    def save_estimates(self, path: Path) -> None:
        """What only the batch run records: gradients, their status, commands, concentrations (estimates.npz)."""
        np.savez_compressed(
            path,
            time=self.time,
            gradients=self.gradients,
            gradient_status=self.gradient_status,
            commands=self.commands,
            concentrations=self.concentrations,
            concentration_estimates=self.concentration_estimates,
            formation_scales=self.formation_scales,
        )


GRADIENT_SOURCES = ("distributed", "true", "centralised")


def run_batch(scenario: Scenario, gradient_source: str = "distributed", record_every: int = 1) -> BatchResult:
    """Simulate ``scenario`` from t = 0 to its duration; deterministic for its seed.

    ``record_every`` K keeps steps 0, K, 2K, ... and the final state (memory O(steps / K x N)); the run
    itself is the same for every K.

    ``gradient_source`` swaps the agents' estimate for a baseline the ROS
    agents cannot run: "true" (the field's gradient at each agent's true
    position, the ideal limit) or "centralised" (one least-squares gradient
    from all agents' data, ``gradient.centralised_gradient``, given to all).
    """
    if gradient_source not in GRADIENT_SOURCES:
        raise ValueError(f"gradient_source {gradient_source!r}: choose one of {', '.join(GRADIENT_SOURCES)}")
    s = scenario
    started = time.perf_counter()
    n, steps, period = s.n_agents, s.steps, s.mission.control_period_s
    c, est, flt = s.mission.controller, s.mission.estimator, s.mission.filters
    graph = SwarmGraph.from_adjacency(s.mission.adjacency())
    offsets = np.array(s.mission.offsets)
    truth = TruthSimulator(s)
    dim = truth.dimension
    filt_pos = np.zeros((n, dim))
    filt_psi = np.array(flt.initial_concentration) if flt.initial_concentration is not None else np.zeros(n)
    model = s.mission.model
    control_state = model.initial_control_state(n, c, period)
    adaptive = s.mission.formation_scale
    scale_state = ScaleState.initial(n, dim) if adaptive.enabled else None

    if record_every < 1:
        raise ValueError(f"record_every {record_every}: record at least every step (1) or every K-th (K > 1)")
    recorded = np.arange(0, steps, record_every)  # the steps whose states and series are kept
    rows = len(recorded)
    times = np.append(recorded, steps) * period
    out_pos, out_vel, out_head = np.zeros((rows + 1, n, dim)), np.zeros((rows + 1, n, dim)), np.zeros((rows + 1, n))
    out_tilt = np.zeros((rows + 1, n))
    out_grad, out_status = np.zeros((rows, n, 2)), np.zeros((rows, n), dtype=np.int8)
    out_cmd, out_psi = np.zeros((rows, n, model.command_size)), np.zeros((rows, n))
    out_est_psi = np.zeros((rows, n))
    out_scale = np.ones((rows, n))

    for k in range(steps):
        t = k * period
        row = k // record_every if k % record_every == 0 else None
        meas = truth.measure()
        if row is not None:
            out_pos[row], out_vel[row], out_head[row], out_tilt[row] = (
                truth.positions,
                truth.velocities,
                truth.headings,
                tilts(truth.attitudes),
            )
            out_psi[row] = truth.true_concentrations()
        meas_pos, meas_psi, meas_vel = meas.positions, meas.concentrations, meas.velocities

        if flt.enabled:
            if k == 0 and flt.initial_state == "first_measurement":
                filt_pos, filt_psi = meas_pos.copy(), meas_psi.copy()
            est_pos, est_psi = filt_pos, filt_psi
            filt_pos = consensus.filter_step_all(flt.kind, filt_pos, meas_pos, graph, flt.beta_position, period)
            filt_psi = consensus.filter_step_all(flt.kind, filt_psi, meas_psi, graph, flt.beta_concentration, period)
        else:
            est_pos, est_psi = meas_pos, meas_psi
        g, status = gradient.estimate_all(est.method, est.fallback, est_pos[:, :FIELD_DIMENSION], est_psi, graph)
        if gradient_source == "true":
            g = truth.field.gradient(truth.positions[:, :FIELD_DIMENSION], t)
        elif gradient_source == "centralised":
            try:
                g = np.tile(gradient.centralised_gradient(est_pos[:, :FIELD_DIMENSION], est_psi), (n, 1))
            except RankDeficientNeighbourhoodError:  # e.g. filter states still all at zero: no gradient yet
                g = np.zeros((n, FIELD_DIMENSION))
        g_used = control.normalised(g) if est.normalise else g

        phase = s.mission.mode.phase_at(t)
        scale = None  # the adaptive formation scales of step k (docs/beyond.md), when the mission has them
        if s.mission.mode.velocity is not None:  # prescribed motion (Secs. 2.3, 3.3): estimators run, do not steer
            cmd = np.tile(np.array(s.mission.mode.velocity, dtype=float), (n, 1))
        else:
            nearby = truth.nearby_agents() if model.senses_nearby_agents else []
            sensing = Sensing(meas_pos, meas_vel, meas.headings, meas.attitudes, nearby)
            if scale_state is not None:  # eqs. (B.1)-(B.5), the scales of step k steer step k
                scale = scale_state.scale
                agreement = -(graph.laplacian @ scale)
                scale_state = formation_scale.scale_step(
                    scale_state, agreement, meas_vel, est_pos, offsets - offsets.mean(axis=0), k, adaptive, period
                )
            step = ControlStep(
                sensing=sensing,
                neighbourhood=SwarmNeighbourhood(meas_pos, meas_vel, offsets, graph, scale, s.mission.free_spacing),
                gradient=g,
                gradient_used=g_used,
                concentration_estimate=est_psi,
                phase=phase,
                controller=c,
                clockwise=s.mission.mode.clockwise,
                obstacles=s.mission.obstacles,
                period=period,
            )
            cmd, control_state = model.control(step, control_state)
        truth.advance(cmd)
        if row is not None:
            out_grad[row], out_status[row], out_cmd[row], out_est_psi[row] = g, status, cmd, est_psi
            if scale is not None:
                out_scale[row] = scale

    out_pos[rows], out_vel[rows], out_head[rows] = truth.positions, truth.velocities, truth.headings
    out_tilt[rows] = tilts(truth.attitudes)
    return BatchResult(
        times,
        out_pos,
        out_vel,
        out_head,
        out_tilt,
        out_grad,
        out_status,
        out_cmd,
        out_psi,
        out_est_psi,
        out_scale,
        time.perf_counter() - started,
    )


class SwarmNeighbourhood:
    """The graph terms of all agents at once, from the sparse Laplacian (eq. (4.3))."""

    def __init__(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        offsets: np.ndarray,
        graph: SwarmGraph,
        scale: np.ndarray | None,
        free_spacing: float | None,
    ):
        self._positions, self._velocities, self._offsets, self._graph = positions, velocities, offsets, graph
        self._scale, self._free_spacing = scale, free_spacing

    def formation_error(self) -> np.ndarray:
        """Eq. (4.3); with the adaptive scales on the offsets, eq. (B.6); a free formation's springs, (B.7)."""
        if self._free_spacing is not None:
            return flocking.spring_terms_all(self._positions, self._graph, self._free_spacing)
        if self._scale is None:
            return control.formation_errors_all(self._positions, self._offsets, self._graph)
        return formation_scale.scaled_formation_errors_all(self._scale, self._positions, self._offsets, self._graph.laplacian)

    def velocity_disagreement(self) -> np.ndarray:
        return control.velocity_disagreements_all(self._velocities, self._graph)

    def degrees(self) -> np.ndarray:
        return np.maximum(self._graph.degrees, 1)[:, None].astype(float)
