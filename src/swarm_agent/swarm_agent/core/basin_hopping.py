"""Basin hopping: a formation that leaves each maximum it climbs to, climbs again elsewhere, and comes back to the
highest it found (docs/beyond.md, section 18; beyond the thesis, whose source-seeking laws stop at the first
maximum: Limit 1 of its Ch. 4 and docs/beyond.md, section 4, "Several sources").

The formation climbs as the thesis' law says (the normalised gradient). Agent i, control period T, its measured
velocity v_i, its position estimate r_i, its neighbours N_i:

(H.1) stall               vbar_i[k+1] = vbar_i[k] + (T / T_v) (v_i[k] - vbar_i[k]); agent i has stalled when it has
                          climbed at least ``warm_up_s`` and ||vbar_i|| < v_s (the thesis' law has stopped at a
                          maximum of the field as its formation sees it)
(H.2) hops, shared        h_i[k+1] = min(H + 1, max(h_i[k] + [i stalled], h_j[k] for j in N_i)) (max-consensus, so
                          a stall any agent sees moves every agent on: the formation hops as one)
(H.3) a concluded maximum on each increase of h_i: the value there, c = the mean concentration estimate of i and
                          its neighbours, is the best so far if c > c_best + ``margin`` (then b_i = r_i)
(H.4) legs                after the h-th maximum, h <= H (H = len(``leg_angles_deg``)): a leg of ``leg_m`` along
                          R(alpha_h) e_i, e_i the first climb's direction (from where i started to its first
                          maximum), R a rotation by the h-th angle; at the leg's end agent i climbs again
(H.5) return              after the (H + 1)-th: agent i flies to b_i (each agent to its own spot there, so the
                          formation returns in its shape) until within ``arrive_m``, then climbs (at b_i: stays).
                          With ``search_s``, from that mission time on h_i = H + 1 whatever it was: the search
                          ends and the formation returns to the best it has found (the point of the climb it
                          was on, if that is higher: it climbs on from there)

The formation's direction (the normalised gradient's place in the control law, as core.plume_search's) is the
leg's or the return's while those last, the gradient's otherwise. Only h_i is shared (swarm_msgs/ConsensusState
basin_hops); the rest is the agent's own. Vectorised over the owned rows of a stack (core.step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario.schema import BasinHoppingConfig

CLIMB, LEG, RETURN = 0, 1, 2  # what an agent flies (H.1)-(H.5)


@dataclass(frozen=True)
class HopState:
    """Basin hopping's state of the owned agents of a stack (rows)."""

    hops: np.ndarray  # (owned,) h_i, shared with the neighbours
    phase: np.ndarray  # (owned,) CLIMB, LEG or RETURN
    mean_velocity: np.ndarray  # (owned, 2) vbar_i (H.1)
    climbed_s: np.ndarray  # (owned,) time since the climb began [s]
    start: np.ndarray  # (owned, 2) where each started (NaN before its first step)
    heading: np.ndarray  # (owned, 2) e_i, the first climb's direction (NaN before the first maximum)
    leg_origin: np.ndarray  # (owned, 2) where the current leg began
    best_value: np.ndarray  # (owned,) c_best (-inf before the first maximum)
    best_position: np.ndarray  # (owned, 2) b_i

    @staticmethod
    def initial(owned: int) -> HopState:
        nan2 = np.full((owned, 2), np.nan)
        return HopState(
            np.zeros(owned, dtype=np.int64),
            np.full(owned, CLIMB, dtype=np.int8),
            np.zeros((owned, 2)),
            np.zeros(owned),
            nan2,
            nan2.copy(),
            nan2.copy(),
            np.full(owned, -np.inf),
            nan2.copy(),
        )


def _rotated(vectors: np.ndarray, degrees: np.ndarray) -> np.ndarray:
    a = np.deg2rad(degrees)
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * vectors[:, 0] - s * vectors[:, 1], s * vectors[:, 0] + c * vectors[:, 1]], axis=-1)


def _unit(vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.where(norm > 1e-9, vectors / np.maximum(norm, 1e-12), fallback)


def hop_step(
    config: BasinHoppingConfig,
    state: HopState,
    shared_hops: np.ndarray,
    graph: SwarmGraph,
    positions: np.ndarray,
    velocities: np.ndarray,
    concentrations: np.ndarray,
    gradient_direction: np.ndarray,
    time: float,
    period: float,
) -> tuple[np.ndarray, HopState]:
    """One control step of (H.1)-(H.5) for the owned rows of a stack: the direction each flies (owned, 2) and the
    state after the step.

    ``shared_hops`` (n,) are the stack's h_j[k] (the owned rows' own first); ``positions`` (owned, 2) the position
    estimates and ``velocities`` (owned, 2) the measured velocities of the owned agents; ``concentrations`` (n,) the
    stack's concentration estimates; ``gradient_direction`` (owned, 2) what the thesis' law would steer by; ``time``
    the mission time [s].
    """
    c, own = config, graph.owned
    legs = len(c.leg_angles_deg)
    start = np.where(np.isnan(state.start), positions, state.start)
    mean_velocity = state.mean_velocity + (period / c.velocity_window_s) * (velocities - state.mean_velocity)  # (H.1)
    climbing = state.phase == CLIMB
    stalled = climbing & (state.climbed_s >= c.warm_up_s) & (np.linalg.norm(mean_velocity, axis=-1) < c.stall_speed)
    hops = np.minimum(legs + 1, graph.max_with_neighbours(shared_hops, state.hops + stalled))  # (H.2)
    if c.search_s is not None and time >= c.search_s:  # (H.5): the search's time is up
        hops = np.full(own, legs + 1, dtype=np.int64)
    concluded = hops > state.hops

    phase, climbed = state.phase.copy(), state.climbed_s + period
    heading, leg_origin = state.heading.copy(), state.leg_origin.copy()
    best_value, best_position = state.best_value.copy(), state.best_position.copy()
    if concluded.any():
        neighbour_sum = graph.sum_per_agent(concentrations[graph.cols])  # sum over j in N_i of c_j
        value = (concentrations[:own] + neighbour_sum) / graph.one_plus_degrees[:, 0]  # (H.3)
        better = concluded & (value > best_value + c.margin)
        best_value[better], best_position[better] = value[better], positions[better]
        first = concluded & np.isnan(heading[:, 0])
        heading[first] = _unit(positions[first] - start[first], np.array([1.0, 0.0]))
        leg = concluded & (hops <= legs)
        phase[leg], leg_origin[leg], climbed[leg] = LEG, positions[leg], 0.0
        phase[concluded & ~leg] = RETURN
    angle = np.asarray(c.leg_angles_deg, float)[np.clip(hops - 1, 0, max(legs - 1, 0))] if legs else np.zeros(own)
    leg_direction = _rotated(np.nan_to_num(heading), angle)
    to_best = np.nan_to_num(best_position - positions)
    ended = (phase == LEG) & (np.linalg.norm(positions - leg_origin, axis=-1) >= c.leg_m)
    arrived = (phase == RETURN) & (np.linalg.norm(to_best, axis=-1) <= c.arrive_m)
    phase[ended | arrived], climbed[ended | arrived] = CLIMB, 0.0
    direction = np.where((phase == LEG)[:, None], leg_direction, gradient_direction)
    direction = np.where((phase == RETURN)[:, None], _unit(to_best, gradient_direction), direction)
    after = HopState(hops, phase, mean_velocity, climbed, start, heading, leg_origin, best_value, best_position)
    return direction, after
