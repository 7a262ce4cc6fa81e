"""A turbulent gas plume as filaments (Farrell, Murlis, Long, Li & Carde, 2002; GADEN builds on the same model).

Each source releases ``release_rate`` filaments per second. A filament i at p_i of age a_i moves as

    p_i(t + dt) = p_i(t) + u(t) dt + sigma_t sqrt(dt) w,   w ~ N(0, I)           (advection + turbulent walk)
    R_i^2 = R_0^2 + gamma a_i                                                      (growth, Farrell's eq. (9))

and is dropped at age ``lifetime_s``. The wind u(t) is uniform in space: a mean speed U and direction theta_0
whose direction meanders, theta(t) = theta_0 + d(t) with d an Ornstein-Uhlenbeck process of standard deviation
s_d and time constant tau (exact update d <- d e^(-dt/tau) + s_d sqrt(1 - e^(-2 dt/tau)) w), or a given time
series. Filaments released at different times travel in different directions, so the plume snakes. The
concentration at r is the sum of the filaments' kernels in the plane, each carrying Q:

    c(r) = sum_i Q / (2 pi R_i^2) exp(-|r - p_i|^2 / (2 R_i^2)),  over |r - p_i| < CUTOFF R_i.

Points are matched to filaments through a KD-tree (scipy.spatial.cKDTree) and only where they lie inside the
filaments' bounding box (grown by the cut-off): far from the plume a reading costs no search. The plume is
spun up for ``lifetime_s`` before t = 0, so a run starts in a developed plume. Seeded: the same
configuration and control period give the same filaments everywhere (batch simulator and simulator node).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from swarm_agent.core.scenario.gas_schema import Filaments, Wind

CUTOFF = 4.0  # a kernel is cut at this many radii (exp(-8): 3e-4 of its centre value)


class WindProcess:
    """The wind u(t) of a plume: the OU-meandering mean wind, or a given series interpolated in time."""

    def __init__(self, wind: Wind, rng: np.random.Generator):
        self.wind = wind
        self._rng = rng
        self._deviation = 0.0  # d(t) [rad]
        if wind.series:
            t, speed, heading = np.array(wind.series, dtype=float).T
            self._series = (t, speed, np.unwrap(np.deg2rad(heading)))

    def direction(self, t: float) -> float:
        """theta(t) [rad]."""
        if self.wind.series:
            times, _, headings = self._series
            return float(np.interp(t, times, headings))
        return float(np.deg2rad(self.wind.direction_deg) + self._deviation)

    def velocity(self, t: float) -> np.ndarray:
        """u(t) [m/s], shape (2,)."""
        if self.wind.series:
            times, speeds, _ = self._series
            speed = float(np.interp(t, times, speeds))
        else:
            speed = self.wind.speed
        heading = self.direction(t)
        return speed * np.array([np.cos(heading), np.sin(heading)])

    def advance(self, dt: float) -> None:
        """The direction's OU step over dt (exact in distribution)."""
        if self.wind.series or self.wind.meander_deg == 0.0:
            return
        decay = np.exp(-dt / self.wind.meander_time_s)
        spread = np.deg2rad(self.wind.meander_deg) * np.sqrt(1.0 - decay * decay)
        self._deviation = self._deviation * decay + spread * float(self._rng.standard_normal())


class FilamentPlume:
    """The filaments of one plume; ``advance(dt)`` moves it on, ``value``/``gradient`` read it now."""

    def __init__(self, config: Filaments, period: float):
        self.config = config
        self._rng = np.random.default_rng([config.seed, 0x9A5])
        self.wind = WindProcess(config.wind, self._rng)
        self.sources = np.array(config.sources, dtype=float)
        self.positions = np.zeros((0, 2))
        self.ages = np.zeros(0)
        self._owed = 0.0  # filaments per source due but not yet released
        spin_up = int(np.ceil(config.lifetime_s / period))
        self.time = -spin_up * period
        for _ in range(spin_up):
            self.advance(period)
        self.time = 0.0  # exactly, whatever the rounding of the spin-up

    @property
    def radii(self) -> np.ndarray:
        """R_i = sqrt(R_0^2 + gamma a_i) [m]."""
        return np.sqrt(self.config.initial_radius**2 + self.config.growth_rate * self.ages)

    def advance(self, dt: float) -> None:
        """Move every filament on by dt, drop the old ones, release the new ones, step the wind."""
        c, u = self.config, self.wind.velocity(self.time)
        walk = c.turbulence * np.sqrt(dt) * self._rng.standard_normal(self.positions.shape)
        self.positions = self.positions + u * dt + walk
        self.ages = self.ages + dt
        alive = self.ages <= c.lifetime_s
        self.positions, self.ages = self.positions[alive], self.ages[alive]
        self._owed += c.release_rate * dt
        count = int(self._owed)
        if count:
            self._owed -= count
            # Released evenly over the step: the j-th of a source is (j + 1/2) dt / count old already.
            ages = np.tile((np.arange(count) + 0.5) * dt / count, len(self.sources))
            at = np.repeat(self.sources, count, axis=0) + ages[:, None] * u
            at += c.turbulence * np.sqrt(ages)[:, None] * self._rng.standard_normal(at.shape)
            self.positions, self.ages = np.vstack([self.positions, at]), np.concatenate([self.ages, ages])
        self.wind.advance(dt)
        self.time += dt

    def _pairs(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per (point, filament) pair within the cut-off: point index, d = r - p (pairs, 2), R^2 and the kernel."""
        flat = points.reshape(-1, 2)
        empty = np.zeros(0, dtype=int), np.zeros((0, 2)), np.zeros(0), np.zeros(0)
        if len(self.positions) == 0 or len(flat) == 0:
            return empty
        radii = self.radii
        reach = CUTOFF * float(radii.max())
        low, high = self.positions.min(axis=0) - reach, self.positions.max(axis=0) + reach
        inside = np.flatnonzero(np.all((flat >= low) & (flat <= high), axis=1))
        if len(inside) == 0:  # away from the plume: nothing to search
            return empty
        found = cKDTree(self.positions).query_ball_point(flat[inside], reach, return_sorted=False)
        counts = np.fromiter((len(f) for f in found), dtype=int, count=len(found))
        if counts.sum() == 0:
            return empty
        point = np.repeat(inside, counts)
        filament = np.concatenate([np.asarray(f, dtype=int) for f in found if f])
        d = flat[point] - self.positions[filament]
        r2 = radii[filament] ** 2
        q = np.einsum("ka,ka->k", d, d)
        keep = q < CUTOFF * CUTOFF * r2
        point, d, r2, q = point[keep], d[keep], r2[keep], q[keep]
        kernel = self.config.filament_amount / (2.0 * np.pi * r2) * np.exp(-0.5 * q / r2)
        return point, d, r2, kernel

    def value(self, points: np.ndarray) -> np.ndarray:
        """c(r) now at ``points`` (..., 2); shape (...)."""
        points = np.asarray(points, dtype=float)
        point, _, _, kernel = self._pairs(points)
        return np.bincount(point, kernel, minlength=points[..., 0].size).reshape(points.shape[:-1])

    def gradient(self, points: np.ndarray) -> np.ndarray:
        """grad c(r) = -sum_i k_i(r) (r - p_i) / R_i^2 now; shape (..., 2)."""
        points = np.asarray(points, dtype=float)
        point, d, r2, kernel = self._pairs(points)
        weights = -(kernel / r2)[:, None] * d
        n = points[..., 0].size
        out = np.stack([np.bincount(point, weights[:, a], minlength=n) for a in range(2)], axis=-1)
        return out.reshape(points.shape)
