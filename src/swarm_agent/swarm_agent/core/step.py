"""The one control step of the swarm, for a stack of agents: filters -> gradient -> scale -> control.

A stack is rows of agents with what they share at step k (swarm_msgs/ConsensusState: measured
positions and concentrations u[k], filter states x[k], velocities, formation scales) and a graph
(core.graph.SwarmGraph) whose links are those of the first ``graph.owned`` rows. The step advances
only the owned rows; the others are read-only inputs. An agent node runs it on its star (itself at
row 0, owned; the neighbours whose states it holds this step after it); the batch simulator runs it
on the whole swarm, owning every row. Both therefore compute the same numbers by construction.

Per owned agent i, in this order (thesis Chs. 2-7; docs/design.md, "One step"):

1. the gradient from the filter states of step k, eqs. (3.25)/(3.27) (raw measurements without
   filters: eqs. (2.3)/(2.7)/(2.10)), with the explicit fallback; normalised if the mission says so
   (Sec. 4.2);
2. the filters step to x_i[k+1] from u[k] and x[k] (eqs. (3.22)/(3.23), an agent only has its
   neighbours' data of step k);
3. the adaptive formation scale, eqs. (B.1)-(B.5) (docs/beyond.md), when the mission has it: the
   scales of step k steer step k; with ``plume_search``, the plume search's direction (core.plume_search)
   takes the normalised gradient's place, with ``basin_hopping`` the legs' and the return's while they last
   (core.basin_hopping);
4. the command of the active control law (the model's: eqs. (4.2), (4.28), (5.2), (6.2), (7.2),
   (7.17)), from the formation terms on the graph (eq. (4.3), (B.6) or (B.7)); with ``infotaxis`` or
   ``surge_cast``, each agent's own leg of its search (core.infotaxis, core.surge_cast) in place of the
   formation's laws, plus k_a times eq. (6.3)'s push from the agents its proximity sensor sees (controller.k_a).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from swarm_agent.core import (
    basin_hopping,
    consensus,
    control,
    flocking,
    formation_scale,
    gradient,
    infotaxis,
    plume_search,
    surge_cast,
)
from swarm_agent.core.basin_hopping import HopState
from swarm_agent.core.formation_scale import ScaleState
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.infotaxis import InfotaxisState
from swarm_agent.core.models import ControlStep, Sensing
from swarm_agent.core.plume_search import PlumeShared, PlumeState
from swarm_agent.core.scenario import FIELD_DIMENSION, Mission
from swarm_agent.core.stepwise_surge_cast import StepwiseState
from swarm_agent.core.surge_cast import SurgeCastState
from swarm_agent.core.swarm_command import Flying, HeldPlace

PRE_START = -1  # the hold before mission time 0 (a HeldPlace's sequence; swarm commands count from 1)


@dataclass(frozen=True)
class StackInputs:
    """What the rows of a stack share at step k (rows are agents; the owned ones first)."""

    position_inputs: np.ndarray  # (n, p) u_r: measured positions [m]
    position_states: np.ndarray  # (n, p) nu: position filter states [m]
    concentration_inputs: np.ndarray  # (n,) u_psi: measured concentrations
    concentration_states: np.ndarray  # (n,) phi: concentration filter states
    velocities: np.ndarray  # (n, p) measured velocities [m/s]
    scales: np.ndarray  # (n,) s[k], the adaptive formation scales (ones without it)
    offsets: np.ndarray  # (n, p) formation offsets r_F
    plume: PlumeShared | None = None  # the plume search's memory (mission.plume_search); None without it
    agents: np.ndarray | None = None  # (n,) the rows' agents, 0-based (infotaxis' bookkeeping); None: rows 0..n-1
    hops: np.ndarray | None = None  # (n,) basin hopping's h_j (mission.basin_hopping); None without it


@dataclass(frozen=True)
class OwnReadings:
    """What only the owned agents' own sensors give: headings, attitudes, the proximity sensor."""

    headings: np.ndarray  # (owned,) [rad] (unicycles; zeros otherwise)
    attitudes: np.ndarray  # (owned, attitude_size) (quadrotors; (owned, 0) otherwise)
    nearby_agents: list[np.ndarray]  # per owned agent, offsets r_i - r_j (m, 2) it senses; [] without the sensor
    winds: np.ndarray | None = None  # (owned, 2) the anemometers [m/s] (the plume search's); None without them


@dataclass(frozen=True)
class OwnState:
    """The owned agents' own state between steps: the adaptive scale's and the controller's."""

    scale: ScaleState | None  # None without the adaptive scale
    control: Any  # the model's controller state (Model.initial_control_state)
    held: HeldPlace | None = None  # holding: where (core.swarm_command)
    plume: PlumeState | None = None  # the plume search's own state; None without it
    infotaxis: InfotaxisState | None = None  # the infotaxis searches' state (mission.infotaxis); None without it
    surge_cast: SurgeCastState | StepwiseState | None = None  # the surge-cast searches' (mission.surge_cast); None without
    hopping: HopState | None = None  # basin hopping's (mission.basin_hopping); None without it

    @staticmethod
    def initial(mission: Mission, owned: int) -> OwnState:
        dimension, period = mission.model.position_dimension, mission.control_period_s
        fs = mission.formation_scale
        scale = ScaleState.initial(owned, dimension, fs.initial_scale) if fs.enabled else None
        search = mission.plume_search
        plume = PlumeState.initial(search, owned, period) if search is not None else None
        info = mission.infotaxis
        cells = len(infotaxis.support(info)[0]) if info is not None else 0
        searches = InfotaxisState.initial(owned, mission.n_agents, cells) if info is not None else None
        control_state = mission.model.initial_control_state(owned, mission.controller, period)
        cast = mission.surge_cast
        casting = surge_cast.initial_state(cast, owned, period) if cast is not None else None
        hopping = HopState.initial(owned) if mission.basin_hopping is not None else None
        return OwnState(scale, control_state, plume=plume, infotaxis=searches, surge_cast=casting, hopping=hopping)


@dataclass(frozen=True)
class StepOutput:
    """The owned agents' results of a step."""

    commands: np.ndarray  # (owned, command_size)
    gradients: np.ndarray  # (owned, 2) the estimate of this step (before normalisation)
    status: np.ndarray  # (owned,) gradient.GradientStatus codes
    concentration_estimates: np.ndarray  # (owned,) what the gradient used: phi_i[k] (raw without filters)
    position_states: np.ndarray  # (owned, p) nu_i[k+1]
    concentration_states: np.ndarray  # (owned,) phi_i[k+1]
    state: OwnState  # after this step
    plume: PlumeShared | None = None  # what the owned agents share of the plume search at step k+1


# A baseline's gradient in place of the estimate: (position estimates (n, 2), concentration estimates (n,))
# -> (owned, 2). The batch simulator's true and centralised gradients; agents always estimate.
GradientOverride = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class StepInputs:
    """What step k of the owned rows reads besides the mission and their own state (OwnState)."""

    graph: SwarmGraph  # the stack's graph: the links of the first ``graph.owned`` rows
    stack: StackInputs
    readings: OwnReadings
    time: float  # mission time t_k [s]
    step: int  # k
    centred_offsets: np.ndarray  # (owned, p) r_Fi - rbar_F, the owned agents' offsets less the mean offset (B.1)
    flying: Flying | None = None  # what a swarm command says to fly (core.swarm_command); None: the mission's plan
    gradient_override: GradientOverride | None = None  # a baseline's gradient in place of the estimate (batch only)


class GraphNeighbourhood:
    """The graph terms of the owned agents of a stack (models.Neighbourhood), from its Laplacian rows."""

    def __init__(self, graph: SwarmGraph, stack: StackInputs, scaled: bool, free_spacing: float | None):
        self._graph, self._stack, self._scaled, self._free_spacing = graph, stack, scaled, free_spacing

    def formation_error(self) -> np.ndarray:
        """Eq. (4.3); with the adaptive scales on the offsets, eq. (B.6); a free formation's springs, (B.7)."""
        g, s = self._graph, self._stack
        if self._free_spacing is not None:
            return flocking.spring_term(s.position_inputs, g, self._free_spacing)
        if self._scaled:
            return formation_scale.scaled_formation_error(s.scales[: g.owned], s.position_inputs, s.offsets, g)
        return control.formation_error(s.position_inputs, s.offsets, g)

    def velocity_disagreement(self) -> np.ndarray:
        return control.velocity_disagreement(self._stack.velocities, self._graph)

    def degrees(self) -> np.ndarray:
        return np.maximum(self._graph.degrees, 1)[:, None].astype(float)


def advance(mission: Mission, state: OwnState, inputs: StepInputs) -> StepOutput:
    """Step k (``inputs.step``, at mission time ``inputs.time`` [s]) for the owned rows of ``inputs.stack`` from
    their ``state``; see the module's docstring.

    Holding (pause, abort, and before mission time 0), the filters and the gradient estimate run and the command
    is the model's hold law about each agent's own measured position where the hold began
    (swarm_command.HeldPlace); the adaptive scale stays as it was. Every command leaves within the mission's
    vehicle limits (Model.saturate). A command's
    formation scale multiplies the offsets r_F of eq. (4.3) (a free formation: the springs' rest length, (B.7)).
    """
    graph, stack, readings, flying = inputs.graph, inputs.stack, inputs.readings, inputs.flying
    time, step, centred_offsets, gradient_override = inputs.time, inputs.step, inputs.centred_offsets, inputs.gradient_override
    factor = flying.formation_scale if flying is not None else 1.0
    if factor != 1.0:
        stack = dataclasses.replace(stack, offsets=stack.offsets * factor)
    free_spacing = mission.free_spacing * factor if mission.free_spacing is not None else None
    own, flt, est = graph.owned, mission.filters, mission.estimator
    period, planar = mission.control_period_s, FIELD_DIMENSION
    if flt.enabled:
        est_pos, est_psi = stack.position_states, stack.concentration_states
        next_pos = consensus.filter_step(flt.kind, est_pos, stack.position_inputs, graph, flt.beta_position, period)
        next_psi = consensus.filter_step(flt.kind, est_psi, stack.concentration_inputs, graph, flt.beta_concentration, period)
    else:
        est_pos, est_psi = stack.position_inputs, stack.concentration_inputs
        next_pos, next_psi = stack.position_states[:own], stack.concentration_states[:own]
    g, status = gradient.estimate_with_fallback(est.method, est.fallback, est_pos[:, :planar], est_psi, graph)
    if gradient_override is not None:
        g = gradient_override(est_pos[:, :planar], est_psi)
    g_used = control.normalised(g) if est.normalise else g

    plume = stack.plume
    if mission.plume_search is not None:
        if plume is None or readings.winds is None or state.plume is None:
            raise ValueError("a plume search steps with the stack's shared memory, the owned agents' winds and its own state")
        direction, plume, plume_state = plume_search.search_step(
            mission.plume_search,
            period,
            time,
            graph,
            plume,
            state.plume,
            stack.concentration_inputs[:own],
            readings.winds,
            stack.position_inputs[:own, :planar],
            centred_offsets[:, :planar],
        )
        g_used = mission.plume_search.speed_factor * control.normalised(direction)  # in place of the gradient (core.plume_search)
        state = dataclasses.replace(state, plume=plume_state)
    owned_plume = plume if plume is None or len(plume.detections) == own else _owned(plume, own)

    def output(commands: np.ndarray, after: OwnState) -> StepOutput:  # within the vehicle's limits (Model.saturate)
        commands = np.asarray(commands, dtype=float)
        if mission.vehicle.limited:  # (per step and agent: nothing to do for an unlimited vehicle)
            commands = mission.model.saturate(commands, mission.vehicle)
        return StepOutput(commands, g, status, est_psi[:own], next_pos, next_psi, after, owned_plume)

    if mission.mode.velocity is not None:  # prescribed motion (Secs. 2.3, 3.3): the estimators run, do not steer
        return output(np.tile(np.array(mission.mode.velocity, dtype=float), (own, 1)), state)
    sensing = Sensing(
        stack.position_inputs[:own], stack.velocities[:own], readings.headings, readings.attitudes, readings.nearby_agents
    )
    before_start = time < 0.0  # real time: a mission start ahead of the first measurements; the agents hold
    if before_start or (flying is not None and flying.holding):
        measured = stack.position_inputs[:own]  # not the filter's estimate (swarm_command.HeldPlace)
        held, sequence = state.held, PRE_START if before_start else flying.sequence  # type: ignore[union-attr]
        if held is None or held.sequence != sequence:
            held = HeldPlace.begin(sequence, measured)
        else:
            held = held.measured(measured, period)
        commands = mission.model.hold(sensing, held.positions, period)
        return output(np.asarray(commands, dtype=float), dataclasses.replace(state, held=held))
    if mission.infotaxis is not None:  # each agent's own search, no formation (core.infotaxis)
        if readings.winds is None or state.infotaxis is None:
            raise ValueError("infotaxis steps with the owned agents' winds and its own state")
        info, agents = mission.infotaxis, stack.agents if stack.agents is not None else np.arange(graph.n)
        positions = stack.position_inputs[:, :planar]
        wanted, searches = infotaxis.step(
            info, state.infotaxis, period, graph, agents, positions, stack.concentration_inputs, readings.winds
        )
        wanted_apart = wanted + _kept_apart(mission, readings, own)
        commands = surge_cast.accelerations(info.velocity_gain, wanted_apart, stack.velocities[:own])
        return output(commands, dataclasses.replace(state, infotaxis=searches))
    if mission.surge_cast is not None:  # each agent's own surge-cast, no formation (core.surge_cast)
        if readings.winds is None or state.surge_cast is None:
            raise ValueError("surge-cast steps with the owned agents' winds and its own state")
        cast, agents = mission.surge_cast, stack.agents if stack.agents is not None else np.arange(graph.n)
        positions = stack.position_inputs[:own, :planar]
        wanted, casting = surge_cast.search(
            cast, state.surge_cast, time, period, agents[:own], positions, stack.concentration_inputs[:own], readings.winds
        )
        wanted_apart = wanted + _kept_apart(mission, readings, own)
        commands = surge_cast.accelerations(cast.velocity_gain, wanted_apart, stack.velocities[:own])
        return output(commands, dataclasses.replace(state, surge_cast=casting))
    scale_state = state.scale
    if scale_state is not None:  # eqs. (B.1)-(B.5): the scales of step k steer step k
        agreement = -(graph.laplacian @ stack.scales)
        scale_state = formation_scale.scale_step(
            scale_state,
            agreement,
            stack.velocities[:own],
            est_pos[:own],
            centred_offsets,
            step,
            mission.formation_scale,
            period,
        )
    hopping = state.hopping
    phase = mission.mode.phase_at(time) if flying is None or flying.phase is None else flying.phase
    if mission.basin_hopping is not None and phase.law == "source_seeking":  # (H.1)-(H.5): the legs and the return
        # steer in the gradient's place (tracking a level curve on a swarm command, they wait as they were)
        if hopping is None or stack.hops is None:
            raise ValueError("basin hopping steps with the stack's shared hops and its own state")
        g_used, hopping = basin_hopping.hop_step(
            mission.basin_hopping,
            hopping,
            stack.hops,
            graph,
            est_pos[:own, :planar],
            stack.velocities[:own, :planar],
            est_psi,
            g_used,
            time,
            period,
        )
    control_step = ControlStep(
        sensing=sensing,
        neighbourhood=GraphNeighbourhood(graph, stack, state.scale is not None, free_spacing),
        gradient=g,
        gradient_used=g_used,
        concentration_estimate=est_psi[:own],
        phase=phase,
        controller=mission.controller,
        clockwise=mission.mode.clockwise,
        obstacles=mission.obstacles,
        period=period,
    )
    commands, control_state = mission.model.control(control_step, state.control)
    return output(np.asarray(commands, dtype=float), OwnState(scale_state, control_state, plume=state.plume, hopping=hopping))


def _kept_apart(mission: Mission, readings: OwnReadings, own: int) -> np.ndarray:
    """What an own search (infotaxis, surge-cast) adds to each owned agent's wanted velocity (owned, 2) to keep
    it from the agents its proximity sensor sees: k_a times eq. (6.3)'s push (control.agent_pushes), with the
    controller's radii; zero with k_a = 0 (the benchmark's: its searchers are points)."""
    c = mission.controller
    if c.k_a == 0.0:
        return np.zeros((own, FIELD_DIMENSION))
    return c.k_a * control.agent_pushes(readings.nearby_agents, own, c.avoidance_radius, c.detection_radius, c.avoidance_cap)


def _owned(plume: PlumeShared, own: int) -> PlumeShared:
    """The owned rows of a stack's plume memory."""
    return PlumeShared(plume.detections[:own], plume.anchors[:own], plume.anchor_valid[:own])
