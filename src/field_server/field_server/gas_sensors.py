"""Simulated gas sensors: a metal-oxide (MOX) response on each agent's concentration reading.

A MOX sensor follows the gas with a first-order lag, faster when the gas rises than when it falls (the usual
model, with separate rise and decay time constants): per control period T, exactly for a concentration held
over the period,

    y <- y + (1 - exp(-T / tau)) (c - y),   tau = rise_time_s if c > y else decay_time_s,

and reports min(y, saturation), or 0 while y is below the detection threshold. The reading's white noise
(noise.concentration_variance) is added to a detection, not to a zero.
"""

from __future__ import annotations

import numpy as np

from swarm_agent.core.scenario.gas_schema import MoxSensor


class MoxResponse:
    """The MOX states y of all agents (start at 0: clean air)."""

    def __init__(self, sensor: MoxSensor, n: int, period: float):
        self.sensor = sensor
        self.state = np.zeros(n)
        self._rise = 1.0 - np.exp(-period / sensor.rise_time_s)
        self._decay = 1.0 - np.exp(-period / sensor.decay_time_s)

    def respond(self, concentrations: np.ndarray) -> np.ndarray:
        """Step the states towards ``concentrations`` (N,) over one period; the clipped outputs (N,)."""
        gain = np.where(concentrations > self.state, self._rise, self._decay)
        self.state = self.state + gain * (concentrations - self.state)
        return np.minimum(self.state, self.sensor.saturation)

    def detected(self) -> np.ndarray:
        """Which agents read at or above the threshold now (N,) bool."""
        return self.state >= self.sensor.threshold
