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
   from the measured positions and velocities;
4. the dynamics advance one period under a zero-order hold.

It is the reference the distributed ROS run must reproduce.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from field_server.fields import GaussianField
from swarm_agent.core import consensus, control, dynamics, gradient
from swarm_agent.core.graph import laplacian
from swarm_agent.core.scenario import Scenario


@dataclass(frozen=True)
class BatchResult:
    """Trajectories of a run; arrays indexed [step, agent, axis]."""

    time: np.ndarray  # (K+1,) [s]
    positions: np.ndarray  # (K+1, N, 2) true positions [m]
    velocities: np.ndarray  # (K+1, N, 2) true velocities [m/s]
    headings: np.ndarray  # (K+1, N) unicycle heading [rad], zeros otherwise
    gradients: np.ndarray  # (K, N, 2) estimated gradient used at each step
    gradient_status: np.ndarray  # (K, N) gradient.GradientStatus codes
    commands: np.ndarray  # (K, N, m) commands (m = 2; unicycle: v, w)
    concentrations: np.ndarray  # (K, N) true field value at each agent
    wall_time_s: float


def agent_proximity(positions: np.ndarray, detection_radius: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """What each agent's proximity sensor reports: offsets r_i - r_j and distances of agents within S."""
    out = []
    for i in range(len(positions)):
        offsets = positions[i] - np.delete(positions, i, axis=0)
        dist = np.linalg.norm(offsets, axis=-1)
        near = dist < detection_radius
        out.append((offsets[near], dist[near]))
    return out


def obstacle_proximity(positions: np.ndarray, scenario: Scenario) -> list[tuple[np.ndarray, np.ndarray]]:
    """Offsets to each obstacle's centre and clearances to its surface, within S."""
    if not scenario.obstacles:
        return [(np.zeros((0, 2)), np.zeros(0))] * len(positions)
    centres = np.array([o.center for o in scenario.obstacles])
    radii = np.array([o.radius for o in scenario.obstacles])
    out = []
    for r in positions:
        offsets = r - centres
        clearance = np.linalg.norm(offsets, axis=-1) - radii
        near = clearance < scenario.controller.detection_radius
        out.append((offsets[near], clearance[near]))
    return out


def run_batch(scenario: Scenario) -> BatchResult:
    """Simulate ``scenario`` from t = 0 to its duration; deterministic for its seed."""
    s = scenario
    started = time.perf_counter()
    n, steps, period = s.n_agents, s.steps, s.control_period_s
    c, est, flt = s.controller, s.estimator, s.filters
    adjacency = s.adjacency()
    lap = laplacian(adjacency)
    offsets = np.array(s.offsets)
    field = GaussianField(s.field)
    rng = np.random.default_rng(s.seed)
    sd_pos = np.sqrt(np.array(s.noise.position_variance))[:, None]
    sd_psi = np.sqrt(np.array(s.noise.concentration_variance))
    sd_vel = np.sqrt(np.array(s.noise.velocity_variance))[:, None]

    pos = np.array(s.initial_positions, dtype=float)
    vel = np.array(s.initial_velocities, dtype=float) if s.model == "double_integrator" else np.zeros((n, 2))
    heading = np.deg2rad(np.array(s.initial_headings_deg)) if s.model == "unicycle" else np.zeros(n)
    if s.model == "double_integrator":
        model = dynamics.double_integrator(2)
    else:
        model = dynamics.single_integrator(2)
    a_d, b_d = dynamics.zero_order_hold(model.a, model.b, period)
    filt_pos, filt_psi = np.zeros((n, 2)), np.zeros(n)
    desired_heading = None
    pending = sorted(s.disturbances, key=lambda d: d.time_s)

    times = np.arange(steps + 1) * period
    out_pos, out_vel, out_head = np.zeros((steps + 1, n, 2)), np.zeros((steps + 1, n, 2)), np.zeros((steps + 1, n))
    out_grad, out_status = np.zeros((steps, n, 2)), np.zeros((steps, n), dtype=int)
    out_cmd, out_psi = np.zeros((steps, n, 2)), np.zeros((steps, n))

    for k in range(steps):
        t = times[k]
        while pending and pending[0].time_s <= t + 1e-9:
            d = pending.pop(0)
            pos[[a - 1 for a in d.agents]] += np.array(d.displacement)
        out_pos[k], out_vel[k], out_head[k] = pos, vel, heading

        psi_true = field.value(pos, t)
        meas_pos = pos + sd_pos * rng.standard_normal((n, 2))
        meas_psi = psi_true + sd_psi * rng.standard_normal(n)
        meas_vel = vel + sd_vel * rng.standard_normal((n, 2))

        if flt.enabled:
            if k == 0 and flt.initial_state == "first_measurement":
                filt_pos, filt_psi = meas_pos.copy(), meas_psi.copy()
            est_pos, est_psi = filt_pos, filt_psi
            filt_pos = consensus.filter_step_all(flt.kind, filt_pos, meas_pos, adjacency, flt.beta_position, period)
            filt_psi = consensus.filter_step_all(flt.kind, filt_psi, meas_psi, adjacency, flt.beta_concentration, period)
        else:
            est_pos, est_psi = meas_pos, meas_psi
        g, status = gradient.estimate_all(est.method, est.fallback, est_pos, est_psi, adjacency)
        g_used = control.normalised(g) if est.normalise else g

        phase = s.mode.phase_at(t)
        e = control.formation_errors_all(meas_pos, offsets, adjacency)
        if s.model == "unicycle":
            push_a = np.array([control.avoidance_push(o, d, c.avoidance_radius, c.detection_radius, c.avoidance_cap)
                               for o, d in agent_proximity(pos, c.detection_radius)])  # fmt: skip
            push_o = np.array([control.avoidance_push(o, d, c.avoidance_radius, c.detection_radius, c.avoidance_cap)
                               for o, d in obstacle_proximity(pos, s)])  # fmt: skip
            direction = control.unicycle_direction(e, g_used, push_a, push_o, c.k_f, phase.k_t, c.k_a, c.k_o)
            if desired_heading is None:
                desired_heading = np.where(np.linalg.norm(direction, axis=-1) > 0,
                                           np.arctan2(direction[:, 1], direction[:, 0]), heading)  # fmt: skip
            v, w, desired_heading = control.unicycle_command(direction, heading, desired_heading, c.k_phi, period)
            cmd = np.stack([v, w], axis=-1)
            new_pose = dynamics.unicycle_step(np.column_stack([pos, heading]), v, w, period)
            pos, heading = new_pose[:, :2], new_pose[:, 2]
            vel = np.column_stack([v * np.cos(heading), v * np.sin(heading)])
        else:
            if s.model == "single_integrator":
                cmd = control.single_integrator_command(e, g_used, c.k_f, phase.k_t)
                pos = dynamics.linear_step(a_d, b_d, pos, cmd)
                vel = cmd
            else:
                dv = lap @ meas_vel
                if phase.psi_ref is None:  # source seeking
                    cmd = control.double_integrator_command(e, dv, meas_vel, g_used, c.k_f, phase.k_t, phase.gamma, c.theta)
                else:
                    cmd = control.level_curve_command(e, dv, meas_vel, g, est_psi, phase.psi_ref, c.k_f, c.k_psi, phase.k_t,
                                                      phase.gamma, c.theta, s.mode.clockwise)  # fmt: skip
                state = dynamics.linear_step(a_d, b_d, np.hstack([pos, vel]), cmd)
                pos, vel = state[:, :2], state[:, 2:]
        out_grad[k], out_status[k], out_cmd[k], out_psi[k] = g, status, cmd, psi_true

    out_pos[steps], out_vel[steps], out_head[steps] = pos, vel, heading
    return BatchResult(times, out_pos, out_vel, out_head, out_grad, out_status, out_cmd, out_psi,
                       time.perf_counter() - started)  # fmt: skip
