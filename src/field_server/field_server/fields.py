"""Ground-truth scalar fields: sums of Gaussians, moving and spreading in time,
plus an optional uniform time signal.

psi(r, t) = sum_k A_k exp(-1/2 (r - c_k(t))^T H_k(t) (r - c_k(t))),
c_k(t) = c_k + v t (a source moving at constant velocity, Sec. 7.5),
H_k(t) = R_k diag(1/sigma^2) R_k^T / s(t)^2 with s(t) = 1 + rate t (a field
expanding, rate > 0, or contracting, rate < 0; Ch. 7). Eq. (1.8) is the
case of two axis-aligned Gaussians with H = diag(1/(2 sigma^2)) in its
notation. A plume and a spatial noise (docs/beyond.md) are expanded into
more Gaussians (field_server.field_terms), so they are sums of Gaussians
too; noise amplitudes may be negative. The uniform signal offset + sum A sin(w t + phi) (the Sec. 3.3 test
signals a static sensor network fuses) adds to the value everywhere and
leaves gradient and Hessian alone. Value, gradient and Hessian are
closed-form and vectorised over points (..., 2).

A filament plume (``filaments``) is state, not a formula: its concentration is
field_server.filament_plume's, which the truth simulator adds to this field's.
This class knows only where its sources are (what runs are scored against).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import OptimizeResult, minimize

from field_server import field_terms
from swarm_agent.core.scenario import FieldConfig


class ScalarField:
    """The field of a scenario; pure (no state besides its parameters)."""

    def __init__(self, config: FieldConfig):
        amplitudes = [c.amplitude for c in config.components]
        centres = [c.center for c in config.components]
        precisions = []
        for c in config.components:
            a = np.deg2rad(c.rotation_deg)
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            precisions.append(rot @ np.diag(1.0 / np.square(c.sigma)) @ rot.T)
        for terms in self._generated_terms(config):
            amplitudes += list(terms[0])
            centres += list(terms[1])
            precisions += [np.eye(2) / sigma**2 for sigma in terms[2]]
        self.amplitudes = np.array(amplitudes, dtype=float)
        self.centers = np.array(centres, dtype=float).reshape(-1, 2)
        self.precisions = np.array(precisions).reshape(-1, 2, 2)  # (K, 2, 2) at t = 0
        self.velocity = np.array(config.source_velocity, dtype=float)
        self.spread_rate = config.spread_rate
        self._shared_centre = len(self.centers) > 0 and bool(np.allclose(self.centers, self.centers[0]))
        self.signal = config.uniform_signal
        self.filament_sources = np.array(config.filaments.sources if config.filaments else [], dtype=float).reshape(-1, 2)
        self._maximum_at_rest: np.ndarray | None = None  # the global maximum at t = 0 once found

    @staticmethod
    def _generated_terms(config: FieldConfig) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The Gaussians of a plume (amplitudes scaled to its peak) and of a spatial noise (field_terms)."""
        out = []
        if config.plume is not None:
            amplitudes, centres, sigmas = field_terms.plume_terms(config.plume)
            puffs = ScalarField(FieldConfig(()))
            puffs.amplitudes, puffs.centers = amplitudes, centres
            puffs.precisions = np.array([np.eye(2) / s**2 for s in sigmas])
            highest = -minimize_scalar_field(puffs, np.array(config.plume.source)).fun
            out.append((amplitudes * config.plume.peak / highest, centres, sigmas))
        if config.spatial_noise is not None:
            out.append(field_terms.spatial_noise_terms(config.spatial_noise))
        return out

    @property
    def has_source(self) -> bool:
        """Whether the field has a maximum to find (a uniform signal alone has none, nor a noise of amplitude 0)."""
        return bool(np.any(self.amplitudes > 0)) or len(self.filament_sources) > 0

    @property
    def is_static(self) -> bool:
        """Whether the field is the same at every time (no motion, spreading or time signal)."""
        moving = bool(np.any(self.velocity)) or self.spread_rate != 0.0 or len(self.filament_sources) > 0
        return not moving and (self.signal is None or not self.signal.terms)

    def signal_value(self, t: float) -> float:
        """The uniform signal's value at time t (0 without one)."""
        if self.signal is None:
            return 0.0
        return self.signal.offset + sum(a * np.sin(w * t + phi) for a, w, phi in self.signal.terms)

    def _offsets(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """d_k = r - c_k(t) in components (..., K) each, and H_k(t) (K, 2, 2).

        The quadratic forms below are written out in components (H symmetric): faster than a general
        contraction, which matters for fields of thousands of terms."""
        points = np.asarray(points, dtype=float)
        centres = self.centers + self.velocity * t
        dx, dy = points[..., 0, None] - centres[:, 0], points[..., 1, None] - centres[:, 1]
        return dx, dy, self.precisions / (1.0 + self.spread_rate * t) ** 2

    def _terms(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per term k: e_k = A_k exp(-1/2 d_k^T H_k d_k), H_k d_k (..., K, 2) and H_k."""
        dx, dy, h = self._offsets(points, t)
        hd = np.stack([h[:, 0, 0] * dx + h[:, 0, 1] * dy, h[:, 0, 1] * dx + h[:, 1, 1] * dy], axis=-1)
        e = self.amplitudes * np.exp(-0.5 * (dx * hd[..., 0] + dy * hd[..., 1]))
        return e, hd, h

    def value(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """psi at ``points`` (..., 2) and time t [s]; shape (...)."""
        dx, dy, h = self._offsets(points, t)
        q = h[:, 0, 0] * dx * dx + 2.0 * h[:, 0, 1] * dx * dy + h[:, 1, 1] * dy * dy
        return (self.amplitudes * np.exp(-0.5 * q)).sum(axis=-1) + self.signal_value(t)

    def gradient(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """grad psi = -sum_k e_k H_k d_k; shape (..., 2)."""
        e, hd, _ = self._terms(points, t)
        return -np.einsum("...k,...ka->...a", e, hd)

    def hessian(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Hessian = sum_k e_k (H_k d_k d_k^T H_k - H_k); shape (..., 2, 2)."""
        e, hd, h = self._terms(points, t)
        outer = np.einsum("...ka,...kb->...kab", hd, hd)
        return np.einsum("...k,...kab->...ab", e, outer - h)

    def source_position(self, t: float = 0.0) -> np.ndarray:
        """Location of the global maximum at time t (NaN without Gaussians), what runs are scored against.

        With every Gaussian centred at one point that point is the maximum; a field that only moves is
        its maximum at t = 0 moved along (found once); otherwise ``global_maximum``. A filament plume's is
        its first source (``source_positions`` has them all).
        """
        if not self.has_source:
            return np.full(2, np.nan)
        if len(self.filament_sources):
            return self.filament_sources[0].copy()
        if self._shared_centre:
            return self.centers[0] + self.velocity * t
        if self.spread_rate == 0.0:
            if self._maximum_at_rest is None:
                self._maximum_at_rest = self.global_maximum(0.0)
            return self._maximum_at_rest + self.velocity * t
        return self.global_maximum(t)

    def source_positions(self, t: float = 0.0) -> np.ndarray:
        """Every source a run may find at time t, (S, 2): a filament plume's sources, else the global maximum."""
        return self.filament_sources.copy() if len(self.filament_sources) else self.source_position(t)[None, :]

    def global_maximum(self, t: float) -> np.ndarray:
        """The highest of the local ascents started from each positive Gaussian's centre (up to 20 of
        them), or, with more terms, from the 20 highest points of a grid of half the narrowest width
        (at most 300 x 300 points) over the positive terms' extent."""
        centres = (self.centers + self.velocity * t)[self.amplitudes > 0]
        if len(centres) > 20:
            widths = 1.0 / np.sqrt(np.linalg.eigvalsh(self.precisions[self.amplitudes > 0])[:, -1])
            spacing = max(0.5 * float(widths.min()) * (1.0 + self.spread_rate * t), 1e-9)
            low, high = centres.min(axis=0), centres.max(axis=0)
            cells = np.minimum(np.ceil((high - low) / spacing).astype(int) + 1, 300)
            gx, gy = np.meshgrid(np.linspace(low[0], high[0], cells[0]), np.linspace(low[1], high[1], cells[1]))
            grid = np.stack([gx.ravel(), gy.ravel()], axis=1)
            chunks = max(1, len(grid) * len(self.amplitudes) // 2_000_000)  # bounds the (points, terms) temporaries
            values = np.concatenate([self.value(chunk, t) for chunk in np.array_split(grid, chunks)])
            centres = grid[np.argsort(values)[-20:]]
        results = [minimize_scalar_field(self, c, t) for c in centres]
        best = min(results, key=lambda r: r.fun)
        return np.asarray(best.x)


def minimize_scalar_field(field: ScalarField, start: np.ndarray, t: float = 0.0) -> OptimizeResult:
    """A local ascent of ``field`` from ``start`` (BFGS on -psi with its gradient); ``-fun`` is the peak."""
    return minimize(lambda r: -field.value(r, t), start, jac=lambda r: -field.gradient(r, t), method="BFGS")
