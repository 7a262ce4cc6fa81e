"""Unicycles (thesis eq. (1.7)) with collision and obstacle avoidance: the law of eqs. (6.2)/(6.3)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from swarm_agent.core import control, dynamics, sampled_data
from swarm_agent.core.models.base import ControlStep, Dynamics, Model, TruthState
from swarm_agent.core.models.single_integrator import kinematic_loops

if TYPE_CHECKING:
    from swarm_agent.core.scenario import ControllerConfig, Obstacle, Phase
    from swarm_agent.core.scenario.vehicle_schema import Vehicle


class UnicycleDynamics(Dynamics):
    """The exact arc of eq. (1.7) under (v, w) held over a period."""

    def __init__(self, period: float):
        self.period = period

    def advance(self, state: TruthState, commands: np.ndarray, time_after: float) -> TruthState:
        v, w = commands[:, 0], commands[:, 1]
        pose = dynamics.unicycle_step(np.column_stack([state.positions, state.headings]), v, w, self.period)
        headings = pose[:, 2]
        velocities = np.column_stack([v * np.cos(headings), v * np.sin(headings)])
        return TruthState(pose[:, :2], velocities, headings, state.attitudes)


def obstacle_offsets(
    positions: np.ndarray, obstacles: tuple[Obstacle, ...], detection_radius: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The obstacles the agents at ``positions`` (N, 2) detect (surface within S): offsets r - c to each one's centre
    (m, 2), clearances to its surface (m,) and the detecting agent (m,)."""
    centres = np.array([o.center for o in obstacles]).reshape(-1, 2)
    radii = np.array([o.radius for o in obstacles])
    offsets = positions[:, None, :] - centres[None, :, :]  # (N, M, 2)
    clearance = np.sqrt(np.einsum("nmp,nmp->nm", offsets, offsets)) - radii
    owners, which = np.nonzero(clearance < detection_radius)
    return offsets[owners, which], clearance[owners, which], owners


class Unicycle(Model):
    name = "unicycle"
    thesis = "eq. (1.7); control eqs. (6.2), (6.3)"
    command_meaning = "(v, w): forward speed [m/s] and turn rate [rad/s], body frame"
    has_heading = True
    senses_nearby_agents = True
    avoids_collisions = True
    command_order = sampled_data.VELOCITY  # both v and w lag
    command_limits = body_limits = ("max_speed", "max_turn_rate")

    def control(self, step: ControlStep, state: Any) -> tuple[np.ndarray, Any]:
        """Eq. (6.2) with the pushes of eq. (6.3); ``state`` is the desired heading phi_d (N,) of the last step."""
        c, sensing = step.controller, step.sensing
        n, radii = len(sensing.positions), (c.avoidance_radius, c.detection_radius, c.avoidance_cap)
        push_a = control.agent_pushes(sensing.nearby_agents, n, *radii)
        push_o = np.zeros_like(push_a)
        if step.obstacles:
            push_o = control.avoidance_push(*obstacle_offsets(sensing.positions, step.obstacles, c.detection_radius), n, *radii)
        e = step.neighbourhood.formation_error()
        direction = control.unicycle_direction(e, step.gradient_used, push_a, push_o, c.k_f, step.phase.k_t, c.k_a, c.k_o)
        if state is None:  # first step: aim where the law points (or keep the heading)
            moving = np.linalg.norm(direction, axis=-1) > 0
            state = np.where(moving, np.arctan2(direction[:, 1], direction[:, 0]), sensing.headings)
        v, w, desired = control.unicycle_command(direction, sensing.headings, state, c.k_phi, step.period)
        return np.stack([v, w], axis=-1), desired

    def saturate(self, commands: np.ndarray, vehicle: Vehicle) -> np.ndarray:
        """|v| to ``max_speed`` and |w| to ``max_turn_rate``."""
        limits = [np.inf if m is None else m for m in (vehicle.max_speed, vehicle.max_turn_rate)]
        return np.clip(commands, -np.array(limits), np.array(limits))

    def dynamics(self, period: float) -> Dynamics:
        return UnicycleDynamics(period)

    def check(self, controller: ControllerConfig) -> str | None:
        if controller.k_phi <= 0:
            return "controller.k_phi: must be positive for unicycle agents (heading gain of eq. (6.2))"
        return None

    def sampled_loops(
        self,
        adjacency: np.ndarray,
        controller: ControllerConfig,
        phases: tuple[Phase, ...],
        period: float,
        time_constant: float = 0.0,
    ) -> list[sampled_data.LoopCheck]:
        """The formation modes and the heading loop w = k_phi (phi_d - phi), both on the lagged command."""
        order = sampled_data.VELOCITY
        heading = sampled_data.vehicle_loop("heading loop k_phi", order, time_constant, period, controller.k_phi, 0.0)
        return [*kinematic_loops(adjacency, controller, phases, period, time_constant), heading]
