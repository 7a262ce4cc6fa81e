"""The swarm's own view of a mission, from the states its agents share (swarm_msgs/ConsensusState), and when a
mission goal has converged. Beyond the thesis (docs/robots.md, "Commanding a swarm"): what the mission action
reports as feedback and decides its result on; it reads only what the agents share, never the truth.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from swarm_agent.core.agent import SharedState

DEFAULT_RADIUS_M = 1.0
DEFAULT_HOLD_S = 10.0
DEFAULT_LEVEL_FRACTION = 0.05  # the level tolerance, as a fraction of |psi_ref|
MIN_LEVEL_TOLERANCE = 0.01


@dataclass(frozen=True)
class SwarmView:
    """What the agents heard share, summed up: estimates, not the truth."""

    centroid: np.ndarray  # (2,) the mean of their position estimates (filter states nu_i, eq. (3.23); raw without) [m]
    concentration: float  # the mean of their concentration estimates (phi_i, eq. (3.22); raw without filters)
    gradient_magnitude: float  # the mean norm of their valid gradient estimates (0: none valid)
    agents: int  # how many agents' states it is made of
    command_sequence: int  # the oldest swarm command among those they fly (all have switched once it is the newest)


def swarm_view(states: Sequence[SharedState], filtered: bool) -> SwarmView | None:
    """The view of these agents' newest states (None without any); ``filtered``: the mission has filters, so the
    estimates are their states (else the raw measurements, what the gradient used)."""
    if not states:
        return None
    gradients = [np.linalg.norm(s.gradient) for s in states if s.gradient_valid]
    positions = [(s.position_state if filtered else s.position_input)[:2] for s in states]
    concentrations = [s.concentration_state if filtered else s.concentration_input for s in states]
    return SwarmView(
        centroid=np.mean(positions, axis=0),
        concentration=float(np.mean(concentrations)),
        gradient_magnitude=float(np.mean(gradients)) if gradients else 0.0,
        agents=len(states),
        command_sequence=min(s.command_sequence for s in states),
    )


class Convergence:
    """Whether a goal has converged: seek, the centroid estimate has stayed within ``radius_m`` of where it was
    ``hold_s`` ago (the swarm has stopped at something); track, the mean concentration estimate has stayed
    within ``level_tolerance`` of ``psi_ref`` for ``hold_s``."""

    def __init__(self, psi_ref: float | None, radius_m: float, level_tolerance: float, hold_s: float):
        self.psi_ref, self.radius_m, self.hold_s = psi_ref, radius_m, hold_s
        self.level_tolerance = level_tolerance
        self._since: float | None = None  # mission time the current stretch began
        self._anchor: np.ndarray | None = None  # seek: the centroid at its beginning

    def restart(self) -> None:
        """Forget the stretch so far (a pause: a held swarm has not converged)."""
        self._since, self._anchor = None, None

    def update(self, time: float, view: SwarmView) -> bool:
        """Take the view at mission time ``time``; True once converged."""
        if self.psi_ref is None:
            if self._anchor is None or np.linalg.norm(view.centroid - self._anchor) > self.radius_m:
                self._since, self._anchor = time, view.centroid.copy()
        elif abs(view.concentration - self.psi_ref) > self.level_tolerance:
            self._since = None
        elif self._since is None:
            self._since = time
        return self._since is not None and time - self._since >= self.hold_s


def level_tolerance(psi_ref: float, given: float) -> float:
    """The goal's level tolerance: ``given``, or 0 for DEFAULT_LEVEL_FRACTION of |psi_ref| (at least MIN_LEVEL_TOLERANCE)."""
    return given if given > 0.0 else max(MIN_LEVEL_TOLERANCE, DEFAULT_LEVEL_FRACTION * abs(psi_ref))
