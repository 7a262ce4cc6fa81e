"""The true states of a run, step by step: what ``trajectories.npz`` holds.

One layout for both sources: the batch simulator (``BatchResult.trajectories()``)
and a ROS run's bag (``swarm_runtime.bag_reader.ground_truth``); run_swarm.sh
and simulate.sh both write it beside their summary.json.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Trajectories:
    time: np.ndarray  # (K+1,) time since the first step [s]
    positions: np.ndarray  # (K+1, N, p) true positions [m] (p = 3 for quadrotors)
    velocities: np.ndarray  # (K+1, N, p) world frame [m/s]
    headings: np.ndarray  # (K+1, N) [rad]
    tilts: np.ndarray  # (K+1, N) |(roll, pitch)| [rad] for models with an attitude; zeros otherwise

    def save(self, path: Path) -> None:
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)})

    @classmethod
    def load(cls, path: Path) -> Trajectories:
        """What ``save`` wrote."""
        with np.load(path) as f:
            return cls(**{field.name: f[field.name] for field in dataclasses.fields(cls)})


def tilts(attitudes: np.ndarray) -> np.ndarray:
    """|(roll, pitch)| of attitudes (..., 6) = [roll, roll', pitch, pitch', yaw, yaw']; zeros for (..., 0)."""
    if attitudes.shape[-1] == 0:
        return np.zeros(attitudes.shape[:-1])
    return np.hypot(attitudes[..., 0], attitudes[..., 2])
