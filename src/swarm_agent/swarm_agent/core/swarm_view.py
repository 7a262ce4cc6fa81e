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
# seek: converged only while the agents' gradient estimates, averaged over the hold, point nowhere in particular
# (``Convergence.coherence``). Measured on the batch runs of the default and single-integrator scenarios (the swarm
# view every 0.2 s, a 10 s window): within 1 m of the source 0.01-0.32 (median 0.06-0.09), 3-5 m out 0.27-0.48,
# further out 0.46-0.88.
DEFAULT_MAX_COHERENCE = 0.25
DEFAULT_LEVEL_FRACTION = 0.05  # the level tolerance, as a fraction of |psi_ref|
MIN_LEVEL_TOLERANCE = 0.01


@dataclass(frozen=True)
class SwarmView:
    """What the agents heard share, summed up: estimates, not the truth."""

    centroid: np.ndarray  # (2,) the mean of their position estimates (filter states nu_i, eq. (3.23); raw without) [m]
    concentration: float  # the mean of their concentration estimates (phi_i, eq. (3.22); raw without filters)
    gradient_magnitude: float  # the mean norm of their valid gradient estimates (0: none valid)
    gradient_mean: np.ndarray  # (2,) the mean of their valid gradient estimates (zeros: none valid)
    agents: int  # how many agents' states it is made of
    command_sequence: int  # the oldest swarm command among those they fly (all have switched once it is the newest)


def swarm_view(states: Sequence[SharedState], filtered: bool) -> SwarmView | None:
    """The view of these agents' newest states (None without any); ``filtered``: the mission has filters, so the
    estimates are their states (else the raw measurements, what the gradient used)."""
    if not states:
        return None
    gradients = [np.asarray(s.gradient[:2], dtype=float) for s in states if s.gradient_valid]
    norms = [float(np.linalg.norm(g)) for g in gradients]
    positions = [(s.position_state if filtered else s.position_input)[:2] for s in states]
    concentrations = [s.concentration_state if filtered else s.concentration_input for s in states]
    return SwarmView(
        centroid=np.mean(positions, axis=0),
        concentration=float(np.mean(concentrations)),
        gradient_magnitude=float(np.mean(norms)) if norms else 0.0,
        gradient_mean=np.mean(gradients, axis=0) if gradients else np.zeros(2),
        agents=len(states),
        command_sequence=min(s.command_sequence for s in states),
    )


class Convergence:
    """Whether a goal has converged.

    Seek: the swarm has stopped at a maximum, by its own evidence. The centroid estimate has stayed within
    ``radius_m`` of where it was ``hold_s`` ago (it has stopped at something), and over that stretch its gradient
    estimates point nowhere in particular: the coherence |mean g| / mean |g| (g the agents' gradient estimates,
    averaged over the agents and the stretch's views) is below ``max_coherence``. On a slope the estimates agree
    on the uphill direction, and their noise averages out of the mean, so the coherence stays near the signal's
    share of |g| (0.3-0.9 measured 3 m and more from the source); at a maximum they point every way and it falls
    towards zero. The ratio needs no scale of the field. A stall on a slope (a slow, loaded run) is not converged.
    Track: the mean concentration estimate has stayed within ``level_tolerance`` of ``psi_ref`` for ``hold_s``.
    """

    def __init__(
        self,
        psi_ref: float | None,
        radius_m: float,
        level_tolerance: float,
        hold_s: float,
        max_coherence: float = DEFAULT_MAX_COHERENCE,
    ):
        self.psi_ref, self.radius_m, self.hold_s = psi_ref, radius_m, hold_s
        self.level_tolerance, self.max_coherence = level_tolerance, max_coherence
        self._since: float | None = None  # mission time the current stretch began
        self._anchor: np.ndarray | None = None  # seek: the centroid at its beginning
        self._gradients: list[tuple[float, np.ndarray, float]] = []  # seek: (time, mean g, mean |g|) of its views

    def restart(self) -> None:
        """Forget the stretch so far (a pause: a held swarm has not converged)."""
        self._since, self._anchor, self._gradients = None, None, []

    def evidence(self) -> tuple[np.ndarray, float]:
        """Seek: (the mean gradient estimate over the last hold_s of the stretch (2,), its coherence); (0, 1) without."""
        if not self._gradients:
            return np.zeros(2), 1.0
        mean = np.mean([g for _, g, _ in self._gradients], axis=0)
        magnitude = float(np.mean([m for _, _, m in self._gradients]))
        return mean, float(np.linalg.norm(mean) / magnitude) if magnitude > 0.0 else 1.0

    def update(self, time: float, view: SwarmView) -> bool:
        """Take the view at mission time ``time``; True once converged."""
        if self.psi_ref is None:
            if self._anchor is None or np.linalg.norm(view.centroid - self._anchor) > self.radius_m:
                self._since, self._anchor, self._gradients = time, view.centroid.copy(), []
            self._gradients.append((time, view.gradient_mean, view.gradient_magnitude))
            self._gradients = [sample for sample in self._gradients if sample[0] >= time - self.hold_s]
            stalled = self._since is not None and time - self._since >= self.hold_s
            return stalled and self.evidence()[1] < self.max_coherence
        if abs(view.concentration - self.psi_ref) > self.level_tolerance:
            self._since = None
        elif self._since is None:
            self._since = time
        return self._since is not None and time - self._since >= self.hold_s


def level_tolerance(psi_ref: float, given: float) -> float:
    """The goal's level tolerance: ``given``, or 0 for DEFAULT_LEVEL_FRACTION of |psi_ref| (at least MIN_LEVEL_TOLERANCE)."""
    return given if given > 0.0 else max(MIN_LEVEL_TOLERANCE, DEFAULT_LEVEL_FRACTION * abs(psi_ref))
