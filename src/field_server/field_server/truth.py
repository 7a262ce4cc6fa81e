"""The ground truth of a run: agent dynamics, field, sensor noise, disturbances.

``TruthSimulator`` is what both the batch simulator and the simulator node
own. Per control step: ``measure()`` (applies due disturbances, then draws
the noise: positions (N, p), concentrations (N,), velocities (N, p), in that
order, from one generator seeded by the scenario; p = 3 for quadrotors, else
2), ``nearby_agents()`` (the proximity sensor), then ``advance(commands)``
under a zero-order hold. Quadrotors (core.quadrotor_synthesis.hover_model) also carry
their attitude, measured without noise; the field is read at (x, y).

The concentration is the scalar field's plus, with ``field.filaments``, the filament plume's
(field_server.filament_plume, advanced with the agents). With ``sensors.mox`` the reading goes through the
MOX response (field_server.gas_sensors) and its noise is added to detections only; with
``sensors.anemometer`` each agent also reads the wind, its noise drawn after the velocities'.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from field_server.fields import ScalarField
from field_server.filament_plume import FilamentPlume
from field_server.gas_sensors import MoxResponse
from swarm_agent.core.models import TruthState
from swarm_agent.core.scenario import FIELD_DIMENSION, Scenario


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
    winds: np.ndarray | None = None  # (N, 2) the anemometers' readings [m/s]; None without anemometers


class TruthSimulator:
    """True states of all agents; advance one control period at a time."""

    def __init__(self, scenario: Scenario):
        s = self.scenario = scenario
        self.n = s.n_agents
        self.period = s.mission.control_period_s
        self.field = ScalarField(s.world.field)
        filaments = s.world.field.filaments
        self.plume = FilamentPlume(filaments, self.period) if filaments is not None else None
        sensors = s.world.sensors
        self._mox = MoxResponse(sensors.mox, self.n, self.period) if sensors.mox is not None else None
        self._sd_wind = sensors.anemometer_noise_std
        self._limits = s.world.limits
        self._rng = np.random.default_rng(s.world.seed)
        self._sd_pos = np.sqrt(np.array(s.world.noise.position_variance))[:, None]
        self._sd_psi = np.sqrt(np.array(s.world.noise.concentration_variance))
        self._sd_vel = np.sqrt(np.array(s.world.noise.velocity_variance))[:, None]
        self.step = 0
        self.model = s.mission.model
        self.dimension = s.mission.model.position_dimension
        state = s.mission.model.initial_truth(
            np.array(s.world.initial_positions, dtype=float),
            np.array(s.world.initial_velocities, dtype=float) if s.mission.model.has_velocity_state else None,
            np.array(s.world.initial_headings_deg, dtype=float) if s.mission.model.has_heading else None,
        )
        self.positions, self.velocities, self.headings, self.attitudes = (
            state.positions,
            state.velocities,
            state.headings,
            state.attitudes,
        )
        self._dynamics = s.mission.model.dynamics(self.period)
        self._pending = sorted(s.world.disturbances, key=lambda d: d.time_s)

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
        positions = self.positions + self._sd_pos * self._rng.standard_normal((n, p))
        noise = self._sd_psi * self._rng.standard_normal(n)
        if self._mox is not None:
            psi = self._mox.respond(psi)
            noise = np.where(self._mox.detected(), noise, 0.0)
            psi = np.where(self._mox.detected(), psi, 0.0)
        velocities = self.velocities + self._sd_vel * self._rng.standard_normal((n, p))
        winds = None
        if self._sd_wind is not None:
            winds = self.wind_velocity() + self._sd_wind * self._rng.standard_normal((n, FIELD_DIMENSION))
        return Measurements(
            step=self.step,
            time=t,
            positions=positions,
            velocities=velocities,
            concentrations=psi + noise,
            headings=self.headings.copy(),
            attitudes=self.attitudes.copy(),
            winds=winds,
        )

    def true_concentrations(self) -> np.ndarray:
        """The gas at each agent now (before any sensor), (N,)."""
        psi = self.field.value(self.positions[:, :FIELD_DIMENSION], self.time)
        return psi if self.plume is None else psi + self.plume.value(self.positions[:, :FIELD_DIMENSION])

    def true_gradients(self) -> np.ndarray:
        """The gas's gradient at each agent now, (N, 2) (the ideal estimate a baseline steers by)."""
        g = self.field.gradient(self.positions[:, :FIELD_DIMENSION], self.time)
        return g if self.plume is None else g + self.plume.gradient(self.positions[:, :FIELD_DIMENSION])

    def wind_velocity(self) -> np.ndarray:
        """The wind now (uniform in space), (2,); still air without a filament plume."""
        return self.plume.wind.velocity(self.time) if self.plume is not None else np.zeros(FIELD_DIMENSION)

    def nearby_agents(self) -> list[np.ndarray]:
        """Per agent, offsets r_i - r_j (true) of the other agents within the detection radius."""
        radius = self.scenario.mission.controller.detection_radius
        offsets = self.positions[:, None, :] - self.positions[None, :, :]  # (N, N, p): r_i - r_j
        seen = np.einsum("ijp,ijp->ij", offsets, offsets) < radius * radius
        np.fill_diagonal(seen, False)
        return [offsets[i, seen[i]] for i in range(self.n)]

    def state(self) -> TruthState:
        """The true states now (copies)."""
        return TruthState(self.positions.copy(), self.velocities.copy(), self.headings.copy(), self.attitudes.copy())

    def advance(self, commands: np.ndarray) -> None:
        """Hold ``commands`` (N, model.command_size) for one period (models.Model.dynamics)."""
        before = TruthState(self.positions, self.velocities, self.headings, self.attitudes)
        commands = np.asarray(commands, dtype=float)
        if self._limits is not None:  # the body saturates: its acceleration, then its speed (agents.limits)
            commands = clipped(commands, self._limits.max_acceleration)
        after = self._dynamics.advance(before, commands, self.time + self.period)
        if self._limits is not None:
            speed_limited = clipped(after.velocities, self._limits.max_speed)
            after = TruthState(after.positions, speed_limited, after.headings, after.attitudes)
        self.positions, self.velocities, self.headings, self.attitudes = (
            after.positions,
            after.velocities,
            after.headings,
            after.attitudes,
        )
        if self.plume is not None:
            self.plume.advance(self.period)
        self.step += 1


def clipped(vectors: np.ndarray, largest: float) -> np.ndarray:
    """Each row of ``vectors`` (N, p) scaled down to norm ``largest`` where it is longer."""
    norms = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors * np.minimum(1.0, largest / np.maximum(norms, 1e-300))
