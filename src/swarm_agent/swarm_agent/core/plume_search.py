"""The swarm's plume search: upwind surges, and a shared memory of where gas rose furthest upwind (docs/beyond.md,
section 7; beyond the thesis, in place of its gradient in the source-seeking laws (4.2), (4.28), (6.2)).

A gradient does not find a turbulent plume's source (docs/beyond.md, section 6): what a sensor reads is the
nearest filament, which the wind carries away. Three things do, each measured on the benchmark's plumes:

- **Upwind, averaged.** Each agent low-passes its own anemometer, w_i <- w_i + (1 - e^(-T/T_w)) (w_i - wbar_i),
  T_w = ``wind_average_s``: in a meandering wind the gas arriving now left the source tens of seconds ago,
  when the wind blew another way, so the instantaneous upwind misses the source; the averaged one does not.
- **A detection is a rise.** A MOX reading falls for seconds after the gas has gone (it is above the
  threshold for tau_d ln(y / threshold): 4.8 s from 1 for the benchmark's sensor); only while gas is there does
  it rise. Agent i detects at step k when u_psi,i[k] - min(u_psi,i over the last ``rise_window_s``) > ``rise``.
- **A memory, by max-consensus.** Each agent shares the time of the latest detection it knows of, and the
  most upwind point where gas rose that it knows of (the anchor a_i), scored along its own upwind direction
  d_i = -wbar_i / |wbar_i|: d_i[k+1] = max(d_j[k], j in N_i and i; t if i detects); a_i[k+1] = the a_j[k]
  (or its own position, if it detects) with the largest a . d_i. The source is the upwind end of the
  plume: past it no gas rises, so the anchor stops there.

The formation's direction (the normalised gradient's place in the control law): upwind while a detection
is younger than ``surge_time_s``; otherwise back to the anchor (agent i steers to a_i + r_Fi - rbar_F, so the
formation's centre goes there; it stops within ``arrive_m``) and waits there until ``wait_s`` after the
surge; then, or before any anchor, it casts: crosswind legs of growing length (core.surge_cast) until gas
rises again. The step (core.step) steers by this direction times ``speed_factor``.
Vectorised over the owned rows of a stack (core.step), as everything the step runs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario.gas_schema import PlumeSearchConfig
from swarm_agent.core.surge_cast import SurgeCastConfig, SurgeCastState, wanted_velocities

NEVER = -1e6  # the detection time shared before any detection [s]


@dataclass(frozen=True)
class PlumeShared:
    """What the rows of a stack share (swarm_msgs/ConsensusState plume_*)."""

    detections: np.ndarray  # (n,) mission time of the latest detection each knows of [s]; NEVER before any
    anchors: np.ndarray  # (n, 2) the most upwind point where gas rose that each knows of [m]
    anchor_valid: np.ndarray  # (n,) bool: it knows of one

    @staticmethod
    def none(n: int) -> PlumeShared:
        return PlumeShared(np.full(n, NEVER), np.zeros((n, 2)), np.zeros(n, dtype=bool))


@dataclass(frozen=True)
class PlumeState:
    """An owned agent's own: its averaged wind, its last readings, its cast."""

    wind: np.ndarray | None  # (owned, 2) wbar_i; None before the first reading
    readings: np.ndarray  # (owned, W) the last W readings, oldest first
    cast: SurgeCastState

    @staticmethod
    def initial(config: PlumeSearchConfig, owned: int, period: float) -> PlumeState:
        window = max(1, round(config.rise_window_s / period))
        return PlumeState(None, np.zeros((owned, window)), SurgeCastState.initial(owned))


def search_step(
    config: PlumeSearchConfig,
    period: float,
    time: float,
    graph: SwarmGraph,
    shared: PlumeShared,
    state: PlumeState,
    readings: np.ndarray,
    winds: np.ndarray,
    positions: np.ndarray,
    centred_offsets: np.ndarray,
) -> tuple[np.ndarray, PlumeShared, PlumeState]:
    """Step k for the owned rows: their directions (owned, 2) (unit, or zero at the anchor), what they share
    at step k+1 and their own state. ``readings`` (owned,) their concentration inputs u_psi,i[k], ``winds``
    (owned, 2) their anemometers, ``positions`` (owned, 2) their measured positions, ``centred_offsets``
    (owned, 2) r_Fi - rbar_F."""
    own = graph.owned
    wind = winds if state.wind is None else state.wind + (1.0 - np.exp(-period / config.wind_average_s)) * (winds - state.wind)
    upwind = -wind / np.maximum(np.linalg.norm(wind, axis=1, keepdims=True), 1e-9)
    rises = (readings > 0.0) & (readings - state.readings.min(axis=1) > config.rise)
    history = np.concatenate([state.readings[:, 1:], readings[:, None]], axis=1)
    # max-consensus over each owned agent and its neighbours (the links of the stack's graph)
    rows, cols = np.concatenate([graph.rows, np.arange(own)]), np.concatenate([graph.cols, np.arange(own)])
    detections = graph.max_with_neighbours(shared.detections, shared.detections[:own])
    detections = np.where(rises, time, detections)
    scores = np.where(shared.anchor_valid[cols], np.einsum("ep,ep->e", shared.anchors[cols], upwind[rows]), -np.inf)
    order = np.lexsort((scores, rows))  # by row, then score: each row's best link last
    last_of_row = order[np.r_[rows[order][1:] != rows[order][:-1], True]]
    best = np.full(own, -np.inf)
    best[rows[last_of_row]] = scores[last_of_row]
    anchors = shared.anchors[:own].copy()
    anchors[rows[last_of_row]] = shared.anchors[cols[last_of_row]]
    valid = np.isfinite(best)
    here = rises & (np.einsum("ip,ip->i", positions, upwind) > np.where(valid, best, -np.inf))
    anchors, valid = np.where(here[:, None], positions, anchors), valid | here
    # the direction
    since = time - detections
    surging = since < config.surge_time_s
    back = anchors + centred_offsets - positions
    arrived = np.linalg.norm(anchors - (positions - centred_offsets), axis=1) < config.arrive_m
    homing = valid & ~surging & (since < config.surge_time_s + config.wait_s)
    casting = ~surging & ~homing
    cast_config = SurgeCastConfig(speed=1.0, surge_time_s=1e-9, first_leg_s=config.first_leg_s, leg_growth=config.leg_growth)
    crosswind, cast, _ = wanted_velocities(cast_config, state.cast, time, (~casting).astype(float), -upwind)
    direction = np.where(surging[:, None], upwind, np.where(homing[:, None], np.where(arrived[:, None], 0.0, back), crosswind))
    after = PlumeShared(detections, anchors, valid)
    return direction, after, replace(state, wind=wind, readings=history, cast=cast)
