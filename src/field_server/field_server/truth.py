"""The ground truth of a run: agent dynamics, field, sensor noise, disturbances.

``TruthSimulator`` is what both the batch simulator and the simulator node
own. Per control step: ``measure()`` (applies due disturbances, then draws
the noise: positions (N, p), concentrations (N,), velocities (N, p), in that
order, from one generator seeded by the scenario; p = 3 for quadrotors, else
2), ``nearby_agents()`` (the proximity sensor), then ``advance(commands)``
under a zero-order hold. Quadrotors (core.quadrotor.hover_model) also carry
their attitude, measured without noise; the field is read at (x, y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from field_server.fields import ScalarField
from swarm_agent.core import dynamics, quadrotor
from swarm_agent.core.scenario import FIELD_DIMENSION, Scenario, position_dimension

ATTITUDE_LIMIT_RAD = np.pi - 1e-3  # a quadrotor's odometry represents rotations below 180 degrees


class ModelRangeError(ValueError):
    """The true state left the range the run can represent (a quadrotor rotated by 180 degrees)."""


@dataclass(frozen=True)
class Measurements:
    """What the agents' sensors report at one step (rows are agents)."""

    step: int
    time: float  # [s]
    positions: np.ndarray  # (N, p) [m]
    velocities: np.ndarray  # (N, p) world frame [m/s]
    concentrations: np.ndarray  # (N,)
    headings: np.ndarray  # (N,) [rad] (unicycles; measured without noise)
    attitudes: np.ndarray  # (N, 6) quadrotors: [roll, roll', pitch, pitch', yaw, yaw'] (no noise); (N, 0) otherwise


class TruthSimulator:
    """True states of all agents; advance one control period at a time."""

    def __init__(self, scenario: Scenario):
        s = self.scenario = scenario
        self.n = s.n_agents
        self.period = s.control_period_s
        self.field = ScalarField(s.field)
        self._rng = np.random.default_rng(s.seed)
        self._sd_pos = np.sqrt(np.array(s.noise.position_variance))[:, None]
        self._sd_psi = np.sqrt(np.array(s.noise.concentration_variance))
        self._sd_vel = np.sqrt(np.array(s.noise.velocity_variance))[:, None]
        self.step = 0
        self.dimension = position_dimension(s.model)
        self.positions = np.array(s.initial_positions, dtype=float)
        second_order = s.model in ("double_integrator", "quadrotor")
        self.velocities = np.array(s.initial_velocities, dtype=float) if second_order else np.zeros((self.n, 2))
        self.headings = np.deg2rad(np.array(s.initial_headings_deg)) if s.model == "unicycle" else np.zeros(self.n)
        self.attitudes = np.zeros((self.n, 6 if s.model == "quadrotor" else 0))  # start level, at rest
        if s.model == "quadrotor":
            m = quadrotor.hover_model()
            self._a_d, self._b_d = dynamics.zero_order_hold(m.a, m.b, self.period)
        else:
            model = dynamics.double_integrator(2) if s.model == "double_integrator" else dynamics.single_integrator(2)
            self._a_d, self._b_d = dynamics.zero_order_hold(model.a, model.b, self.period)
        self._pending = sorted(s.disturbances, key=lambda d: d.time_s)

    @property
    def time(self) -> float:
        return self.step * self.period

    @property
    def done(self) -> bool:
        return self.step >= self.scenario.steps

    def measure(self) -> Measurements:
        """Apply the disturbances due now, then take this step's noisy measurements."""
        t = self.time
        while self._pending and self._pending[0].time_s <= t + 1e-9:
            d = self._pending.pop(0)
            self.positions[[a - 1 for a in d.agents]] += np.array(d.displacement)
        n, p = self.n, self.dimension
        psi = self.true_concentrations()
        return Measurements(
            step=self.step,
            time=t,
            positions=self.positions + self._sd_pos * self._rng.standard_normal((n, p)),
            concentrations=psi + self._sd_psi * self._rng.standard_normal(n),
            velocities=self.velocities + self._sd_vel * self._rng.standard_normal((n, p)),
            headings=self.headings.copy(),
            attitudes=self.attitudes.copy(),
        )

    def true_concentrations(self) -> np.ndarray:
        return self.field.value(self.positions[:, :FIELD_DIMENSION], self.time)

    def nearby_agents(self) -> list[np.ndarray]:
        """Per agent, offsets r_i - r_j (true) of the other agents within the detection radius."""
        radius = self.scenario.controller.detection_radius
        out = []
        for i in range(self.n):
            offsets = self.positions[i] - np.delete(self.positions, i, axis=0)
            out.append(offsets[np.linalg.norm(offsets, axis=-1) < radius])
        return out

    def advance(self, commands: np.ndarray) -> None:
        """Hold ``commands`` for one period: (N, 2) accelerations, velocities or (v, w); (N, 4) quadrotor inputs."""
        if self.scenario.model == "quadrotor":
            state = quadrotor.state_vector(self.positions, self.velocities, self.attitudes)
            state = dynamics.linear_step(self._a_d, self._b_d, state, commands)
            self.positions, self.velocities, self.attitudes = state[:, 0:6:2], state[:, 1:6:2], state[:, 6:]
            rotation = np.linalg.norm(self.attitudes[:, 0::2], axis=1)
            if rotation.max() >= ATTITUDE_LIMIT_RAD:
                i = int(np.argmax(rotation))
                raise ModelRangeError(
                    f"agent {i + 1} has rotated by {np.degrees(rotation[i]):.0f} degrees at t = {self.time + self.period:.2f} s: "
                    "the hover linearisation is meaningless there and odometry cannot represent it (docs/quadrotor.md)"
                )
        elif self.scenario.model == "unicycle":
            v, w = commands[:, 0], commands[:, 1]
            pose = dynamics.unicycle_step(np.column_stack([self.positions, self.headings]), v, w, self.period)
            self.positions, self.headings = pose[:, :2], pose[:, 2]
            self.velocities = np.column_stack([v * np.cos(self.headings), v * np.sin(self.headings)])
        elif self.scenario.model == "single_integrator":
            self.positions = dynamics.linear_step(self._a_d, self._b_d, self.positions, commands)
            self.velocities = np.array(commands, dtype=float)
        else:
            state = dynamics.linear_step(self._a_d, self._b_d, np.hstack([self.positions, self.velocities]), commands)
            self.positions, self.velocities = state[:, :2], state[:, 2:]
        self.step += 1
