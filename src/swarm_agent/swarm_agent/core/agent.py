"""One agent's controller: what an agent node runs each control step.

Pure and message-free: the node converts messages to ``SharedState`` /
arrays, calls ``share`` then ``act``, and converts back. A step k is:

1. ``share``: the agent's own measurements of step k become the inputs u_i
   of its consensus filters; it shares them with its filter states x_i[k]
   and its measured velocity (thesis eqs. (3.22)/(3.23) need both u_j and
   x_j of the neighbours, eq. (4.28) their velocities).
2. ``act``: with its neighbours' shared states of step k, it runs the one
   step (core.step.advance) on its star: the gradient from the states x[k]
   (eqs. (3.25)/(3.27); raw measurements when filters are off), its filters
   to x_i[k+1], its adaptive scale and the command of the active control law.

The batch simulator runs the same step on the whole swarm at once
(field_server.batch); tests check that both agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from swarm_agent.core import consensus
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.gradient import GradientStatus
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.plume_search import NEVER, PlumeShared
from swarm_agent.core.scenario import FIELD_DIMENSION, Mission
from swarm_agent.core.step import OwnReadings, OwnState, StackInputs, StepInputs, advance
from swarm_agent.core.swarm_command import CommandBook


@dataclass(frozen=True)
class AgentConfig:
    """Everything agent ``agent_id`` needs to know: its mission and its place in it."""

    agent_id: int  # 1-based
    neighbour_ids: tuple[int, ...]  # 1-based, ascending
    offset: tuple[float, ...]  # own formation offset r_Fi
    neighbour_offsets: tuple[tuple[float, ...], ...]  # in neighbour_ids order
    mean_offset: tuple[float, ...]  # the mean of all agents' offsets (eq. (B.1))
    mission: Mission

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
            mean_offset=tuple(float(v) for v in np.mean(mission.offsets, axis=0)),
            mission=mission,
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
    command_sequence: int = 0  # the swarm command it flew last step (core.swarm_command); 0: the mission's plan
    plume_detection_s: float = NEVER  # the plume search's memory (core.plume_search): its latest detection [s],
    plume_anchor: tuple[float, float] = (0.0, 0.0)  # the most upwind point where gas rose [m] ...
    plume_anchor_valid: bool = False  # ... if it knows one
    basin_hops: int = 0  # basin hopping's h_i (core.basin_hopping); 0 without it


@dataclass(frozen=True)
class AgentOutput:
    command: np.ndarray  # (2,): acceleration, velocity, or (v, w) for unicycles; (4,) quadrotor inputs
    gradient: np.ndarray  # (2,) the estimate used this step
    status: GradientStatus


class AgentController:
    """One agent's state between steps (its filter states, scale and controller state) and its step on its star."""

    def __init__(self, config: AgentConfig):
        self.config, self.mission = config, config.mission
        self.model = self.mission.model
        self.dimension = self.model.position_dimension
        self._offsets = dict(zip(config.neighbour_ids, config.neighbour_offsets, strict=True))
        self._own_offset = np.asarray(config.offset, float)
        positions, concentrations = consensus.initial_states(
            self.mission.filters, np.array([config.agent_id - 1]), self.dimension
        )
        self._position_state, self._concentration_state = positions[0], float(concentrations[0])
        self._started = False
        self._last_gradient = np.zeros(2)
        self._last_valid = False
        self._state = OwnState.initial(self.mission, 1)
        self._centred_offset = (self._own_offset - config.mean_offset)[None, :]  # r_Fi - rbar_F (B.1)
        self._stars: dict[tuple[int, ...], tuple[SwarmGraph, np.ndarray]] = {}
        self.commands = CommandBook(self.mission)  # the swarm commands heard (the node adds them)
        self._flown = 0  # the sequence of the command flown at the last step
        self._plume = PlumeShared.none(1)  # what it shares of the plume search (core.plume_search)

    def share(self, step: int, position: ArrayLike, velocity: ArrayLike, concentration: float) -> SharedState:
        """Step 1: the own measurements of ``step`` and the current filter states."""
        position = np.asarray(position, dtype=float)
        if not self._started and consensus.starts_at_first_measurement(self.mission.filters):
            self._position_state, self._concentration_state = position.copy(), float(concentration)
        self._started = True
        scale = self._state.scale.scale[0] if self._state.scale is not None else 1.0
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
            formation_scale=float(scale),
            command_sequence=self._flown,
            plume_detection_s=float(self._plume.detections[0]),
            plume_anchor=(float(self._plume.anchors[0, 0]), float(self._plume.anchors[0, 1])),
            plume_anchor_valid=bool(self._plume.anchor_valid[0]),
            basin_hops=int(self._state.hopping.hops[0]) if self._state.hopping is not None else 0,
        )

    def _star(self, neighbour_ids: tuple[int, ...]) -> tuple[SwarmGraph, np.ndarray]:
        """The star of these neighbours and the stack's offsets (itself first), built once per set."""
        if neighbour_ids not in self._stars:
            offsets = np.array([self._own_offset, *(self._offsets[j] for j in neighbour_ids)], dtype=float)
            self._stars[neighbour_ids] = (SwarmGraph.star(len(neighbour_ids)), offsets.reshape(-1, self.dimension))
        return self._stars[neighbour_ids]

    def act(
        self,
        time: float,
        own: SharedState,
        heading: float,
        neighbours: list[SharedState],
        nearby_agents: ArrayLike,
        attitude: np.ndarray | None = None,
        wind: ArrayLike | None = None,
    ) -> AgentOutput:
        """Step 2: the one step (core.step.advance) on this agent's star, from the step's shared states.

        ``neighbours``: the states of this step, normally all of
        ``config.neighbour_ids`` in that order (real time may pass a subset:
        stale neighbours are left out); ``nearby_agents``
        (m, 2) are the offsets r_i - r_j of agents the proximity sensor sees
        within the detection radius (unicycles; empty otherwise); ``attitude``
        (6,) = [roll, roll', pitch, pitch', yaw, yaw'] the measured attitude of
        a quadrotor (Appendix A); ``wind`` (2,) its anemometer [m/s] (the plume search's and infotaxis').
        """
        n_attitude = self.model.attitude_size
        if n_attitude and attitude is None:
            raise ValueError(f"a {self.model.name} agent needs its measured attitude")
        graph, offsets = self._star(tuple(n.agent_id for n in neighbours))
        rows = [own, *neighbours]
        dim = self.dimension
        stack = StackInputs(
            position_inputs=np.array([r.position_input for r in rows]).reshape(-1, dim),
            position_states=np.array([r.position_state for r in rows]).reshape(-1, dim),
            concentration_inputs=np.array([r.concentration_input for r in rows]),
            concentration_states=np.array([r.concentration_state for r in rows]),
            velocities=np.array([r.velocity for r in rows]).reshape(-1, dim),
            scales=np.array([r.formation_scale for r in rows]),
            offsets=offsets,
            plume=PlumeShared(
                np.array([r.plume_detection_s for r in rows]),
                np.array([r.plume_anchor for r in rows]),
                np.array([r.plume_anchor_valid for r in rows]),
            )
            if self.mission.plume_search is not None
            else None,
            agents=np.array([r.agent_id - 1 for r in rows]),
            hops=np.array([r.basin_hops for r in rows]) if self.mission.basin_hopping is not None else None,
        )
        readings = OwnReadings(
            headings=np.array([heading], dtype=float),
            attitudes=np.asarray(attitude if n_attitude else np.zeros(0), dtype=float).reshape(1, n_attitude),
            nearby_agents=[np.asarray(nearby_agents, dtype=float).reshape(-1, FIELD_DIMENSION)]
            if self.mission.senses_nearby_agents
            else [],
            winds=np.asarray(wind, dtype=float).reshape(1, 2) if wind is not None else None,
        )
        flying = self.commands.flying(time)
        inputs = StepInputs(graph, stack, readings, time, own.step, self._centred_offset, flying)
        out = advance(self.mission, self._state, inputs)
        self._flown = flying.sequence
        self._state = out.state
        self._plume = out.plume if out.plume is not None else self._plume
        self._position_state, self._concentration_state = out.position_states[0], float(out.concentration_states[0])
        g, status = out.gradients[0], GradientStatus(int(out.status[0]))
        self._last_gradient, self._last_valid = g, status == GradientStatus.OK
        return AgentOutput(out.commands[0], g, status)
