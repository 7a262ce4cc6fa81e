"""The adaptive formation scale: expand the formation when the swarm stalls, contract it afterwards.

Beyond the thesis (its outlook, Ch. 8: spatial noise makes local maxima; "the formation controller
should be modified, allowing the formation to expand or shrink the sensing range until the real
maximum is located"). docs/beyond.md derives the rule and states its limits; the equations here are
numbered as there. Agent i, control period T, step k, its measured velocity v_i and position
estimate r_i (the consensus filter state, or the raw measurement without filters):

(B.1) velocity average    vbar_i[k+1] = vbar_i[k] + (T / T_v) (w_i[k] - vbar_i[k]),
                          w_i = v_i - sdot_i (r_Fi - rbar_F): its velocity less its own share of the
                          formation's widening (sdot_i its scale's last change per second, rbar_F the
                          offsets' mean, about which the formation widens)
(B.2) stall               sigma_i[k] = k >= warm-up (2 T_v) and ||vbar_i[k+1]|| < v_s
(B.3) check of a maximum  an armed agent that stalls starts a check, its clock tau_i set to where its
                          scale is on the ramp, P (s_i - 1) / (S - 1), then running T per step; a check
                          whose agent moves again (||vbar_i|| > 2 v_s) has escaped: the agent is armed again
                          and keeps its scale; at tau_i >= P + T_h (the widest look lasts T_h) the agent
                          is "checked": it notes where it is (a_i = r_i) and re-arms once ||r_i - a_i|| > D
(B.4) drive               u_i = (S - 1) / P while its check expands, -(s_i - 1) / T_c once checked,
                          0 while armed (a swarm that had to widen to escape travels wide)
(B.5) scale               s_i[k+1] = clip(s_i[k] + T (u_i + k_s sum_j (s_j[k] - s_i[k])), 1, S)
                          from s_i[0] = s_0 (formation_scale.initial_scale, 1 unless set)
(B.6) formation term      e_i = s_i sum_j (r_Fi - r_Fj) - sum_j (r_i - r_j), eq. (4.2) with scaled offsets

Only s_i is shared (swarm_msgs/ConsensusState.formation_scale); vbar, the check's phase, clock and
anchor are the agent's own. Every function works on the owned rows of a stack of agents (core.step):
one agent's star in its node, all N in the batch simulator; the agreement sum is -L s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario.schema import FormationScaleConfig

ARMED, EXPANDING, CHECKED = 0, 1, 2  # the phase of an agent's check (B.3)


@dataclass(frozen=True)
class ScaleState:
    """The adaptive scale's state of a stack of agents (rows)."""

    scale: np.ndarray  # (N,) s_i, shared with the neighbours
    scale_rate: np.ndarray  # (N,) sdot_i, the last step's change of s_i per second
    mean_velocity: np.ndarray  # (N, p) vbar_i
    phase: np.ndarray  # (N,) ARMED, EXPANDING or CHECKED
    clock: np.ndarray  # (N,) tau_i, time since the check started [s]
    anchor: np.ndarray  # (N, p) where the last check ended (NaN before one)

    @staticmethod
    def initial(n: int, dimension: int, scale: float = 1.0) -> ScaleState:
        """At rest, armed, at the scale s_0 (1: the shape's own size; S: the formation seeks wide first, and its
        first stall starts a check at the widest, which contracts it once done (B.3))."""
        return ScaleState(
            np.full(n, scale),
            np.zeros(n),
            np.zeros((n, dimension)),
            np.full(n, ARMED, dtype=np.int8),
            np.zeros(n),
            np.full((n, dimension), np.nan),
        )


def warm_up_steps(config: FormationScaleConfig, period: float) -> int:
    """Steps before a stall counts (B.2): two velocity windows, so the average has seen the start."""
    return math.ceil(2.0 * config.velocity_window_s / period - 1e-9)


def scale_step(
    state: ScaleState,
    agreement: np.ndarray,
    velocities: np.ndarray,
    positions: np.ndarray,
    centred_offsets: np.ndarray,
    step: int,
    config: FormationScaleConfig,
    period: float,
) -> ScaleState:
    """One control step of eqs. (B.1)-(B.5) for a stack of agents.

    ``agreement`` (N,) is sum_j (s_j - s_i) over each agent's neighbours taking part; ``velocities``
    and ``positions`` (N, p) the measured velocities and the position estimates of this step;
    ``centred_offsets`` (N, p) the agents' offsets less the mean offset, r_Fi - rbar_F.
    """
    c = config
    own_motion = velocities - state.scale_rate[:, None] * centred_offsets
    mean_velocity = state.mean_velocity + (period / c.velocity_window_s) * (own_motion - state.mean_velocity)  # (B.1)
    speed = np.linalg.norm(mean_velocity, axis=-1)
    stalled = (step >= warm_up_steps(c, period)) & (speed < c.stall_speed)  # (B.2)
    phase, clock, anchor = state.phase.copy(), state.clock.copy(), state.anchor.copy()
    phase[(phase == EXPANDING) & (speed > 2.0 * c.stall_speed)] = ARMED  # (B.3): escaped
    starting = (phase == ARMED) & stalled
    phase[starting] = EXPANDING
    clock[starting] = c.expand_time_s * (state.scale[starting] - 1.0) / (c.max_scale - 1.0) if c.max_scale > 1.0 else 0.0
    expanding = phase == EXPANDING
    drive = np.where(expanding, (c.max_scale - 1.0) / c.expand_time_s, 0.0)  # (B.4)
    drive = np.where(phase == CHECKED, -(state.scale - 1.0) / c.contract_time_s, drive)
    scale = np.clip(state.scale + period * (drive + c.agreement_gain * agreement), 1.0, c.max_scale)  # (B.5)
    clock[expanding] += period
    checked = expanding & (clock >= c.expand_time_s + c.hold_time_s)
    phase[checked], anchor[checked] = CHECKED, positions[checked]
    away = (phase == CHECKED) & (np.linalg.norm(positions - anchor, axis=-1) > c.rearm_distance)
    phase[away] = ARMED
    return ScaleState(scale, (scale - state.scale) / period, mean_velocity, phase, clock, anchor)


def scaled_formation_error(scale: np.ndarray, positions: np.ndarray, offsets: np.ndarray, graph: SwarmGraph) -> np.ndarray:
    """Eq. (B.6) for the owned agents of a stack: e = diag(s) L r_F - L r, one row per owned agent (``scale`` (owned,))."""
    lap = graph.laplacian
    return np.asarray(scale[:, None] * (lap @ offsets) - lap @ positions)
