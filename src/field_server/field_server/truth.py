"""The ground truth of a run: agent dynamics, field, sensor noise, disturbances.

``TruthSimulator`` is what both the batch simulator and the simulator node
own. Per control step: ``measure()`` (applies due disturbances, then draws
the noise: positions (N, 2), concentrations (N,), velocities (N, 2), in that
order, from one generator seeded by the scenario), ``nearby_agents()`` (the
proximity sensor), then ``advance(commands)`` under a zero-order hold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from field_server.fields import GaussianField
from swarm_agent.core import dynamics
from swarm_agent.core.scenario import Scenario


@dataclass(frozen=True)
class Measurements:
    """What the agents' sensors report at one step (rows are agents)."""

    step: int
    time: float  # [s]
    positions: np.ndarray  # (N, 2) [m]
    velocities: np.ndarray  # (N, 2) world frame [m/s]
    concentrations: np.ndarray  # (N,)
    headings: np.ndarray  # (N,) [rad] (unicycles; measured without noise)


class TruthSimulator:
    """True states of all agents; advance one control period at a time."""

    def __init__(self, scenario: Scenario):
        s = self.scenario = scenario
        self.n = s.n_agents
        self.period = s.control_period_s
        self.field = GaussianField(s.field)
        self._rng = np.random.default_rng(s.seed)
        self._sd_pos = np.sqrt(np.array(s.noise.position_variance))[:, None]
        self._sd_psi = np.sqrt(np.array(s.noise.concentration_variance))
        self._sd_vel = np.sqrt(np.array(s.noise.velocity_variance))[:, None]
        self.step = 0
        self.positions = np.array(s.initial_positions, dtype=float)
        self.velocities = np.array(s.initial_velocities, dtype=float) if s.model == "double_integrator" else np.zeros((self.n, 2))
        self.headings = np.deg2rad(np.array(s.initial_headings_deg)) if s.model == "unicycle" else np.zeros(self.n)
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
        n = self.n
        psi = self.field.value(self.positions, t)
        return Measurements(
            step=self.step,
            time=t,
            positions=self.positions + self._sd_pos * self._rng.standard_normal((n, 2)),
            concentrations=psi + self._sd_psi * self._rng.standard_normal(n),
            velocities=self.velocities + self._sd_vel * self._rng.standard_normal((n, 2)),
            headings=self.headings.copy(),
        )

    def true_concentrations(self) -> np.ndarray:
        return self.field.value(self.positions, self.time)

    def nearby_agents(self) -> list[np.ndarray]:
        """Per agent, offsets r_i - r_j (true) of the other agents within the detection radius."""
        radius = self.scenario.controller.detection_radius
        out = []
        for i in range(self.n):
            offsets = self.positions[i] - np.delete(self.positions, i, axis=0)
            out.append(offsets[np.linalg.norm(offsets, axis=-1) < radius])
        return out

    def advance(self, commands: np.ndarray) -> None:
        """Hold ``commands`` (N, 2) for one period: accelerations, velocities or (v, w)."""
        if self.scenario.model == "unicycle":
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
