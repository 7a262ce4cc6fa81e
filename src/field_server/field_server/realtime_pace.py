"""Whether a real-time run keeps pace with the wall clock, over a sliding window (the simulator's progress reports).

The run's overall real-time factor (simulated over wall time since step 0) hides a stretch in which the machine
fell behind (a slow day, other load: issue 32 saw factors of 0.65 with 20 agents): an agent then acts on older
measurements, and the sampled-data check's assumptions no longer hold. A run is behind while its factor over
the last WINDOW_S of wall time is below BEHIND_FACTOR; the progress line and the summary say so, with the
seconds spent behind and the lowest windowed factor.
"""

from __future__ import annotations

from collections import deque

WINDOW_S = 5.0
BEHIND_FACTOR = 0.9


class Pace:
    """Samples of (wall time [s], simulated time [s]) since step 0, and what they say about the pace."""

    def __init__(self, window_s: float = WINDOW_S, behind_factor: float = BEHIND_FACTOR):
        self.window_s, self.behind_factor = window_s, behind_factor
        self._samples: deque[tuple[float, float]] = deque()
        self.behind_s = 0.0  # wall seconds during which the windowed factor was below behind_factor
        self.lowest: float | None = None  # the lowest windowed factor over a full window
        self.behind = False

    def sample(self, wall_s: float, sim_s: float) -> float | None:
        """Take one sample; the factor over the last window (None until a full window has passed)."""
        if self._samples and self.behind:
            self.behind_s += wall_s - self._samples[-1][0]
        self._samples.append((wall_s, sim_s))
        while len(self._samples) > 2 and self._samples[1][0] <= wall_s - self.window_s:
            self._samples.popleft()
        first_wall, first_sim = self._samples[0]
        if wall_s - first_wall < self.window_s:
            return None
        factor = (sim_s - first_sim) / (wall_s - first_wall)
        self.behind = factor < self.behind_factor
        self.lowest = factor if self.lowest is None else min(self.lowest, factor)
        return factor

    def report(self, wall_s: float, sim_s: float) -> dict[str, float | bool | None]:
        """Sample, and the progress record's keys: the factor over the last window, whether behind, the seconds
        behind so far and the lowest windowed factor."""
        factor = self.sample(wall_s, sim_s)
        return {
            "realtime_factor_5s": factor,
            "behind": self.behind,
            "behind_s": round(self.behind_s, 2),
            "realtime_factor_min_5s": self.lowest,
        }
