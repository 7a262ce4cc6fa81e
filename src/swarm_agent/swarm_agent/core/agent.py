"""One agent's controller: what an agent node runs each control step.

Pure and message-free: the node converts messages to ``SharedState`` /
arrays, calls ``share`` then ``act``, and converts back. A step k is:

1. ``share``: the agent's own measurements of step k become the inputs u_i
   of its consensus filters; it shares them with its filter states x_i[k]
   and its measured velocity (thesis eqs. (3.22)/(3.23) need both u_j and
   x_j of the neighbours, eq. (4.28) their velocities).
2. ``act``: with its neighbours' shared states of step k, it estimates the
   gradient from the states x[k] (eqs. (3.25)/(3.27); raw measurements when
   filters are off), steps its filters to x_i[k+1], and computes the
   command of the active control law.

The batch simulator runs the same equations for all agents at once
(field_server.batch); tests check that both agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from swarm_agent.core import consensus, control, flocking, formation_scale, gradient
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.formation_scale import ScaleState
from swarm_agent.core.gradient import GradientStatus
from swarm_agent.core.models import ControlStep, Model, Sensing
from swarm_agent.core.scenario import (
    FIELD_DIMENSION,
    ControllerConfig,
    EstimatorConfig,
    FilterConfig,
    FormationScaleConfig,
    Mission,
    ModeConfig,
    Obstacle,
)


@dataclass(frozen=True)
class AgentConfig:
    """Everything agent ``agent_id`` needs to know, taken from its mission."""

    agent_id: int  # 1-based
    neighbour_ids: tuple[int, ...]  # 1-based, ascending
    offset: tuple[float, ...]  # own formation offset r_Fi
    neighbour_offsets: tuple[tuple[float, ...], ...]  # in neighbour_ids order
    model: Model
    estimator: EstimatorConfig
    filters: FilterConfig
    controller: ControllerConfig
    mode: ModeConfig
    obstacles: tuple[Obstacle, ...]
    control_period_s: float
    formation_scale: FormationScaleConfig = FormationScaleConfig()
    mean_offset: tuple[float, ...] = (0.0, 0.0)  # the mean of all agents' offsets (eq. (B.1))
    free_spacing: float | None = None  # a free formation's spring rest length (eq. (B.7)); None: the offsets

    @classmethod
    def from_mission(cls, mission: Mission, agent_id: int) -> AgentConfig:
        if not 1 <= agent_id <= mission.n_agents:
            raise ScenarioError(f"agent id {agent_id} does not exist (the mission has agents 1..{mission.n_agents})")
        nbrs = tuple(j + 1 for j in mission.neighbours()[agent_id - 1])
        return cls(
            agent_id=agent_id,
            neighbour_ids=nbrs,
            offset=mission.offsets[agent_id - 1],
            neighbour_offsets=tuple(mission.offsets[j - 1] for j in nbrs),
            model=mission.model,
            estimator=mission.estimator,
            filters=mission.filters,
            controller=mission.controller,
            mode=mission.mode,
            obstacles=mission.obstacles,
            control_period_s=mission.control_period_s,
            formation_scale=mission.formation_scale,
            mean_offset=tuple(float(v) for v in np.mean(mission.offsets, axis=0)),
            free_spacing=mission.free_spacing,
        )


@dataclass(frozen=True)
class SharedState:
    """What an agent shares with its neighbours at a step (swarm_msgs/ConsensusState)."""

    agent_id: int
    step: int
    position_input: np.ndarray  # u_r,i: measured position (p,) [m], p = 3 for quadrotors, else 2
    position_state: np.ndarray  # nu_i: position filter state (p,) [m]
    concentration_input: float  # u_psi,i: measured concentration
    concentration_state: float  # phi_i: concentration filter state
    velocity: np.ndarray  # measured velocity (p,) [m/s]
    gradient: np.ndarray  # the gradient estimate of the previous step (monitoring)
    gradient_valid: bool
    formation_scale: float = 1.0  # s_i[k] of the adaptive scale (eq. (B.5)); 1 without it


@dataclass(frozen=True)
class AgentOutput:
    command: np.ndarray  # (2,): acceleration, velocity, or (v, w) for unicycles; (4,) quadrotor inputs
    gradient: np.ndarray  # (2,) the estimate used this step
    status: GradientStatus


class AgentController:
    """The per-agent state machine: filter states and the model's controller state (a stack of one agent)."""

    def __init__(self, config: AgentConfig):
        self.config = config
        self.model = config.model
        self.dimension = config.model.position_dimension
        self._offsets = dict(zip(config.neighbour_ids, config.neighbour_offsets, strict=True))
        self._position_state = np.zeros(self.dimension)
        given = config.filters.initial_concentration
        self._concentration_state = given[config.agent_id - 1] if given is not None else 0.0
        self._started = False
        self._last_gradient = np.zeros(2)
        self._last_valid = False
        self._control_state = self.model.initial_control_state(1, config.controller, config.control_period_s)
        self._scale = ScaleState.initial(1, self.dimension)
        self._centred_offset = (np.asarray(config.offset, float) - config.mean_offset)[None, :]  # r_Fi - rbar_F (B.1)

    def share(self, step: int, position: ArrayLike, velocity: ArrayLike, concentration: float) -> SharedState:
        """Step 1: the own measurements of ``step`` and the current filter states."""
        position = np.asarray(position, dtype=float)
        if not self._started and self.config.filters.enabled and self.config.filters.initial_state == "first_measurement":
            self._position_state, self._concentration_state = position.copy(), float(concentration)
        self._started = True
        return SharedState(
            agent_id=self.config.agent_id,
            step=step,
            position_input=position,
            position_state=self._position_state.copy(),
            concentration_input=float(concentration),
            concentration_state=float(self._concentration_state),
            velocity=np.asarray(velocity, dtype=float),
            gradient=self._last_gradient.copy(),
            gradient_valid=self._last_valid,
            formation_scale=float(self._scale.scale[0]),
        )

    def act(
        self,
        time: float,
        own: SharedState,
        heading: float,
        neighbours: list[SharedState],
        nearby_agents: ArrayLike,
        attitude: np.ndarray | None = None,
    ) -> AgentOutput:
        """Step 2: gradient, filter update and command from the step's shared states.

        ``neighbours``: the states of this step, normally all of
        ``config.neighbour_ids`` in that order (real time may pass a subset:
        stale neighbours are left out); ``nearby_agents``
        (m, 2) are the offsets r_i - r_j of agents the proximity sensor sees
        within the detection radius (unicycles; empty otherwise); ``attitude``
        (6,) = [roll, roll', pitch, pitch', yaw, yaw'] the measured attitude of
        a quadrotor (Appendix A).
        """
        cfg, c = self.config, self.config.controller
        flt, dim, planar = cfg.filters, self.dimension, FIELD_DIMENSION
        nb_pos_in = np.array([n.position_input for n in neighbours]).reshape(-1, dim)
        nb_psi_in = np.array([n.concentration_input for n in neighbours])
        if flt.enabled:
            nb_pos_state = np.array([n.position_state for n in neighbours]).reshape(-1, dim)
            nb_psi_state = np.array([n.concentration_state for n in neighbours])
            est_pos, est_psi, nb_est_pos, nb_est_psi = own.position_state, own.concentration_state, nb_pos_state, nb_psi_state
            period = cfg.control_period_s
            self._position_state = consensus.filter_step(
                flt.kind, own.position_state, own.position_input, nb_pos_state, nb_pos_in, flt.beta_position, period
            )
            self._concentration_state = float(
                consensus.filter_step(
                    flt.kind,
                    own.concentration_state,
                    own.concentration_input,
                    nb_psi_state,
                    nb_psi_in,
                    flt.beta_concentration,
                    period,
                )
            )
        else:
            est_pos, est_psi, nb_est_pos, nb_est_psi = own.position_input, own.concentration_input, nb_pos_in, nb_psi_in
        g, status = gradient.estimate_with_fallback(
            cfg.estimator.method, cfg.estimator.fallback, est_pos[:planar], nb_est_pos[:, :planar], est_psi, nb_est_psi
        )
        g_used = control.normalised(g) if cfg.estimator.normalise else g
        self._last_gradient, self._last_valid = g, status == GradientStatus.OK

        phase = cfg.mode.phase_at(time)
        if cfg.mode.velocity is not None:  # prescribed motion: the estimate is computed and shared, not used
            return AgentOutput(np.array(cfg.mode.velocity, dtype=float), g, status)
        nb_offsets = np.array([self._offsets[n.agent_id] for n in neighbours]).reshape(-1, dim)
        nb_velocities = np.array([n.velocity for n in neighbours]).reshape(-1, dim)
        n_attitude = self.model.attitude_size
        if n_attitude and attitude is None:
            raise ValueError(f"a {self.model.name} agent needs its measured attitude")
        sensing = Sensing(
            positions=own.position_input[None, :],
            velocities=own.velocity[None, :],
            headings=np.array([heading], dtype=float),
            attitudes=np.asarray(attitude if n_attitude else np.zeros(0), dtype=float).reshape(1, n_attitude),
            nearby_agents=[np.asarray(nearby_agents, dtype=float).reshape(-1, planar)] if self.model.senses_nearby_agents else [],
        )
        scale = own.formation_scale if cfg.formation_scale.enabled else None
        if scale is not None:
            agreement = np.array([sum(n.formation_scale - own.formation_scale for n in neighbours)])
            self._scale = formation_scale.scale_step(
                self._scale,
                agreement,
                own.velocity[None, :],
                est_pos[None, :],
                self._centred_offset,
                own.step,
                cfg.formation_scale,
                cfg.control_period_s,
            )
        step = ControlStep(
            sensing=sensing,
            neighbourhood=AgentNeighbourhood(own, cfg.offset, nb_pos_in, nb_offsets, nb_velocities, scale, cfg.free_spacing),
            gradient=g[None, :],
            gradient_used=g_used[None, :],
            concentration_estimate=np.array([est_psi], dtype=float),
            phase=phase,
            controller=c,
            clockwise=cfg.mode.clockwise,
            obstacles=cfg.obstacles,
            period=cfg.control_period_s,
        )
        command, self._control_state = self.model.control(step, self._control_state)
        return AgentOutput(np.asarray(command[0], dtype=float), g, status)


class AgentNeighbourhood:
    """The graph terms of one agent from its neighbours' shared states (a stack of one)."""

    def __init__(
        self,
        own: SharedState,
        offset: ArrayLike,
        nb_positions: np.ndarray,
        nb_offsets: np.ndarray,
        nb_velocities: np.ndarray,
        scale: float | None = None,
        free_spacing: float | None = None,
    ):
        self._own, self._offset, self._scale, self._free_spacing = own, offset, scale, free_spacing
        self._nb_positions, self._nb_offsets, self._nb_velocities = nb_positions, nb_offsets, nb_velocities

    def formation_error(self) -> np.ndarray:
        """Eq. (4.2)'s e_i; with the adaptive scale s_i on the offsets, eq. (B.6); a free formation's springs, (B.7)."""
        own, offset = self._own.position_input, np.asarray(self._offset, float)
        if self._free_spacing is not None:
            return flocking.spring_term(own, self._nb_positions, self._free_spacing)[None, :]
        if self._scale is None:
            return control.formation_error(own, self._nb_positions, offset, self._nb_offsets)[None, :]
        return formation_scale.scaled_formation_error(self._scale, own, self._nb_positions, offset, self._nb_offsets)[None, :]

    def velocity_disagreement(self) -> np.ndarray:
        return control.velocity_disagreement(self._own.velocity, self._nb_velocities)[None, :]

    def degrees(self) -> np.ndarray:
        return np.array([[max(len(self._nb_positions), 1)]], dtype=float)
