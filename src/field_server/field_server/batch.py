"""The batch simulator: a whole scenario in one process, vectorised over agents.

It runs exactly what the ROS agents and simulator node run, per control
step k (t = k T):

1. apply disturbances due at t; measure: position, velocity and
   concentration plus white noise (drawn in this order from one seeded
   generator, so a seed fixes the run) (field_server.truth);
2. the one step of core.step, on the whole swarm (every row owned): the
   gradient from the consensus-filter states of step k, the filters to
   k + 1, the adaptive scale and the command of the active control law;
   an agent node runs the same step on its star;
3. the dynamics advance one period under a zero-order hold.

It is the reference the distributed ROS run must reproduce.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from field_server.trajectories import Trajectories, tilts
from field_server.truth import TruthSimulator
from swarm_agent.core import consensus, gradient
from swarm_agent.core.errors import RankDeficientNeighbourhoodError
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.plume_search import PlumeShared
from swarm_agent.core.scenario import FIELD_DIMENSION, Scenario
from swarm_agent.core.step import GradientOverride, OwnReadings, OwnState, StackInputs, StepInputs, advance
from swarm_agent.core.swarm_command import CommandBook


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
    s, m = scenario, scenario.mission
    started = time.perf_counter()
    n, steps, period, flt = s.n_agents, s.steps, m.control_period_s, m.filters
    graph = SwarmGraph.from_adjacency(m.adjacency())
    offsets = np.array(m.offsets, dtype=float)
    centred_offsets = offsets - offsets.mean(axis=0)
    truth = TruthSimulator(s)
    dim = truth.dimension
    filt_pos, filt_psi = consensus.initial_states(flt, np.arange(n), dim)
    model = m.model
    state = OwnState.initial(m, n)
    unit_scales = np.ones(n)  # without the adaptive scale
    plume = PlumeShared.none(n) if m.plume_search is not None else None  # the plume search's memory
    commands = CommandBook(m)  # the scenario's schedule, heard by every agent before it switches
    for command in s.world.commands:
        commands.add(command)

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
        if k == 0 and consensus.starts_at_first_measurement(flt):
            filt_pos, filt_psi = meas.positions.copy(), meas.concentrations.copy()
        scales = state.scale.scale if state.scale is not None else unit_scales
        hops = state.hopping.hops if state.hopping is not None else None  # basin hopping's shared h_i
        stack = StackInputs(
            meas.positions, filt_pos, meas.concentrations, filt_psi, meas.velocities, scales, offsets, plume, hops=hops
        )
        nearby = truth.nearby_agents() if m.senses_nearby_agents else []
        readings = OwnReadings(meas.headings, meas.attitudes, nearby, meas.winds)
        override = _override(gradient_source, truth)
        out = advance(m, state, StepInputs(graph, stack, readings, t, k, centred_offsets, commands.flying(t), override))
        filt_pos, filt_psi, state, plume = out.position_states, out.concentration_states, out.state, out.plume
        truth.advance(out.commands)
        if row is not None:
            out_grad[row], out_status[row], out_cmd[row] = out.gradients, out.status, out.commands
            out_est_psi[row], out_scale[row] = out.concentration_estimates, scales

    out_pos[rows], out_vel[rows], out_head[rows] = truth.positions, truth.velocities, truth.headings
    out_tilt[rows] = tilts(truth.attitudes)
    truth.close()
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


def _override(gradient_source: str, truth: TruthSimulator) -> GradientOverride | None:
    """The baselines' gradient in place of the agents' estimates (``run_batch``'s ``gradient_source``)."""
    if gradient_source == "true":
        return lambda positions, values: truth.true_gradients()
    if gradient_source == "centralised":
        return _centralised
    return None


def _centralised(positions: np.ndarray, values: np.ndarray) -> np.ndarray:
    """One least-squares gradient from all agents' estimates, given to all (``gradient.centralised_gradient``)."""
    try:
        return np.tile(gradient.centralised_gradient(positions, values), (len(positions), 1))
    except RankDeficientNeighbourhoodError:  # e.g. filter states still all at zero: no gradient yet
        return np.zeros((len(positions), FIELD_DIMENSION))
